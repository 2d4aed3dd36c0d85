#include "cfCSVTable.h"

#include "cfMacro.h"
#include "cfStringUtilities.h"

#include <filesystem>
#include <set>

#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <unistd.h>

namespace cf
{
CSVTable::CSVTable(std::vector<std::string> columns)
  : m_Columns(std::move(columns))
{}

void
CSVTable::AddRow(std::vector<std::string> cells)
{
  if (cells.size() != m_Columns.size())
  {
    cfThrowMacro("CSV table: a row of " << cells.size() << " cells for " << m_Columns.size() << " columns");
  }
  m_Rows.push_back(std::move(cells));
}

const std::string &
CSVTable::Get(size_t row, const std::string & column) const
{
  for (size_t c = 0; c < m_Columns.size(); ++c)
  {
    if (m_Columns[c] == column)
    {
      return m_Rows.at(row)[c];
    }
  }
  cfThrowMacro("CSV table: no column '" << column << "'");
}

double
CSVTable::GetNumber(size_t row, const std::string & column) const
{
  return std::stod(this->Get(row, column));
}

std::string
CSVTable::Format(double value, int significantDigits)
{
  std::ostringstream os;
  os << std::setprecision(significantDigits) << value;
  return os.str();
}

std::string
CSVTable::Format(long long value)
{
  return std::to_string(value);
}

namespace
{
std::string
Quote(const std::string & s)
{
  if (s.find_first_of(",\"\n") == std::string::npos)
  {
    return s;
  }
  std::string out = "\"";
  for (const char c : s)
  {
    out += (c == '"') ? std::string("\"\"") : std::string(1, c);
  }
  return out + "\"";
}
} // namespace

std::string
CSVTable::ToString() const
{
  std::ostringstream os;
  for (size_t c = 0; c < m_Columns.size(); ++c)
  {
    os << (c ? "," : "") << Quote(m_Columns[c]);
  }
  os << '\n';
  for (const auto & row : m_Rows)
  {
    for (size_t c = 0; c < row.size(); ++c)
    {
      os << (c ? "," : "") << Quote(row[c]);
    }
    os << '\n';
  }
  return os.str();
}

void
CSVTable::Write(const std::string & fileName) const
{
  const std::string temporary = fileName + ".tmp" + std::to_string(static_cast<long>(::getpid()));
  {
    std::ofstream out(temporary);
    if (!out)
    {
      cfThrowMacro(fileName << ": cannot create the file (folder missing or not writable?)");
    }
    out << this->ToString();
    out.close();
    if (!out)
    {
      std::remove(temporary.c_str());
      cfThrowMacro(fileName << ": cannot write the file (disk full?)");
    }
  }
  if (std::rename(temporary.c_str(), fileName.c_str()) != 0)
  {
    std::remove(temporary.c_str());
    cfThrowMacro(fileName << ": cannot rename the temporary file into place");
  }
}

CSVTable
CSVTable::Read(const std::string & fileName, size_t maximumBytes)
{
  std::error_code ec;
  if (!std::filesystem::is_regular_file(fileName, ec))
  {
    cfThrowMacro(fileName << ": no such file");
  }
  const auto size = std::filesystem::file_size(fileName, ec);
  if (ec || size > maximumBytes)
  {
    cfThrowMacro(fileName << ": " << (ec ? std::string("cannot read its size") : std::to_string(size) + " bytes")
                          << " is not a table this program reads (at most " << maximumBytes << " bytes)");
  }
  std::ifstream in(fileName, std::ios::binary);
  std::string   text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in && !in.eof())
  {
    cfThrowMacro(fileName << ": cannot read the file");
  }
  if (text.rfind("\xEF\xBB\xBF", 0) == 0)
  {
    text.erase(0, 3);
  }
  if (text.find('\0') != std::string::npos)
  {
    cfThrowMacro(fileName << ": not a text table (it holds NUL bytes)");
  }
  // Records: cells split at commas outside quotes, records at line ends outside quotes.
  std::vector<std::pair<size_t, std::vector<std::string>>> records; // (line, cells)
  std::vector<std::string>                                 cells;
  std::string                                              cell;
  bool                                                     quoted = false, cellWasQuoted = false, any = false;
  size_t                                                   line = 1, recordLine = 1;
  auto                                                     endCell = [&]() {
    cells.push_back(cellWasQuoted ? cell : Trim(cell));
    cell.clear();
    cellWasQuoted = false;
  };
  auto endRecord = [&]() {
    endCell();
    const bool blank = cells.size() == 1 && cells[0].empty() && !any;
    if (!blank)
    {
      records.emplace_back(recordLine, std::move(cells));
    }
    cells.clear();
    any = false;
  };
  for (size_t i = 0; i < text.size(); ++i)
  {
    const char c = text[i];
    if (quoted)
    {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"')
      {
        cell += '"';
        ++i;
      }
      else if (c == '"')
      {
        quoted = false;
      }
      else
      {
        line += c == '\n' ? 1 : 0;
        cell += c;
      }
      continue;
    }
    if (c == '"' && Trim(cell).empty())
    {
      quoted = cellWasQuoted = any = true;
      cell.clear();
    }
    else if (c == ',')
    {
      endCell();
      any = true;
    }
    else if (c == '\n' || c == '\r')
    {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n')
      {
        ++i;
      }
      endRecord();
      recordLine = ++line;
    }
    else if (cellWasQuoted)
    {
      if (c != ' ' && c != '\t')
      {
        cfThrowMacro(fileName << ": line " << line << ": text after a quoted cell");
      }
    }
    else
    {
      cell += c;
      any = any || (c != ' ' && c != '\t');
    }
  }
  if (quoted)
  {
    cfThrowMacro(fileName << ": line " << recordLine << ": a quote that does not end");
  }
  endRecord();
  if (records.empty())
  {
    cfThrowMacro(fileName << ": empty table (no header line)");
  }
  std::set<std::string> names;
  for (const auto & name : records.front().second)
  {
    if (name.empty())
    {
      cfThrowMacro(fileName << ": line " << records.front().first << ": a column without a name");
    }
    if (!names.insert(name).second)
    {
      cfThrowMacro(fileName << ": line " << records.front().first << ": column " << QuoteInputBytes(name)
                            << " named twice");
    }
  }
  CSVTable table(records.front().second);
  for (size_t r = 1; r < records.size(); ++r)
  {
    if (records[r].second.size() != table.m_Columns.size())
    {
      cfThrowMacro(fileName << ": line " << records[r].first << ": " << records[r].second.size() << " cells for "
                            << table.m_Columns.size() << " columns");
    }
    table.m_Rows.push_back(std::move(records[r].second));
  }
  return table;
}
} // namespace cf
