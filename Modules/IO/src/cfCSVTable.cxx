#include "cfCSVTable.h"

#include "cfMacro.h"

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
} // namespace cf
