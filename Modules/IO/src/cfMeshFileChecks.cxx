#include "cfMeshFileChecks.h"

#include "cfResourceLimits.h"
#include "cfStringUtilities.h"

#include <algorithm>
#include <cstring>
#include <vector>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace cf
{
namespace detail
{
namespace
{
class Scanner
{
public:
  Scanner(const std::string & bytes, std::size_t start)
    : m_Bytes(bytes)
    , m_Position(start)
  {}

  bool
  AtEnd()
  {
    this->SkipSpace();
    return m_Position >= m_Bytes.size();
  }

  /** Next whitespace-delimited word, lower-cased; "" at the end of the file. */
  std::string
  Word()
  {
    this->SkipSpace();
    std::string word;
    while (m_Position < m_Bytes.size() && !std::isspace(static_cast<unsigned char>(m_Bytes[m_Position])))
    {
      word += static_cast<char>(std::tolower(static_cast<unsigned char>(m_Bytes[m_Position++])));
      if (word.size() > 256)
      {
        break; // a binary blob, not a keyword
      }
    }
    return word;
  }

  std::string
  PeekWord()
  {
    const std::size_t saved = m_Position;
    std::string       word = this->Word();
    m_Position = saved;
    return word;
  }

  bool
  Count(std::int64_t & value)
  {
    const std::string word = this->Word();
    if (word.empty() || word.size() > 19 || !std::all_of(word.begin(), word.end(), ::isdigit))
    {
      return false;
    }
    value = std::strtoll(word.c_str(), nullptr, 10);
    return true;
  }

  /** Rest of the current line (the binary data of a block starts on the next one). */
  std::string
  RestOfLine()
  {
    std::string line;
    while (m_Position < m_Bytes.size() && m_Bytes[m_Position] != '\n')
    {
      line += m_Bytes[m_Position++];
    }
    if (m_Position < m_Bytes.size())
    {
      ++m_Position;
    }
    return line;
  }

  bool
  SkipBytes(std::int64_t count)
  {
    if (count < 0 || static_cast<std::uint64_t>(count) > m_Bytes.size() - m_Position)
    {
      return false;
    }
    m_Position += static_cast<std::size_t>(count);
    return true;
  }

  /** Skips `count` ASCII numbers, each of which must parse completely (VTK's reader stops at the first bad
   * character and, for points, reads on from a closed stream). */
  bool
  SkipNumbers(std::int64_t count, bool integral)
  {
    // Each ASCII value takes at least two bytes: reject impossible counts before looping over them.
    if (!this->PlausibleCount(count))
    {
      return false;
    }
    for (std::int64_t i = 0; i < count; ++i)
    {
      std::int64_t value = 0;
      if (integral ? !this->Integer(value) : !this->Real())
      {
        m_BadValue = i;
        return false;
      }
    }
    return true;
  }

  /** After SkipNumbers failed: the index of the value that is missing or not a number, and the word. */
  std::int64_t
  BadValue() const
  {
    return m_BadValue;
  }
  const std::string &
  LastWord() const
  {
    return m_LastWord;
  }

  bool
  PlausibleCount(std::int64_t count) const
  {
    return count >= 0 && static_cast<std::uint64_t>(count) <= (m_Bytes.size() - m_Position + 1) / 2 + 1;
  }

  bool
  Integer(std::int64_t & value)
  {
    const std::string word = this->Word();
    if (word.empty() || word.size() > 20)
    {
      return false;
    }
    char * end = nullptr;
    value = std::strtoll(word.c_str(), &end, 10);
    return end == word.c_str() + word.size(); // all of it: a NUL inside the word is no end ("\0\0014" is not 0)
  }

  /** A number vtkDataReader reads: NaN and infinity, which strtod takes, it does not. */
  bool
  Real()
  {
    m_LastWord = this->Word();
    if (m_LastWord.empty() || m_LastWord.size() > 64)
    {
      return false;
    }
    char *       end = nullptr;
    const double value = std::strtod(m_LastWord.c_str(), &end);
    return end == m_LastWord.c_str() + m_LastWord.size() && std::isfinite(value); // embedded NUL: not a number
  }

  /** Reads one big-endian signed integer of `size` bytes (4 or 8) from binary data. */
  bool
  BinaryInteger(int size, std::int64_t & value)
  {
    if (static_cast<std::size_t>(size) > m_Bytes.size() - m_Position)
    {
      return false;
    }
    std::uint64_t bits = 0;
    for (int i = 0; i < size; ++i)
    {
      bits = (bits << 8) | static_cast<unsigned char>(m_Bytes[m_Position + i]);
    }
    m_Position += static_cast<std::size_t>(size);
    value = size == 4 ? static_cast<std::int64_t>(static_cast<std::int32_t>(bits)) : static_cast<std::int64_t>(bits);
    return true;
  }

  std::size_t
  Remaining() const
  {
    return m_Bytes.size() - m_Position;
  }

private:
  void
  SkipSpace()
  {
    while (m_Position < m_Bytes.size() && std::isspace(static_cast<unsigned char>(m_Bytes[m_Position])))
    {
      ++m_Position;
    }
  }

  const std::string & m_Bytes;
  std::size_t         m_Position{ 0 };
  std::int64_t        m_BadValue{ 0 };
  std::string         m_LastWord;
};

bool
IsStringType(const std::string & type)
{
  return type == "string" || type == "utf8_string" || type == "variant";
}

bool
IsIntegralType(const std::string & type)
{
  return type != "float" && type != "double";
}

/** Bytes per value in a binary block; 0 for types that are not fixed-size numbers; -1 for bits. */
int
TypeSize(const std::string & type)
{
  if (type == "bit")
  {
    return -1;
  }
  if (type == "char" || type == "unsigned_char" || type == "signed_char")
  {
    return 1;
  }
  if (type == "short" || type == "unsigned_short")
  {
    return 2;
  }
  // vtkDataWriter writes vtkIdType arrays as 32-bit ints in legacy files.
  if (type == "int" || type == "unsigned_int" || type == "float" || type == "vtkidtype" || type == "vtktypeint32" ||
      type == "vtktypeuint32")
  {
    return 4;
  }
  if (type == "double" || type == "long" || type == "unsigned_long" || type == "vtktypeint64" ||
      type == "vtktypeuint64" || type == "long_long" || type == "unsigned_long_long" || type == "__int64" ||
      type == "unsigned___int64")
  {
    return 8;
  }
  return 0;
}

class Checker
{
public:
  Checker(const std::string & bytes, std::size_t start, bool binary)
    : m_Scanner(bytes, start)
    , m_Binary(binary)
  {}

  Scanner &
  GetScanner()
  {
    return m_Scanner;
  }

  /** A block of `count` values of `type` that starts on the next line (binary) or with the next word. */
  std::string
  Block(std::int64_t count, const std::string & type, const std::string & what)
  {
    if (count < 0 || count > (std::int64_t{ 1 } << 40))
    {
      return what + ": impossible size " + std::to_string(count);
    }
    const int size = TypeSize(type);
    if (size == 0)
    {
      if (IsStringType(type))
      {
        m_Opaque = true; // strings, variants: VTK reads them; we stop checking here
        return "";
      }
      return what + ": unknown data type '" + QuoteInputBytes(type, 40) + "'";
    }
    bool ok = true;
    if (m_Binary)
    {
      m_Scanner.RestOfLine();
      ok = m_Scanner.SkipBytes(size < 0 ? (count + 7) / 8 : count * size);
    }
    else
    {
      ok = m_Scanner.SkipNumbers(count, IsIntegralType(type));
    }
    if (!ok && !m_Binary && !m_Scanner.LastWord().empty())
    {
      const std::int64_t bad = m_Scanner.BadValue();
      return what + ": value " + std::to_string(bad) +
             (what == "POINTS" ? " (point " + std::to_string(bad / 3) + ")" : "") + " is '" +
             QuoteInputBytes(m_Scanner.LastWord(), 30) + "', not a finite number";
    }
    if (!ok)
    {
      return what + ": file ends inside its data (truncated)";
    }
    this->SkipMetaData();
    return "";
  }

  /** 4.2 cells: `size` integers "n id... n id..." for `cells` cells, ids below `points`. VTK's
   * vtkCellArray::AppendLegacyFormat trusts every n. */
  std::string
  LegacyCells(std::int64_t cells, std::int64_t size, std::int64_t points, const std::string & what)
  {
    if (cells < 0 || size < 0 || size > (std::int64_t{ 1 } << 40) || !m_Scanner.PlausibleCount(size / 4))
    {
      return what + ": impossible size";
    }
    if (m_Binary)
    {
      m_Scanner.RestOfLine();
    }
    std::int64_t read = 0;
    auto         next = [&](std::int64_t & value) {
      ++read;
      return m_Binary ? m_Scanner.BinaryInteger(4, value) : m_Scanner.Integer(value);
    };
    for (std::int64_t c = 0; c < cells; ++c)
    {
      std::int64_t n = 0;
      if (read >= size || !next(n))
      {
        return what + ": file ends inside the cells (truncated)";
      }
      if (n < 0 || n > size - read)
      {
        return what + ": cell " + std::to_string(c) + " claims " + std::to_string(n) + " points";
      }
      for (std::int64_t k = 0; k < n; ++k)
      {
        std::int64_t id = 0;
        if (!next(id))
        {
          return what + ": file ends inside the cells (truncated)";
        }
        if (id < 0 || id >= points)
        {
          return what + ": cell " + std::to_string(c) + " refers to point " + std::to_string(id) + " of " +
                 std::to_string(points);
        }
      }
    }
    if (read != size)
    {
      return what + ": cell sizes do not add up to the declared size";
    }
    this->SkipMetaData();
    return "";
  }

  /** 5.1 cells: OFFSETS (n+1 values from 0, non-decreasing, ending at the connectivity size) then
   * CONNECTIVITY (ids below `points`). */
  std::string
  Cells5(std::int64_t offsets, std::int64_t connectivity, std::int64_t points, const std::string & what)
  {
    if (offsets < 0 || connectivity < 0 || !m_Scanner.PlausibleCount(offsets / 4) ||
        !m_Scanner.PlausibleCount(connectivity / 4))
    {
      return what + ": impossible size";
    }
    for (int part = 0; part < 2; ++part)
    {
      if (m_Scanner.Word() != (part == 0 ? "offsets" : "connectivity"))
      {
        return what + (part == 0 ? ": OFFSETS expected" : ": CONNECTIVITY expected");
      }
      const std::string type = m_Scanner.Word();
      const int         size = TypeSize(type);
      if (size != 4 && size != 8)
      {
        return what + ": unexpected cell array type '" + QuoteInputBytes(type, 40) + "'";
      }
      if (m_Binary)
      {
        m_Scanner.RestOfLine();
      }
      const std::int64_t count = part == 0 ? offsets : connectivity;
      std::int64_t       previous = 0;
      for (std::int64_t i = 0; i < count; ++i)
      {
        std::int64_t value = 0;
        if (!(m_Binary ? m_Scanner.BinaryInteger(size, value) : m_Scanner.Integer(value)))
        {
          return what + ": file ends inside the cells (truncated)";
        }
        if (part == 0)
        {
          if ((i == 0 && value != 0) || value < previous || value > connectivity ||
              (i == count - 1 && value != connectivity))
          {
            return what + ": inconsistent OFFSETS";
          }
          previous = value;
        }
        else if (value < 0 || value >= points)
        {
          return what + ": refers to point " + std::to_string(value) + " of " + std::to_string(points);
        }
      }
      this->SkipMetaData();
    }
    return "";
  }

  /** VTK 9 may follow an array with "METADATA" lines up to a blank line. */
  void
  SkipMetaData()
  {
    if (m_Scanner.PeekWord() != "metadata")
    {
      return;
    }
    m_Scanner.Word();
    m_Scanner.RestOfLine();
    while (m_Scanner.Remaining() > 0)
    {
      const std::string line = m_Scanner.RestOfLine();
      if (std::all_of(line.begin(), line.end(), [](unsigned char c) { return std::isspace(c); }))
      {
        break;
      }
    }
  }

  std::string
  FieldData(const std::string & what)
  {
    m_Scanner.Word(); // name
    std::int64_t arrays = 0;
    if (!m_Scanner.Count(arrays) || arrays > 100000)
    {
      return what + ": bad FIELD header";
    }
    for (std::int64_t a = 0; a < arrays && !m_Opaque; ++a)
    {
      const std::string name = m_Scanner.Word();
      std::int64_t      components = 0;
      std::int64_t      tuples = 0;
      if (name.empty() || !m_Scanner.Count(components) || !m_Scanner.Count(tuples))
      {
        return what + ": bad FIELD array header";
      }
      const std::string type = m_Scanner.Word();
      if (components > 100000)
      {
        return what + ": impossible number of components";
      }
      const std::string error = this->Block(components * tuples, type, what + " array " + name);
      if (!error.empty())
      {
        return error;
      }
    }
    return "";
  }

  /** POINT_DATA or CELL_DATA attributes, up to the next section or the end. */
  std::string
  Attributes(std::int64_t n, const std::string & what)
  {
    while (!m_Scanner.AtEnd() && !m_Opaque)
    {
      const std::string key = m_Scanner.PeekWord();
      if (key == "point_data" || key == "cell_data")
      {
        return "";
      }
      m_Scanner.Word();
      std::string error;
      if (key == "scalars")
      {
        std::istringstream line(m_Scanner.RestOfLine());
        std::string        name;
        std::string        type;
        std::int64_t       components = 1;
        line >> name >> type;
        if (!(line >> components))
        {
          components = 1;
        }
        std::transform(type.begin(), type.end(), type.begin(), ::tolower);
        if (m_Scanner.PeekWord() == "lookup_table")
        {
          m_Scanner.Word();
          m_Scanner.Word();
        }
        if (components < 1 || components > 4096)
        {
          return what + ": bad SCALARS component count";
        }
        error = this->Block(n * components, type, what + " SCALARS " + name);
      }
      else if (key == "color_scalars")
      {
        m_Scanner.Word();
        std::int64_t components = 0;
        if (!m_Scanner.Count(components) || components > 4096)
        {
          return what + ": bad COLOR_SCALARS header";
        }
        error = this->Block(n * components, m_Binary ? "unsigned_char" : "float", what + " COLOR_SCALARS");
      }
      else if (key == "lookup_table")
      {
        m_Scanner.Word();
        std::int64_t size = 0;
        if (!m_Scanner.Count(size))
        {
          return what + ": bad LOOKUP_TABLE header";
        }
        error = this->Block(4 * size, m_Binary ? "unsigned_char" : "float", what + " LOOKUP_TABLE");
      }
      else if (key == "vectors" || key == "normals")
      {
        m_Scanner.Word();
        error = this->Block(3 * n, m_Scanner.Word(), what + " " + key);
      }
      else if (key == "texture_coordinates")
      {
        m_Scanner.Word();
        std::int64_t dim = 0;
        if (!m_Scanner.Count(dim) || dim > 3)
        {
          return what + ": bad TEXTURE_COORDINATES header";
        }
        error = this->Block(dim * n, m_Scanner.Word(), what + " TEXTURE_COORDINATES");
      }
      else if (key == "tensors" || key == "tensors6")
      {
        m_Scanner.Word();
        error = this->Block((key == "tensors" ? 9 : 6) * n, m_Scanner.Word(), what + " TENSORS");
      }
      else if (key == "global_ids" || key == "pedigree_ids")
      {
        m_Scanner.Word();
        error = this->Block(n, m_Scanner.Word(), what + " " + key);
      }
      else if (key == "field")
      {
        error = this->FieldData(what);
      }
      else if (key == "metadata")
      {
        m_Scanner.RestOfLine();
        while (m_Scanner.Remaining() > 0)
        {
          const std::string line = m_Scanner.RestOfLine();
          if (std::all_of(line.begin(), line.end(), [](unsigned char c) { return std::isspace(c); }))
          {
            break;
          }
        }
      }
      else
      {
        return what + ": unrecognized keyword '" + QuoteInputBytes(key, 40) + "'";
      }
      if (!error.empty())
      {
        return error;
      }
    }
    return "";
  }

  bool
  Opaque() const
  {
    return m_Opaque;
  }

private:
  Scanner m_Scanner;
  bool    m_Binary;
  bool    m_Opaque{ false };
};
} // namespace

std::string
CheckLegacyVTKFile(const std::string & bytes, MeshFileCounts * counts)
{
  // The three header lines.
  std::istringstream head(bytes.substr(0, 1024));
  std::string        version;
  std::string        title;
  std::string        encoding;
  std::getline(head, version);
  std::getline(head, title);
  std::getline(head, encoding);
  if (version.rfind("# vtk DataFile Version", 0) != 0)
  {
    return "not a legacy VTK file (first line)";
  }
  // vtkDataReader::ReadHeader: sscanf(line, "# vtk DataFile Version %d.%d") must yield both numbers, else it warns
  // and reads on as version 0.0, i.e. with the pre-5 cell layout whatever the file holds ("Version 5&1" with 5.1
  // OFFSETS/CONNECTIVITY data then crashed vtkCellArray::AppendLegacyFormat). Major >= 5 selects the 5.1 layout.
  int major = 0;
  int minor = 0;
  if (std::sscanf(version.c_str(), "# vtk DataFile Version %d.%d", &major, &minor) != 2)
  {
    return "unreadable file version '" + QuoteInputBytes(version, 60) + "'";
  }
  const bool fileVersion5 = major >= 5;
  std::transform(encoding.begin(), encoding.end(), encoding.begin(), ::tolower);
  const bool binary = encoding.rfind("binary", 0) == 0;
  if (!binary && encoding.rfind("ascii", 0) != 0)
  {
    return "third line is neither ASCII nor BINARY";
  }
  const std::size_t start = static_cast<std::size_t>(head.tellg());
  if (head.fail() || start > bytes.size())
  {
    return "file ends inside its header";
  }
  Checker   checker(bytes, start, binary);
  Scanner & scanner = checker.GetScanner();
  if (scanner.Word() != "dataset" || scanner.Word() != "polydata")
  {
    return "not a POLYDATA dataset";
  }
  std::int64_t numberOfPoints = 0;
  std::int64_t numberOfCells = 0;
  bool         sawPoints = false;
  while (!scanner.AtEnd() && !checker.Opaque())
  {
    const std::string key = scanner.Word();
    std::string       error;
    if (key == "field")
    {
      error = checker.FieldData("FIELD");
    }
    else if (key == "points")
    {
      if (!scanner.Count(numberOfPoints))
      {
        return "bad POINTS header";
      }
      error = checker.Block(3 * numberOfPoints, scanner.Word(), "POINTS");
      sawPoints = true;
    }
    else if (key == "vertices" || key == "lines" || key == "polygons" || key == "triangle_strips")
    {
      std::int64_t first = 0;
      std::int64_t second = 0;
      if (!scanner.Count(first) || !scanner.Count(second))
      {
        return "bad " + key + " header";
      }
      if (fileVersion5)
      {
        // "POLYGONS <offsets> <connectivity>", then OFFSETS and CONNECTIVITY arrays with their types.
        error = checker.Cells5(first, second, numberOfPoints, key);
        numberOfCells += std::max<std::int64_t>(first - 1, 0);
      }
      else
      {
        error = checker.LegacyCells(first, second, numberOfPoints, key); // "<cells> <size>", then <size> ints
        numberOfCells += first;
      }
    }
    else if (key == "point_data" || key == "cell_data")
    {
      std::int64_t n = 0;
      if (!scanner.Count(n))
      {
        return "bad " + key + " header";
      }
      if (key == "point_data" && n != numberOfPoints)
      {
        return "POINT_DATA count differs from the number of points";
      }
      if (key == "cell_data" && n != numberOfCells)
      {
        return "CELL_DATA count differs from the number of cells";
      }
      error = checker.Attributes(n, key == "point_data" ? "POINT_DATA" : "CELL_DATA");
    }
    else
    {
      return "unrecognized keyword '" + QuoteInputBytes(key, 40) + "'";
    }
    if (!error.empty())
    {
      return error;
    }
  }
  if (!sawPoints)
  {
    return "no POINTS section";
  }
  if (counts != nullptr)
  {
    counts->Points = static_cast<std::uint64_t>(numberOfPoints);
    counts->Cells = static_cast<std::uint64_t>(numberOfCells);
  }
  return "";
}

namespace
{
int
PLYTypeSize(const std::string & type)
{
  if (type == "char" || type == "int8" || type == "uchar" || type == "uint8")
  {
    return 1;
  }
  if (type == "short" || type == "int16" || type == "ushort" || type == "uint16")
  {
    return 2;
  }
  if (type == "int" || type == "int32" || type == "uint" || type == "uint32" || type == "float" || type == "float32")
  {
    return 4;
  }
  if (type == "double" || type == "float64")
  {
    return 8;
  }
  return 0;
}

struct PLYProperty
{
  std::string Name;
  bool        IsList{ false };
  int         CountSize{ 0 };
  bool        CountSigned{ false };
  int         Size{ 0 };
  bool        ItemSigned{ false };
  bool        ItemIntegral{ false };
  /** vtkPLYReader uses face indices unchecked (vtkCell::Initialize reads the points they name). */
  bool
  IsVertexIndexList() const
  {
    return IsList && (Name == "vertex_indices" || Name == "vertex_index");
  }
};

bool
PLYSigned(const std::string & type)
{
  return type == "char" || type == "int8" || type == "short" || type == "int16" || type == "int" || type == "int32";
}

struct PLYElement
{
  std::string              Name;
  std::uint64_t            Count{ 0 };
  std::vector<PLYProperty> Properties;
};

/** vtkPLY's line buffer (get_words). */
constexpr std::size_t kPLYLineBuffer = 4096;

/** The first byte of `text` that vtkPLY's splitter treats unlike std::istream (NUL ends its line; vertical tab
 * and form feed are no spaces to it) or that has no place in text: any control byte but tab, CR and LF,
 * quoted with its offset; "" when there is none. */
std::string
FirstControlByte(const std::string & text)
{
  for (std::size_t i = 0; i < text.size(); ++i)
  {
    const auto c = static_cast<unsigned char>(text[i]);
    if ((c < 0x20 && c != '\t' && c != '\r' && c != '\n') || c == 0x7f)
    {
      return QuoteInputBytes(text.substr(i, 1)) + " at byte " + std::to_string(i);
    }
  }
  return "";
}

/** Reads an unsigned list count of `size` bytes; negative signed counts come back as huge and fail later. */
std::uint64_t
ReadCount(const unsigned char * p, int size, bool bigEndian, bool isSigned)
{
  std::uint64_t value = 0;
  for (int i = 0; i < size; ++i)
  {
    const int byte = bigEndian ? i : size - 1 - i;
    value = (value << 8) | p[byte];
  }
  if (isSigned && size < 8 && (value >> (8 * size - 1)) != 0)
  {
    return ~std::uint64_t{ 0 };
  }
  return value;
}
} // namespace

std::string
CheckPLYFile(const std::string & bytes, MeshFileCounts * counts)
{
  // vtkPLY::ply_read ends the header at the first line whose first word is exactly "end_header" (get_words splits
  // at spaces and tabs): "end_header" inside another line (an obj_info text) or glued to more ("end_header40")
  // does not end it. Finding it as a substring let through files whose header VTK read on past it (then freeing
  // garbage in ply_close).
  std::size_t headerEnd = std::string::npos;
  for (std::size_t lineStart = 0; lineStart < bytes.size() && lineStart <= (1u << 20);)
  {
    const std::size_t first = bytes.find_first_not_of(" \t", lineStart);
    if (first != std::string::npos && bytes.compare(first, 10, "end_header") == 0 &&
        (first + 10 == bytes.size() || std::strchr(" \t\r\n", bytes[first + 10]) != nullptr))
    {
      headerEnd = lineStart;
      break;
    }
    const std::size_t newline = bytes.find('\n', lineStart);
    if (newline == std::string::npos)
    {
      break;
    }
    lineStart = newline + 1;
  }
  if (bytes.compare(0, 3, "ply") != 0 || headerEnd == std::string::npos || headerEnd > (1u << 20))
  {
    return "no PLY header (missing 'ply' or 'end_header')";
  }
  const std::string headerControl = FirstControlByte(bytes.substr(0, headerEnd));
  if (!headerControl.empty())
  {
    return "control byte " + headerControl + " in the header";
  }
  std::istringstream      header(bytes.substr(0, headerEnd));
  std::string             line;
  std::string             format;
  std::vector<PLYElement> elements;
  while (std::getline(header, line))
  {
    std::istringstream words(line);
    std::string        keyword;
    words >> keyword;
    if (keyword == "format")
    {
      words >> format;
    }
    else if (keyword == "element")
    {
      PLYElement  element;
      std::string count;
      words >> element.Name >> count;
      if (count.empty() || count.size() > 18 || !std::all_of(count.begin(), count.end(), ::isdigit))
      {
        return "bad element count for '" + QuoteInputBytes(element.Name, 40) + "'";
      }
      element.Count = std::strtoull(count.c_str(), nullptr, 10);
      elements.push_back(element);
    }
    else if (keyword == "property")
    {
      if (elements.empty())
      {
        return "property before any element";
      }
      std::string type;
      words >> type;
      PLYProperty property;
      if (type == "list")
      {
        std::string countType;
        std::string itemType;
        words >> countType >> itemType;
        property.IsList = true;
        property.CountSize = PLYTypeSize(countType);
        property.CountSigned = PLYSigned(countType);
        property.Size = PLYTypeSize(itemType);
        property.ItemSigned = PLYSigned(itemType);
        property.ItemIntegral = itemType.find("float") == std::string::npos && itemType != "double";
        words >> property.Name;
        if (property.CountSize == 0 || property.Size == 0 || countType.find("float") != std::string::npos ||
            countType == "double")
        {
          return "bad list property types";
        }
      }
      else
      {
        property.Size = PLYTypeSize(type);
        if (property.Size == 0)
        {
          return "unknown property type '" + QuoteInputBytes(type, 40) + "'";
        }
      }
      if (!property.IsList)
      {
        words >> property.Name;
      }
      elements.back().Properties.push_back(property);
    }
    else if (!keyword.empty() && keyword != "ply" && keyword != "comment" && keyword != "obj_info")
    {
      return "unknown header line '" + QuoteInputBytes(line, 40) + "'";
    }
  }
  // vtkPLYReader assumes what it looks for is there (a face element without vertex indices crashes it, and so does
  // a file without a "vertex" element: find_element's result is used unchecked).
  if (std::none_of(elements.begin(), elements.end(), [](const PLYElement & e) { return e.Name == "vertex"; }))
  {
    return "no vertex element";
  }
  for (const auto & element : elements)
  {
    auto has = [&element](const char * name, bool list) {
      return std::any_of(element.Properties.begin(), element.Properties.end(), [&](const PLYProperty & p) {
        return p.Name == name && p.IsList == list;
      });
    };
    if (element.Name == "vertex" && !(has("x", false) && has("y", false) && has("z", false)))
    {
      return "vertex element without x, y, z properties";
    }
    if (element.Name == "face" && !(has("vertex_indices", true) || has("vertex_index", true)))
    {
      return "face element without a vertex_indices list";
    }
  }
  std::size_t position = bytes.find('\n', headerEnd);
  if (position == std::string::npos)
  {
    return "file ends after its header";
  }
  ++position;
  const std::size_t size = bytes.size();
  std::uint64_t     numberOfVertices = 0;
  for (const auto & element : elements)
  {
    if (element.Name == "vertex")
    {
      numberOfVertices = element.Count;
    }
    if (counts != nullptr && (element.Name == "vertex" || element.Name == "face"))
    {
      (element.Name == "vertex" ? counts->Points : counts->Cells) = element.Count;
    }
  }
  if (format == "ascii")
  {
    std::uint64_t rowNumber = 0;
    for (const auto & element : elements)
    {
      if (element.Count > size)
      {
        return "element '" + QuoteInputBytes(element.Name, 40) + "' count exceeds the file size";
      }
      for (std::uint64_t item = 0; item < element.Count; ++item)
      {
        ++rowNumber;
        const std::string where = "element '" + QuoteInputBytes(element.Name, 40) + "' row " + std::to_string(item);
        if (position >= size)
        {
          return "file ends inside element '" + QuoteInputBytes(element.Name, 40) + "' (truncated)";
        }
        std::size_t end = bytes.find('\n', position);
        end = end == std::string::npos ? size : end;
        std::string row = bytes.substr(position, end - position);
        position = end + 1;
        // vtkPLY reads rows into a 4096-byte buffer and cuts words at NUL; it skips no blank line.
        if (row.size() >= kPLYLineBuffer)
        {
          return where + ": longer than " + std::to_string(kPLYLineBuffer) + " bytes";
        }
        const std::string control = FirstControlByte(row);
        if (!control.empty())
        {
          return where + ": control byte " + control;
        }
        std::replace(row.begin(), row.end(), '\r', ' ');
        if (row.find_first_not_of(" \t") == std::string::npos)
        {
          return where + ": blank (vtkPLY reads no blank line inside an element)";
        }
        std::istringstream values(row);
        std::string        value;
        for (const auto & property : element.Properties)
        {
          std::uint64_t count = 1;
          if (property.IsList)
          {
            if (!(values >> value) || value.empty() || !std::all_of(value.begin(), value.end(), ::isdigit) ||
                value.size() > 9)
            {
              return where + ": bad list count";
            }
            count = std::strtoull(value.c_str(), nullptr, 10);
          }
          for (std::uint64_t k = 0; k < count; ++k)
          {
            if (!(values >> value))
            {
              return where + ": short row (truncated)";
            }
            char *       end = nullptr;
            const double number = std::strtod(value.c_str(), &end);
            if (value.empty() || end != value.c_str() + value.size())
            {
              return where + ": '" + QuoteInputBytes(value, 20) + "' is not a number";
            }
            if (property.IsVertexIndexList() &&
                (number < 0 || number >= static_cast<double>(numberOfVertices) || number != std::floor(number)))
            {
              return "face refers to vertex '" + QuoteInputBytes(value, 20) + "' of " +
                     std::to_string(numberOfVertices);
            }
          }
        }
      }
    }
    return "";
  }
  const bool bigEndian = format == "binary_big_endian";
  if (!bigEndian && format != "binary_little_endian")
  {
    return "unknown PLY format '" + QuoteInputBytes(format, 40) + "'";
  }
  const auto * data = reinterpret_cast<const unsigned char *>(bytes.data());
  for (const auto & element : elements)
  {
    const bool hasList =
      std::any_of(element.Properties.begin(), element.Properties.end(), [](const PLYProperty & p) { return p.IsList; });
    if (!hasList)
    {
      std::uint64_t row = 0;
      for (const auto & property : element.Properties)
      {
        row += static_cast<std::uint64_t>(property.Size);
      }
      if (row > 0 && element.Count > (size - position) / row)
      {
        return "file ends inside element '" + QuoteInputBytes(element.Name, 40) + "' (truncated)";
      }
      position += static_cast<std::size_t>(row * element.Count);
      continue;
    }
    if (element.Count > size - position)
    {
      return "element '" + QuoteInputBytes(element.Name, 40) + "' count exceeds the file size";
    }
    for (std::uint64_t item = 0; item < element.Count; ++item)
    {
      for (const auto & property : element.Properties)
      {
        std::uint64_t bytesNeeded = static_cast<std::uint64_t>(property.Size);
        if (property.IsList)
        {
          if (static_cast<std::uint64_t>(property.CountSize) > size - position)
          {
            return "file ends inside element '" + QuoteInputBytes(element.Name, 40) + "' (truncated)";
          }
          const std::uint64_t count = ReadCount(data + position, property.CountSize, bigEndian, property.CountSigned);
          position += static_cast<std::size_t>(property.CountSize);
          if (count > size)
          {
            return "impossible list length in element '" + QuoteInputBytes(element.Name, 40) + "'";
          }
          bytesNeeded = count * static_cast<std::uint64_t>(property.Size);
        }
        if (bytesNeeded > size - position)
        {
          return "file ends inside element '" + QuoteInputBytes(element.Name, 40) + "' (truncated)";
        }
        if (property.IsVertexIndexList() && property.ItemIntegral)
        {
          for (std::uint64_t k = 0; k < bytesNeeded; k += static_cast<std::uint64_t>(property.Size))
          {
            const std::uint64_t id = ReadCount(data + position + k, property.Size, bigEndian, property.ItemSigned);
            if (id >= numberOfVertices)
            {
              return "face refers to a vertex beyond the " + std::to_string(numberOfVertices) + " declared";
            }
          }
        }
        position += static_cast<std::size_t>(bytesNeeded);
      }
    }
  }
  return "";
}

namespace
{
/* vtkSTLReader 9.1 (RequestData -> GetSTLFileType) decides ASCII vs binary with nothing but
 * vtksys::SystemTools::DetectFileType(name) at its defaults (length 256, percent_bin 0.05): of the first 256 bytes,
 * those outside 0x20..0x7F other than \n \r \t are "binary"; a share >= 5 % means binary, an empty file is
 * "unknown" and read as binary (with a warning). A leading "solid" plays no part: an ASCII-looking file with a few
 * control bytes is read as binary, its count at byte 80 trusted for the allocation. Mirrored exactly here. */
bool
VTKReadsSTLAsBinary(const std::string & bytes)
{
  const std::size_t length = std::min<std::size_t>(bytes.size(), 256);
  if (length == 0)
  {
    return true; // FileTypeUnknown: "attempting binary"
  }
  std::size_t text = 0;
  for (std::size_t i = 0; i < length; ++i)
  {
    const auto c = static_cast<unsigned char>(bytes[i]);
    if ((c >= 0x20 && c <= 0x7F) || c == '\n' || c == '\r' || c == '\t')
    {
      ++text;
    }
  }
  return static_cast<double>(length - text) / static_cast<double>(length) >= 0.05;
}
} // namespace

std::string
CheckSTLFile(const std::string & bytes, MeshFileCounts * counts)
{
  if (!VTKReadsSTLAsBinary(bytes))
  {
    // vtkSTLReader::ReadASCIISTL: a line parser that grows its arrays with what it reads.
    const std::size_t first = bytes.find_first_not_of(" \t\n\v\f\r"); // ReadASCIISTL skips leading isspace
    if (first == std::string::npos || bytes.compare(first, 5, "solid") != 0)
    {
      return "not an ASCII STL (no \"solid\")";
    }
    return "";
  }
  // vtkSTLReader::ReadBinarySTL allocates max(int(count), (size - 84) / 50) triangles before reading (size - 84 in
  // unsigned arithmetic, so a file under 84 bytes wraps): the count at byte 80 must be what the bytes hold.
  if (bytes.size() < 84)
  {
    return "too short for a binary STL (" + std::to_string(bytes.size()) + " bytes, 84 at least)";
  }
  std::uint32_t count = 0;
  std::memcpy(&count, bytes.data() + 80, 4); // little endian by the format, as on every platform we build
  const std::uint64_t expected = 84 + 50 * static_cast<std::uint64_t>(count);
  if (expected != bytes.size())
  {
    return expected > bytes.size()
             ? "binary STL shorter than its " + std::to_string(count) + " triangles need (truncated)"
             : "binary STL longer than its " + std::to_string(count) + " triangles need (size does not match)";
  }
  if (counts != nullptr)
  {
    counts->Points = 3 * static_cast<std::uint64_t>(count); // STL shares no points
    counts->Cells = count;
  }
  return "";
}

std::string
CheckOBJFile(const std::string & bytes, MeshFileCounts * counts)
{
  struct Reference
  {
    std::int64_t Vertex, Texture, Normal;
    std::size_t  Line;
  };
  std::vector<Reference> references;
  std::int64_t           vertices = 0;
  std::int64_t           textures = 0;
  std::int64_t           normals = 0;
  std::size_t            lineNumber = 0;
  std::size_t            start = 0;
  auto                   isNumber = [](const std::string & word) {
    char * end = nullptr;
    std::strtod(word.c_str(), &end);
    return !word.empty() && end == word.c_str() + word.size();
  };
  auto parseIndex = [](const std::string & text, std::int64_t & value) {
    if (text.empty())
    {
      value = 0; // absent
      return true;
    }
    if (text.size() > 18 || !std::all_of(text.begin(), text.end(), ::isdigit))
    {
      return false;
    }
    value = std::strtoll(text.c_str(), nullptr, 10);
    return value > 0;
  };
  while (start < bytes.size())
  {
    std::size_t end = bytes.find('\n', start);
    if (end == std::string::npos)
    {
      end = bytes.size();
    }
    const std::string line = bytes.substr(start, end - start);
    start = end + 1;
    ++lineNumber;
    std::istringstream words(line);
    std::string        keyword;
    words >> keyword;
    const std::string where = "line " + std::to_string(lineNumber);
    if (keyword == "v" || keyword == "vn" || keyword == "vt")
    {
      std::string word;
      int         count = 0;
      while (words >> word)
      {
        if (!isNumber(word))
        {
          return where + ": '" + QuoteInputBytes(word, 30) + "' is not a number";
        }
        ++count;
      }
      if (count < (keyword == "vt" ? 1 : 3))
      {
        return where + ": too few coordinates";
      }
      (keyword == "v" ? vertices : (keyword == "vn" ? normals : textures))++;
    }
    else if (keyword == "f" || keyword == "l" || keyword == "p")
    {
      std::string word;
      int         count = 0;
      while (words >> word)
      {
        Reference         r{ 0, 0, 0, lineNumber };
        const std::size_t slash1 = word.find('/');
        const std::size_t slash2 = slash1 == std::string::npos ? std::string::npos : word.find('/', slash1 + 1);
        const std::string a = word.substr(0, slash1);
        const std::string b = slash1 == std::string::npos ? "" : word.substr(slash1 + 1, slash2 - slash1 - 1);
        const std::string c = slash2 == std::string::npos ? "" : word.substr(slash2 + 1);
        // A reference ending in '/' ("12/", "12//") crashes vtkOBJReader 9.1 (it then expects the index the slash
        // announces); only "v//vn" may leave the texture index out.
        if (word.back() == '/' || !parseIndex(a, r.Vertex) || r.Vertex == 0 || !parseIndex(b, r.Texture) ||
            !parseIndex(c, r.Normal))
        {
          return where + ": bad index '" + QuoteInputBytes(word, 30) + "' (positive indices expected)";
        }
        references.push_back(r);
        ++count;
      }
      if (count == 0)
      {
        return where + ": element without vertices";
      }
    }
  }
  for (const auto & r : references)
  {
    if (r.Vertex > vertices || r.Texture > textures || r.Normal > normals)
    {
      return "line " + std::to_string(r.Line) + ": refers to a vertex, texture coordinate or normal that is not there";
    }
  }
  if (counts != nullptr)
  {
    counts->Points = static_cast<std::uint64_t>(vertices);
    counts->Cells = references.size(); // corners: a bound on the triangles of the triangulated polygons
  }
  return "";
}

namespace
{
/** An XML attribute of a tag ("" when absent); `found` tells whether it is there. */
std::string
XMLAttribute(const std::string & tag, const std::string & name, bool * found = nullptr)
{
  for (std::size_t at = tag.find(name + "=\""); at != std::string::npos; at = tag.find(name + "=\"", at + 1))
  {
    if (at == 0 || !std::isspace(static_cast<unsigned char>(tag[at - 1])))
    {
      continue; // "offset" inside "RangeOffset"
    }
    const std::size_t begin = at + name.size() + 2;
    const std::size_t end = tag.find('"', begin);
    if (found != nullptr)
    {
      *found = true;
    }
    return end == std::string::npos ? tag.substr(begin) : tag.substr(begin, end - begin);
  }
  if (found != nullptr)
  {
    *found = false;
  }
  return "";
}

/** A count attribute: absent is `absent`; present it must be a plain non-negative integer (VTK parses "-1",
 * "-1e308" or "4294967295" into values that crash or hang it). Returns false on a bad value. */
bool
XMLCount(const std::string & tag, const std::string & name, std::uint64_t absent, std::uint64_t & value)
{
  bool              found = false;
  const std::string text = XMLAttribute(tag, name, &found);
  if (!found)
  {
    value = absent;
    return true;
  }
  if (text.empty() || text.size() > 15 || !std::all_of(text.begin(), text.end(), ::isdigit))
  {
    return false;
  }
  value = std::strtoull(text.c_str(), nullptr, 10);
  return true;
}

int
VTPTypeSize(const std::string & type)
{
  if (type == "Int8" || type == "UInt8" || type == "Bit")
  {
    return 1;
  }
  if (type == "Int16" || type == "UInt16")
  {
    return 2;
  }
  if (type == "Int32" || type == "UInt32" || type == "Float32")
  {
    return 4;
  }
  if (type == "Int64" || type == "UInt64" || type == "Float64")
  {
    return 8;
  }
  return 0; // String
}

int
Base64Value(unsigned char c)
{
  if (c >= 'A' && c <= 'Z')
    return c - 'A';
  if (c >= 'a' && c <= 'z')
    return c - 'a' + 26;
  if (c >= '0' && c <= '9')
    return c - '0' + 52;
  if (c == '+')
    return 62;
  if (c == '/')
    return 63;
  return -1;
}

/** The binary data of one array: raw bytes or base64 text in [begin, end) of the file. */
class VTPData
{
public:
  VTPData(const std::string & bytes, std::size_t begin, std::size_t end, bool base64, int headerSize, bool bigEndian)
    : m_Bytes(bytes)
    , m_Begin(begin)
    , m_End(std::min(end, bytes.size()))
    , m_Base64(base64)
    , m_HeaderSize(headerSize)
    , m_BigEndian(bigEndian)
  {
    if (m_Base64)
    {
      while (m_Begin < m_End && std::isspace(static_cast<unsigned char>(m_Bytes[m_Begin])))
      {
        ++m_Begin;
      }
    }
  }

  /** The most bytes the data can hold (base64: 3 per 4 characters). */
  std::uint64_t
  Capacity() const
  {
    const std::uint64_t length = m_End > m_Begin ? m_End - m_Begin : 0;
    return m_Base64 ? length / 4 * 3 + 3 : length;
  }

  /** Header word `index` (0: the block count or byte count). VTK encodes the header as its own base64 run, so
   * its bytes are the first ones decoded either way. */
  bool
  HeaderWord(std::uint64_t index, std::uint64_t & value) const
  {
    const std::uint64_t first = index * static_cast<std::uint64_t>(m_HeaderSize);
    unsigned char       word[8] = {};
    for (int k = 0; k < m_HeaderSize; ++k)
    {
      if (!this->Byte(first + static_cast<std::uint64_t>(k), word[k]))
      {
        return false;
      }
    }
    value = 0;
    for (int k = 0; k < m_HeaderSize; ++k)
    {
      value = (value << 8) | word[m_BigEndian ? k : m_HeaderSize - 1 - k];
    }
    return true;
  }

private:
  bool
  Byte(std::uint64_t index, unsigned char & value) const
  {
    if (!m_Base64)
    {
      if (index >= m_End - std::min(m_End, m_Begin))
      {
        return false;
      }
      value = static_cast<unsigned char>(m_Bytes[m_Begin + index]);
      return true;
    }
    // Header bytes come before any padding, so plain positions work: 4 characters per 3 bytes.
    const std::uint64_t group = m_Begin + index / 3 * 4;
    if (group + 4 > m_End)
    {
      return false;
    }
    int v[4];
    for (int k = 0; k < 4; ++k)
    {
      v[k] = Base64Value(static_cast<unsigned char>(m_Bytes[group + k]));
    }
    if (v[0] < 0 || v[1] < 0)
    {
      return false;
    }
    const std::uint32_t bits = (static_cast<std::uint32_t>(v[0]) << 18) | (static_cast<std::uint32_t>(v[1]) << 12) |
                               (static_cast<std::uint32_t>(std::max(v[2], 0)) << 6) |
                               static_cast<std::uint32_t>(std::max(v[3], 0));
    value = static_cast<unsigned char>(bits >> (16 - 8 * (index % 3)));
    return true;
  }

  const std::string & m_Bytes;
  std::size_t         m_Begin;
  std::size_t         m_End;
  bool                m_Base64;
  int                 m_HeaderSize;
  bool                m_BigEndian;
};

/** Checks the header of one binary array and returns the bytes it holds once decoded (uncompressed size), or
 * an error. Compressed data: at most kMaximumCompressionRatio times its compressed size (zlib's bound). */
std::string
VTPBinarySize(const VTPData & data, bool compressed, int headerSize, std::uint64_t & size)
{
  constexpr std::uint64_t kMaximumCompressionRatio = 1100;
  const std::uint64_t     capacity = data.Capacity();
  std::uint64_t           first = 0;
  if (!data.HeaderWord(0, first))
  {
    return "data ends inside its header";
  }
  if (!compressed)
  {
    if (first > capacity - std::min<std::uint64_t>(capacity, headerSize))
    {
      return "header declares " + std::to_string(first) + " bytes, the data holds at most " + std::to_string(capacity);
    }
    size = first;
    return "";
  }
  // Compressed: [blocks][block size][last block size][compressed size of each block].
  const std::uint64_t blocks = first;
  if (blocks > capacity / static_cast<std::uint64_t>(headerSize))
  {
    return "header declares " + std::to_string(blocks) + " compressed blocks, more than the data can hold";
  }
  std::uint64_t blockSize = 0;
  std::uint64_t lastSize = 0;
  if (!data.HeaderWord(1, blockSize) || !data.HeaderWord(2, lastSize))
  {
    return "data ends inside its header";
  }
  std::uint64_t compressedTotal = 0;
  size = 0;
  for (std::uint64_t b = 0; b < blocks; ++b)
  {
    std::uint64_t compressedSize = 0;
    if (!data.HeaderWord(3 + b, compressedSize))
    {
      return "data ends inside its header";
    }
    const std::uint64_t uncompressed = (b + 1 == blocks && lastSize != 0) ? lastSize : blockSize;
    if (compressedSize > capacity || uncompressed > kMaximumCompressionRatio * (compressedSize + 64))
    {
      return "compressed block " + std::to_string(b) + " declares " + std::to_string(uncompressed) + " bytes from " +
             std::to_string(compressedSize) + ", more than compression allows";
    }
    compressedTotal += compressedSize;
    size += uncompressed;
  }
  if (compressedTotal + (3 + blocks) * static_cast<std::uint64_t>(headerSize) > capacity)
  {
    return "compressed blocks need " + std::to_string(compressedTotal) + " bytes, the data holds at most " +
           std::to_string(capacity);
  }
  return "";
}

/** ASCII values in [begin, end), counted up to `needed` (then stop: only the bound matters). */
std::uint64_t
CountWords(const std::string & bytes, std::size_t begin, std::size_t end, std::uint64_t needed)
{
  std::uint64_t count = 0;
  bool          inWord = false;
  for (std::size_t i = begin; i < end && count < needed; ++i)
  {
    const bool space = std::isspace(static_cast<unsigned char>(bytes[i])) != 0;
    count += !space && !inWord;
    inWord = !space;
  }
  return count;
}
} // namespace

std::string
CheckVTPFile(const std::string & bytes, MeshFileCounts * counts)
{
  static const char * const types[] = { "Int8",  "UInt8",  "Int16",   "UInt16",  "Int32",  "UInt32",
                                        "Int64", "UInt64", "Float32", "Float64", "String", "Bit" };
  // VTK accepts at most this many components per array; more makes vtkXMLReader::CreateArray loop for minutes.
  constexpr std::uint64_t kMaximumComponents = 4096;
  const std::size_t       appended = bytes.find("<AppendedData");
  const std::string       text = bytes.substr(0, appended);
  const std::size_t       fileStart = text.find("<VTKFile");
  if (fileStart == std::string::npos)
  {
    return "no <VTKFile> element";
  }
  const std::string fileTag = text.substr(fileStart, text.find('>', fileStart) - fileStart);
  const int         headerSize = XMLAttribute(fileTag, "header_type") == "UInt64" ? 8 : 4;
  const bool        compressed = !XMLAttribute(fileTag, "compressor").empty();
  const bool        bigEndian = XMLAttribute(fileTag, "byte_order") == "BigEndian";
  // Appended data: after the '_' that follows the tag, up to </AppendedData> (searched from the end: raw data
  // may hold any byte).
  std::size_t appendedBegin = bytes.size();
  std::size_t appendedEnd = bytes.size();
  bool        appendedBase64 = false;
  if (appended != std::string::npos)
  {
    const std::size_t close = bytes.find('>', appended);
    const std::size_t underscore = close == std::string::npos ? std::string::npos : bytes.find('_', close);
    if (underscore == std::string::npos)
    {
      return "<AppendedData> without data";
    }
    appendedBase64 = XMLAttribute(bytes.substr(appended, close - appended), "encoding") != "raw";
    appendedBegin = underscore + 1;
    const std::size_t last = bytes.rfind("</AppendedData>");
    appendedEnd = last == std::string::npos || last < appendedBegin ? bytes.size() : last;
  }

  std::uint64_t             points = 0;
  std::uint64_t             cells[4] = {}; // Verts, Lines, Strips, Polys of the current piece
  std::uint64_t             totalPoints = 0;
  std::uint64_t             totalCells = 0;
  std::string               section;
  bool                      pointsChecked = true; // VTK allocates the Piece's points whether or not an array follows
  static const char * const cellSections[] = { "Verts", "Lines", "Strips", "Polys" };
  for (std::size_t at = text.find('<'); at != std::string::npos; at = text.find('<', at + 1))
  {
    const std::size_t close = text.find('>', at);
    const std::string tag = text.substr(at, close == std::string::npos ? std::string::npos : close - at);
    std::string       name = tag.substr(1, tag.find_first_of(" \t\r\n/>", 1) - 1);
    if (tag.compare(0, 2, "</") == 0)
    {
      if (tag.compare(2, section.size(), section) == 0)
      {
        section.clear();
      }
      continue;
    }
    if (name == "Piece")
    {
      if (!pointsChecked)
      {
        return "a Piece declares " + std::to_string(points) + " points and has no Points array";
      }
      static const char * const cellNames[] = { "NumberOfVerts", "NumberOfLines", "NumberOfStrips", "NumberOfPolys" };
      if (!XMLCount(tag, "NumberOfPoints", 0, points))
      {
        return "bad NumberOfPoints '" + QuoteInputBytes(XMLAttribute(tag, "NumberOfPoints"), 30) + "'";
      }
      for (int c = 0; c < 4; ++c)
      {
        if (!XMLCount(tag, cellNames[c], 0, cells[c]))
        {
          return std::string("bad ") + cellNames[c] + " '" + QuoteInputBytes(XMLAttribute(tag, cellNames[c]), 30) + "'";
        }
        totalCells += cells[c];
      }
      totalPoints += points;
      pointsChecked = points == 0;
      continue;
    }
    if (name == "Points" || name == "PointData" || name == "CellData" || name == "FieldData" ||
        std::any_of(std::begin(cellSections), std::end(cellSections), [&](const char * s) { return name == s; }))
    {
      section = name;
      continue;
    }
    if (name != "DataArray" && name != "Array")
    {
      continue;
    }
    const std::string type = XMLAttribute(tag, "type");
    const std::string arrayName = QuoteInputBytes(XMLAttribute(tag, "Name"), 30);
    if (std::none_of(std::begin(types), std::end(types), [&](const char * t) { return type == t; }))
    {
      return "array element with unknown type '" + QuoteInputBytes(type, 30) + "'";
    }
    std::uint64_t components = 1;
    std::uint64_t tuples = 0;
    std::uint64_t offset = 0;
    bool          hasTuples = false;
    XMLAttribute(tag, "NumberOfTuples", &hasTuples);
    if (!XMLCount(tag, "NumberOfComponents", 1, components) || components == 0 || components > kMaximumComponents)
    {
      return "array '" + arrayName + "': bad NumberOfComponents '" +
             QuoteInputBytes(XMLAttribute(tag, "NumberOfComponents"), 30) + "' (1 to " +
             std::to_string(kMaximumComponents) + ")";
    }
    if (!XMLCount(tag, "NumberOfTuples", 0, tuples) || !XMLCount(tag, "offset", 0, offset))
    {
      return "array '" + arrayName + "': bad NumberOfTuples or offset";
    }
    // The values VTK allocates for the array before reading it.
    bool known = true;
    if (section == "Points" || section == "PointData")
    {
      tuples = points;
    }
    else if (section == "CellData")
    {
      tuples = cells[0] + cells[1] + cells[2] + cells[3];
    }
    else if (section == "FieldData")
    {
      known = hasTuples;
    }
    else
    {
      const auto * s =
        std::find_if(std::begin(cellSections), std::end(cellSections), [&](const char * c) { return section == c; });
      // Cell offsets: one per cell; connectivity: as many as the offsets say (its header still bounds it).
      known = s != std::end(cellSections) && XMLAttribute(tag, "Name") == "offsets";
      tuples = known ? cells[s - std::begin(cellSections)] : 0;
    }
    const std::uint64_t values = ResourceLimits::SaturatingBytes({ tuples }, components);
    const int           typeSize = VTPTypeSize(type);
    if (typeSize == 0)
    {
      continue; // strings: VTK reads them as they come
    }
    const std::uint64_t needed = type == "Bit" ? values / 8 + 1 : ResourceLimits::SaturatingBytes({ values }, typeSize);
    const std::string   format = XMLAttribute(tag, "format");
    std::uint64_t       holds = 0;
    if (format == "ascii")
    {
      const std::size_t   begin = close == std::string::npos ? text.size() : close + 1;
      const std::size_t   end = std::min(text.find('<', begin), text.size());
      const std::uint64_t words = CountWords(text, begin, end, values);
      if (known && words < values)
      {
        return "array '" + arrayName + "' declares " + std::to_string(values) + " values, holds " +
               std::to_string(words);
      }
      pointsChecked = pointsChecked || section == "Points";
      continue;
    }
    std::string problem;
    if (format == "appended")
    {
      if (appended == std::string::npos || offset > appendedEnd - appendedBegin)
      {
        return "array '" + arrayName + "': offset " + std::to_string(offset) + " beyond the appended data";
      }
      const VTPData data(bytes, appendedBegin + offset, appendedEnd, appendedBase64, headerSize, bigEndian);
      problem = VTPBinarySize(data, compressed, headerSize, holds);
    }
    else if (format == "binary")
    {
      const std::size_t begin = close == std::string::npos ? text.size() : close + 1;
      const VTPData     data(bytes, begin, std::min(text.find('<', begin), text.size()), true, headerSize, bigEndian);
      problem = VTPBinarySize(data, compressed, headerSize, holds);
    }
    else
    {
      return "array '" + arrayName + "': unknown format '" + QuoteInputBytes(format, 30) + "'";
    }
    if (!problem.empty())
    {
      return "array '" + arrayName + "': " + problem;
    }
    pointsChecked = pointsChecked || section == "Points";
    if (known && holds < needed)
    {
      return "array '" + arrayName + "' declares " + std::to_string(values) + " values (" + std::to_string(needed) +
             " bytes), its data holds " + std::to_string(holds);
    }
  }
  if (!pointsChecked)
  {
    return "a Piece declares " + std::to_string(points) + " points and has no Points array";
  }
  if (counts != nullptr)
  {
    counts->Points = totalPoints;
    counts->Cells = totalCells;
  }
  return "";
}
} // namespace detail
} // namespace cf
