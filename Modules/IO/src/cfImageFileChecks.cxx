#include "cfImageFileChecks.h"

#include "cfMacro.h"
#include "cfResourceLimits.h"
#include "cfStringUtilities.h"

#include <gdcmDicts.h>
#include <gdcmGlobal.h>
#include <gdcmVR.h>

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <vector>

namespace fs = std::filesystem;

namespace cf
{
namespace detail
{
namespace
{
/** Headers are read from this prefix of the file: a header that does not end within it is damage. */
constexpr std::size_t HeaderPrefixBytes = 1u << 20;
/** NrrdIO formats a field's text into its error messages with vsprintf into fixed buffers of about 2 KB;
 * a field line no longer than this cannot overflow them. MetaIO's field values are bounded likewise. */
constexpr std::size_t MaximumFieldLineLength = 1024;
/** zlib's deflate cannot compress better than about 1032:1; bzip2 is similar. */
constexpr std::uint64_t MaximumCompressionRatio = 1100;
/** Compressed streams' own headers and trailers. */
constexpr std::uint64_t CompressionSlackBytes = 4096;

[[noreturn]] void
Fail(const std::string & path, const std::string & problem)
{
  cfThrowMacro(path << ": " << problem);
}

std::string
ReadPrefix(const std::string & path, std::size_t bytes)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    Fail(path, "cannot open (not readable)");
  }
  std::string data(bytes, '\0');
  in.read(&data[0], static_cast<std::streamsize>(bytes));
  data.resize(static_cast<std::size_t>(in.gcount()));
  return data;
}

std::uint64_t
FileSize(const std::string & path)
{
  std::error_code ec;
  const auto      size = fs::file_size(path, ec);
  return ec ? 0 : static_cast<std::uint64_t>(size);
}

std::vector<std::string>
Words(const std::string & s)
{
  std::istringstream       in(s);
  std::vector<std::string> words;
  std::string              w;
  while (in >> w)
  {
    words.push_back(w);
  }
  return words;
}

bool
ParseDouble(const std::string & text, double & value)
{
  if (text.empty())
  {
    return false;
  }
  errno = 0;
  char * end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size();
}

bool
ParseInteger(const std::string & text, long long & value)
{
  if (text.empty())
  {
    return false;
  }
  errno = 0;
  char * end = nullptr;
  value = std::strtoll(text.c_str(), &end, 10);
  return errno == 0 && end == text.c_str() + text.size();
}

/** True when every byte is printable ASCII or a tab. */
bool
IsText(const std::string & line)
{
  return std::all_of(line.begin(), line.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return c == '\t' || (u >= 0x20 && u < 0x7f);
  });
}

/** Text that may carry non-ASCII characters (UTF-8 names in key/value pairs and comments), not control bytes. */
bool
IsTextOrUTF8(const std::string & line)
{
  return std::all_of(line.begin(), line.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return c == '\t' || (u >= 0x20 && u != 0x7f);
  });
}

std::string
DescribeSizes(const std::vector<std::uint64_t> & sizes)
{
  std::ostringstream out;
  for (std::size_t i = 0; i < sizes.size(); ++i)
  {
    out << (i ? " x " : "") << sizes[i];
  }
  return out.str();
}

/** The data present (after the header) against what the sizes declare, for raw and compressed encodings. */
void
CheckDataBytes(const std::string & path, const std::vector<std::uint64_t> & sizes, std::uint64_t bytesPerVoxel,
               std::uint64_t available, bool compressed, const std::string & where)
{
  std::uint64_t voxels = 1;
  for (const auto s : sizes)
  {
    voxels = ResourceLimits::SaturatingBytes({ voxels, s }, 1);
  }
  const std::uint64_t declared = ResourceLimits::SaturatingBytes({ voxels }, bytesPerVoxel);
  const std::string   what = "sizes " + DescribeSizes(sizes) + " of " + std::to_string(bytesPerVoxel) +
                           "-byte voxels declare " + ResourceLimits::FormatBytes(declared);
  if (!compressed && available < declared)
  {
    Fail(path,
         what + " but " + where + " holds " + ResourceLimits::FormatBytes(available) +
           " (truncated file or damaged sizes)");
  }
  if (compressed &&
      declared > ResourceLimits::SaturatingBytes({ available }, MaximumCompressionRatio) + CompressionSlackBytes)
  {
    Fail(path,
         what + ", more than " + ResourceLimits::FormatBytes(available) + " of compressed data in " + where +
           " can hold (damaged sizes)");
  }
}

/** A data file named in a header, relative to the header's folder. */
std::string
DataFilePath(const std::string & header, const std::string & name)
{
  const fs::path p(name);
  return p.is_absolute() ? name : (fs::path(header).parent_path() / p).string();
}

// ------------------------------------------------------------------------------------------------------ NRRD
std::uint64_t
NRRDTypeSize(const std::string & type)
{
  static const std::map<std::string, std::uint64_t> sizes = {
    { "signed char", 1 },
    { "int8", 1 },
    { "int8_t", 1 },
    { "uchar", 1 },
    { "unsigned char", 1 },
    { "uint8", 1 },
    { "uint8_t", 1 },
    { "short", 2 },
    { "short int", 2 },
    { "signed short", 2 },
    { "signed short int", 2 },
    { "int16", 2 },
    { "int16_t", 2 },
    { "ushort", 2 },
    { "unsigned short", 2 },
    { "unsigned short int", 2 },
    { "uint16", 2 },
    { "uint16_t", 2 },
    { "int", 4 },
    { "signed int", 4 },
    { "int32", 4 },
    { "int32_t", 4 },
    { "uint", 4 },
    { "unsigned int", 4 },
    { "uint32", 4 },
    { "uint32_t", 4 },
    { "longlong", 8 },
    { "long long", 8 },
    { "long long int", 8 },
    { "signed long long", 8 },
    { "signed long long int", 8 },
    { "int64", 8 },
    { "int64_t", 8 },
    { "ulonglong", 8 },
    { "unsigned long long", 8 },
    { "unsigned long long int", 8 },
    { "uint64", 8 },
    { "uint64_t", 8 },
    { "float", 4 },
    { "double", 8 },
  };
  const auto found = sizes.find(ToLower(type));
  return found == sizes.end() ? 0 : found->second;
}

/** "(a,b,c)" → the numbers; false when malformed. */
bool
ParseNRRDVector(const std::string & text, std::vector<double> & values)
{
  values.clear();
  if (text.size() < 2 || text.front() != '(' || text.back() != ')')
  {
    return false;
  }
  std::stringstream parts(text.substr(1, text.size() - 2));
  std::string       part;
  while (std::getline(parts, part, ','))
  {
    double v = 0.0;
    if (!ParseDouble(Trim(part), v))
    {
      return false;
    }
    values.push_back(v);
  }
  return !values.empty();
}

/** Splits "(1,0,0) none (0, 1, 0)" into vectors and "none", spaces inside parentheses allowed. */
bool
SplitNRRDVectors(const std::string & text, std::vector<std::string> & items)
{
  items.clear();
  std::size_t i = 0;
  while (i < text.size())
  {
    if (text[i] == ' ' || text[i] == '\t')
    {
      ++i;
      continue;
    }
    if (text[i] == '(')
    {
      const auto close = text.find(')', i);
      if (close == std::string::npos)
      {
        return false;
      }
      items.push_back(text.substr(i, close - i + 1));
      i = close + 1;
      continue;
    }
    const auto end = text.find_first_of(" \t", i);
    items.push_back(text.substr(i, end == std::string::npos ? std::string::npos : end - i));
    i = end == std::string::npos ? text.size() : end;
  }
  return true;
}

int
NRRDSpaceDimension(const std::string & space)
{
  static const std::map<std::string, int> spaces = {
    { "right-anterior-superior", 3 },
    { "ras", 3 },
    { "left-anterior-superior", 3 },
    { "las", 3 },
    { "left-posterior-superior", 3 },
    { "lps", 3 },
    { "scanner-xyz", 3 },
    { "3d-right-handed", 3 },
    { "3d-left-handed", 3 },
    { "right-anterior-superior-time", 4 },
    { "rast", 4 },
    { "left-anterior-superior-time", 4 },
    { "last", 4 },
    { "left-posterior-superior-time", 4 },
    { "lpst", 4 },
    { "scanner-xyz-time", 4 },
    { "3d-right-handed-time", 4 },
    { "3d-left-handed-time", 4 },
  };
  const auto found = spaces.find(ToLower(space));
  return found == spaces.end() ? 0 : found->second;
}

DeclaredImageData
CheckNRRD(const std::string & path)
{
  static const std::vector<std::string> knownFields = { "content",      "number",
                                                        "type",         "block size",
                                                        "blocksize",    "dimension",
                                                        "space",        "space dimension",
                                                        "sizes",        "spacings",
                                                        "thicknesses",  "axis mins",
                                                        "axismins",     "axis maxs",
                                                        "axismaxs",     "space directions",
                                                        "centers",      "centerings",
                                                        "kinds",        "labels",
                                                        "units",        "min",
                                                        "max",          "old min",
                                                        "oldmin",       "old max",
                                                        "oldmax",       "endian",
                                                        "encoding",     "line skip",
                                                        "lineskip",     "byte skip",
                                                        "byteskip",     "sample units",
                                                        "sampleunits",  "space units",
                                                        "space origin", "measurement frame",
                                                        "data file",    "datafile" };
  const std::string                     head = ReadPrefix(path, HeaderPrefixBytes);
  const auto                            fileSize = FileSize(path);
  if (head.size() < 8 || head.compare(0, 7, "NRRD000") != 0 || head[7] < '1' || head[7] > '5')
  {
    Fail(path, "not a NRRD file (the first line is not NRRD0001 to NRRD0005)");
  }
  std::map<std::string, std::string> fields;
  std::size_t                        position = head.find('\n');
  bool                               ended = false;
  int                                lineNumber = 1;
  while (position != std::string::npos && position + 1 <= head.size())
  {
    const std::size_t start = position + 1;
    const std::size_t newline = head.find('\n', start);
    if (newline == std::string::npos && fileSize > head.size())
    {
      break; // the header runs past the prefix
    }
    std::string line = head.substr(start, newline == std::string::npos ? std::string::npos : newline - start);
    position = newline;
    ++lineNumber;
    if (!line.empty() && line.back() == '\r')
    {
      line.pop_back();
    }
    if (line.empty())
    {
      ended = newline != std::string::npos;
      if (ended)
      {
        position = newline + 1;
      }
      break;
    }
    const std::string where = "header line " + std::to_string(lineNumber) + " ('" + QuoteInputBytes(line) + "')";
    if (line[0] == '#' || line.find(":=") != std::string::npos)
    {
      if (!IsTextOrUTF8(line))
      {
        Fail(path, where + " holds binary bytes (is the blank line that ends the header missing?)");
      }
      continue;
    }
    if (!IsText(line))
    {
      Fail(path, where + " holds binary bytes (is the blank line that ends the header missing?)");
    }
    if (line.size() > MaximumFieldLineLength)
    {
      Fail(path,
           where + " is " + std::to_string(line.size()) + " characters long (at most " +
             std::to_string(MaximumFieldLineLength) + " for a NRRD field)");
    }
    const auto        colon = line.find(": ");
    const std::string name = colon == std::string::npos ? "" : ToLower(Trim(line.substr(0, colon)));
    if (colon == std::string::npos || std::find(knownFields.begin(), knownFields.end(), name) == knownFields.end())
    {
      Fail(path, where + " is not a NRRD field ('<field>: <value>' or '<key>:=<value>')");
    }
    if (!fields.emplace(name, Trim(line.substr(colon + 2))).second)
    {
      Fail(path, where + ": the field '" + name + "' appears twice");
    }
    if ((name == "data file" || name == "datafile") && fields[name].rfind("LIST", 0) == 0)
    {
      ended = true; // the lines that follow name the data files, one per line
      break;
    }
  }
  const auto field = [&fields](const std::string & a, const std::string & b = "") -> const std::string * {
    auto found = fields.find(a);
    if (found == fields.end() && !b.empty())
    {
      found = fields.find(b);
    }
    return found == fields.end() ? nullptr : &found->second;
  };
  const std::string * dataFile = field("data file", "datafile");
  if (!ended && dataFile == nullptr)
  {
    Fail(path,
         fileSize > head.size() ? "the NRRD header does not end within the first " +
                                    ResourceLimits::FormatBytes(HeaderPrefixBytes) + " (no blank line)"
                                : std::string("the NRRD header does not end with a blank line before the data"));
  }
  for (const char * required : { "type", "dimension", "sizes", "encoding" })
  {
    if (field(required) == nullptr)
    {
      Fail(path, std::string("the NRRD header has no '") + required + "' field");
    }
  }
  const std::uint64_t typeSize = NRRDTypeSize(*field("type"));
  if (typeSize == 0)
  {
    Fail(path, "NRRD type '" + QuoteInputBytes(*field("type")) + "' is not a scalar type ITK reads");
  }
  long long dimension = 0;
  if (!ParseInteger(*field("dimension"), dimension) || dimension < 1 || dimension > 16)
  {
    Fail(path, "NRRD dimension '" + QuoteInputBytes(*field("dimension")) + "' is not a number from 1 to 16");
  }
  const auto sizeWords = Words(*field("sizes"));
  if (static_cast<long long>(sizeWords.size()) != dimension)
  {
    Fail(path,
         "NRRD sizes '" + QuoteInputBytes(*field("sizes")) + "' do not give " + std::to_string(dimension) +
           " sizes (the dimension)");
  }
  std::vector<std::uint64_t> sizes;
  for (const auto & w : sizeWords)
  {
    long long s = 0;
    if (!ParseInteger(w, s) || s < 1)
    {
      Fail(path, "NRRD sizes '" + QuoteInputBytes(*field("sizes")) + "' are not positive integers");
    }
    sizes.push_back(static_cast<std::uint64_t>(s));
  }
  int spaceDimension = 0;
  if (const auto * space = field("space"))
  {
    spaceDimension = NRRDSpaceDimension(*space);
    if (spaceDimension == 0)
    {
      Fail(path, "NRRD space '" + QuoteInputBytes(*space) + "' is not a space NRRD defines");
    }
  }
  if (const auto * sd = field("space dimension"))
  {
    long long n = 0;
    if (!ParseInteger(*sd, n) || n < 1 || n > 16 || (spaceDimension != 0 && n != spaceDimension))
    {
      Fail(path, "NRRD space dimension '" + QuoteInputBytes(*sd) + "' is not a number from 1 to 16 matching the space");
    }
    spaceDimension = static_cast<int>(n);
  }
  if (const auto * directions = field("space directions"))
  {
    std::vector<std::string> items;
    if (spaceDimension == 0)
    {
      Fail(path, "NRRD space directions without a space or space dimension field");
    }
    if (!SplitNRRDVectors(*directions, items) || static_cast<long long>(items.size()) != dimension)
    {
      Fail(path, "NRRD space directions do not give one vector or 'none' per axis (" + std::to_string(dimension) + ")");
    }
    for (std::size_t axis = 0; axis < items.size(); ++axis)
    {
      std::vector<double> v;
      if (ToLower(items[axis]) == "none")
      {
        continue;
      }
      if (!ParseNRRDVector(items[axis], v) || static_cast<int>(v.size()) != spaceDimension)
      {
        Fail(path,
             "NRRD space direction of axis " + std::to_string(axis) + " '" + QuoteInputBytes(items[axis]) +
               "' is not a vector of " + std::to_string(spaceDimension) + " numbers");
      }
      double length = 0.0;
      for (const double x : v)
      {
        if (!std::isfinite(x))
        {
          Fail(path, "NRRD space direction of axis " + std::to_string(axis) + " holds a non-finite number");
        }
        length += x * x;
      }
      if (!(length > 0.0))
      {
        Fail(path, "NRRD space direction of axis " + std::to_string(axis) + " is zero (a voxel spacing of 0)");
      }
    }
  }
  if (const auto * origin = field("space origin"))
  {
    std::vector<double> v;
    if (!ParseNRRDVector(*origin, v) || (spaceDimension != 0 && static_cast<int>(v.size()) != spaceDimension))
    {
      Fail(path,
           "NRRD space origin '" + QuoteInputBytes(*origin) + "' is not a vector of " + std::to_string(spaceDimension) +
             " numbers");
    }
    if (!std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); }))
    {
      Fail(path, "NRRD space origin holds a non-finite number");
    }
  }
  for (const char * perAxis : { "spacings", "thicknesses", "kinds", "centers", "centerings" })
  {
    if (const auto * value = field(perAxis))
    {
      if (static_cast<long long>(Words(*value).size()) != dimension)
      {
        Fail(path,
             std::string("NRRD ") + perAxis + " do not give one value per axis (" + std::to_string(dimension) + ")");
      }
    }
  }
  long long byteSkip = 0;
  if (const auto * skip = field("byte skip", "byteskip"))
  {
    if (!ParseInteger(*skip, byteSkip) || byteSkip < -1)
    {
      Fail(path, "NRRD byte skip '" + QuoteInputBytes(*skip) + "' is not an integer of -1 or more");
    }
  }
  if (const auto * skip = field("line skip", "lineskip"))
  {
    long long lines = 0;
    if (!ParseInteger(*skip, lines) || lines < 0 || lines > 1000000)
    {
      Fail(path, "NRRD line skip '" + QuoteInputBytes(*skip) + "' is not an integer from 0 to 10^6");
    }
  }
  const std::string encoding = ToLower(*field("encoding"));
  const bool        compressed = encoding == "gzip" || encoding == "gz" || encoding == "bzip2" || encoding == "bz2";
  const bool        raw = encoding == "raw";
  const bool        text = encoding == "ascii" || encoding == "text" || encoding == "txt";
  const bool        hex = encoding == "hex";
  if (!compressed && !raw && !text && !hex)
  {
    Fail(path, "NRRD encoding '" + QuoteInputBytes(encoding) + "' is not raw, ascii, hex, gzip or bzip2");
  }
  if (byteSkip == -1 && !raw)
  {
    Fail(path, "NRRD byte skip -1 is only allowed with raw encoding");
  }
  if (const auto * e = field("endian"))
  {
    if (ToLower(*e) != "little" && ToLower(*e) != "big")
    {
      Fail(path, "NRRD endian '" + QuoteInputBytes(*e) + "' is not little or big");
    }
  }

  DeclaredImageData declared;
  declared.BytesPerVoxel = typeSize;
  declared.Voxels = 1;
  for (const auto s : sizes)
  {
    declared.Voxels = ResourceLimits::SaturatingBytes({ declared.Voxels, s }, 1);
  }
  std::string   dataPath = path;
  std::uint64_t available = 0;
  if (dataFile != nullptr)
  {
    const auto words = Words(*dataFile);
    if (words.empty())
    {
      Fail(path, "NRRD data file field is empty");
    }
    if (words.size() > 1 || words[0] == "LIST")
    {
      // Several data files ("<format> <min> <max> <step>" or LIST): NrrdIO loops over the files it is given.
      if (words[0] != "LIST")
      {
        long long first = 0, last = 0, step = 0;
        if (words.size() < 4 || !ParseInteger(words[1], first) || !ParseInteger(words[2], last) ||
            !ParseInteger(words[3], step) || step == 0 || (last - first) / step < 0 ||
            static_cast<std::uint64_t>((last - first) / step + 1) > sizes.back())
        {
          Fail(path,
               "NRRD data file '" + QuoteInputBytes(*dataFile) +
                 "' is not '<format> <min> <max> <step>' naming at most one file per slice");
        }
      }
      return declared;
    }
    dataPath = DataFilePath(path, words[0]);
    std::error_code ec;
    if (!fs::is_regular_file(dataPath, ec))
    {
      Fail(path, "NRRD data file '" + QuoteInputBytes(words[0], 200) + "' does not exist");
    }
    available = FileSize(dataPath);
  }
  else
  {
    available = fileSize - std::min<std::uint64_t>(fileSize, position);
  }
  if (byteSkip > 0)
  {
    available -= std::min<std::uint64_t>(available, static_cast<std::uint64_t>(byteSkip));
  }
  const std::string where = dataPath == path ? "the file after its header" : "the data file";
  if (raw || compressed)
  {
    CheckDataBytes(path, sizes, typeSize, available, compressed, where);
  }
  else if (declared.Voxels > (hex ? available / (2 * typeSize) : available))
  {
    Fail(path,
         "sizes " + DescribeSizes(sizes) + " declare " + std::to_string(declared.Voxels) + " values but " + where +
           " holds only " + ResourceLimits::FormatBytes(available) + " of text (truncated file or damaged sizes)");
  }
  return declared;
}

// ------------------------------------------------------------------------------------------------- MetaImage
std::uint64_t
MetaTypeSize(std::string type)
{
  static const std::map<std::string, std::uint64_t> sizes = {
    { "MET_CHAR", 1 },      { "MET_UCHAR", 1 },      { "MET_SHORT", 2 }, { "MET_USHORT", 2 },
    { "MET_INT", 4 },       { "MET_UINT", 4 },       { "MET_LONG", 4 },  { "MET_ULONG", 4 },
    { "MET_LONG_LONG", 8 }, { "MET_ULONG_LONG", 8 }, { "MET_FLOAT", 4 }, { "MET_DOUBLE", 8 },
  };
  const auto array = type.find("_ARRAY");
  if (array != std::string::npos && array + 6 == type.size())
  {
    type.resize(array);
  }
  const auto found = sizes.find(type);
  return found == sizes.end() ? 0 : found->second;
}

DeclaredImageData
CheckMetaImage(const std::string & path)
{
  const std::string                  head = ReadPrefix(path, HeaderPrefixBytes);
  const auto                         fileSize = FileSize(path);
  std::map<std::string, std::string> fields;
  std::size_t                        start = 0;
  std::size_t                        dataStart = 0;
  int                                lineNumber = 0;
  while (start < head.size())
  {
    const auto  newline = head.find('\n', start);
    std::string line = head.substr(start, newline == std::string::npos ? std::string::npos : newline - start);
    ++lineNumber;
    start = newline == std::string::npos ? head.size() : newline + 1;
    if (!line.empty() && line.back() == '\r')
    {
      line.pop_back();
    }
    const std::string where = "header line " + std::to_string(lineNumber) + " ('" + QuoteInputBytes(line) + "')";
    if (!IsTextOrUTF8(line))
    {
      Fail(path, where + " holds binary bytes before ElementDataFile ends the header");
    }
    if (line.size() > MaximumFieldLineLength)
    {
      Fail(path,
           where + " is " + std::to_string(line.size()) + " characters long (at most " +
             std::to_string(MaximumFieldLineLength) + ")");
    }
    if (Trim(line).empty())
    {
      continue;
    }
    const auto equals = line.find('=');
    if (equals == std::string::npos)
    {
      Fail(path, where + " is not a MetaImage field ('Key = Value')");
    }
    const std::string key = Trim(line.substr(0, equals));
    fields[key] = Trim(line.substr(equals + 1));
    if (key == "ElementDataFile")
    {
      dataStart = start;
      break;
    }
  }
  if (fields.count("ElementDataFile") == 0)
  {
    Fail(path, "the MetaImage header has no ElementDataFile field (truncated or damaged header)");
  }
  long long dimensions = 0;
  if (fields.count("NDims") == 0 || !ParseInteger(fields["NDims"], dimensions) || dimensions < 1 || dimensions > 10)
  {
    Fail(path, "MetaImage NDims '" + QuoteInputBytes(fields["NDims"]) + "' is not a number from 1 to 10");
  }
  const auto numbers = [&](const std::string & key, std::size_t count, bool integer) {
    const auto words = Words(fields[key]);
    if (words.size() != count)
    {
      Fail(path,
           "MetaImage " + key + " '" + QuoteInputBytes(fields[key]) + "' does not give " + std::to_string(count) +
             " numbers");
    }
    std::vector<double> values;
    for (const auto & w : words)
    {
      double    v = 0.0;
      long long i = 0;
      if (integer ? !(ParseInteger(w, i) && i >= 1) : !(ParseDouble(w, v) && std::isfinite(v)))
      {
        Fail(path,
             "MetaImage " + key + " '" + QuoteInputBytes(fields[key]) + "' holds " +
               (integer ? "a value that is not a positive integer" : "a value that is not a finite number"));
      }
      values.push_back(integer ? static_cast<double>(i) : v);
    }
    return values;
  };
  if (fields.count("DimSize") == 0)
  {
    Fail(path, "the MetaImage header has no DimSize field");
  }
  std::vector<std::uint64_t> sizes;
  for (const auto & w : Words(fields["DimSize"]))
  {
    long long s = 0;
    if (!ParseInteger(w, s) || s < 1)
    {
      Fail(path, "MetaImage DimSize '" + QuoteInputBytes(fields["DimSize"]) + "' are not positive integers");
    }
    sizes.push_back(static_cast<std::uint64_t>(s));
  }
  if (static_cast<long long>(sizes.size()) != dimensions)
  {
    Fail(path,
         "MetaImage DimSize '" + QuoteInputBytes(fields["DimSize"]) + "' does not give NDims (" +
           std::to_string(dimensions) + ") sizes");
  }
  const auto n = static_cast<std::size_t>(dimensions);
  for (const char * key : { "ElementSpacing", "ElementSize", "Offset", "Origin", "Position", "CenterOfRotation" })
  {
    if (fields.count(key) != 0)
    {
      numbers(key, n, false);
    }
  }
  for (const char * key : { "TransformMatrix", "Rotation", "Orientation" })
  {
    if (fields.count(key) != 0)
    {
      numbers(key, n * n, false);
    }
  }
  const std::uint64_t typeSize = MetaTypeSize(fields["ElementType"]);
  if (typeSize == 0)
  {
    Fail(path, "MetaImage ElementType '" + QuoteInputBytes(fields["ElementType"]) + "' is not a type ITK reads");
  }
  std::uint64_t channels = 1;
  if (fields.count("ElementNumberOfChannels") != 0)
  {
    channels = static_cast<std::uint64_t>(numbers("ElementNumberOfChannels", 1, true)[0]);
    if (channels > 64)
    {
      Fail(path, "MetaImage ElementNumberOfChannels " + std::to_string(channels) + " is more than 64");
    }
  }
  const bool compressed = ToLower(fields["CompressedData"]) == "true";
  long long  headerSize = 0;
  if (fields.count("HeaderSize") != 0 && (!ParseInteger(fields["HeaderSize"], headerSize) || headerSize < -1))
  {
    Fail(path, "MetaImage HeaderSize '" + QuoteInputBytes(fields["HeaderSize"]) + "' is not an integer of -1 or more");
  }
  DeclaredImageData declared;
  declared.BytesPerVoxel = typeSize * channels;
  declared.Voxels = 1;
  for (const auto s : sizes)
  {
    declared.Voxels = ResourceLimits::SaturatingBytes({ declared.Voxels, s }, 1);
  }
  const std::string dataFile = fields["ElementDataFile"];
  std::uint64_t     available = 0;
  std::string       where = "the file after its header";
  if (dataFile == "LOCAL")
  {
    available = fileSize - std::min<std::uint64_t>(fileSize, dataStart);
  }
  else if (dataFile.rfind("LIST", 0) == 0 || dataFile.find('%') != std::string::npos)
  {
    return declared; // one file per slice: each is read, and checked, by MetaIO against its own size
  }
  else
  {
    const std::string dataPath = DataFilePath(path, dataFile);
    std::error_code   ec;
    if (!fs::is_regular_file(dataPath, ec))
    {
      Fail(path, "MetaImage ElementDataFile '" + QuoteInputBytes(dataFile, 200) + "' does not exist");
    }
    available = FileSize(dataPath);
    where = "the data file";
  }
  if (headerSize > 0)
  {
    available -= std::min<std::uint64_t>(available, static_cast<std::uint64_t>(headerSize));
  }
  if (compressed && fields.count("CompressedDataSize") != 0)
  {
    long long size = 0;
    if (!ParseInteger(fields["CompressedDataSize"], size) || size < 0 || static_cast<std::uint64_t>(size) > available)
    {
      Fail(path,
           "MetaImage CompressedDataSize '" + QuoteInputBytes(fields["CompressedDataSize"]) +
             "' is not a size within the data present");
    }
    available = static_cast<std::uint64_t>(size);
  }
  CheckDataBytes(path, sizes, declared.BytesPerVoxel, available, compressed, where);
  return declared;
}

// ----------------------------------------------------------------------------------------------------- NIfTI
std::uint64_t
NIfTITypeSize(int datatype)
{
  switch (datatype)
  {
    case 2:   // uint8
    case 256: // int8
      return 1;
    case 4:   // int16
    case 512: // uint16
      return 2;
    case 128: // rgb24
      return 3;
    case 8:    // int32
    case 16:   // float32
    case 768:  // uint32
    case 2304: // rgba32
      return 4;
    case 32:   // complex64
    case 64:   // float64
    case 1024: // int64
    case 1280: // uint64
      return 8;
    case 1536: // float128
    case 1792: // complex128
      return 16;
    case 2048: // complex256
      return 32;
    default:
      return 0;
  }
}

template <typename T>
T
ReadValue(const std::string & header, std::size_t offset, bool swap)
{
  T value;
  std::memcpy(&value, header.data() + offset, sizeof(T));
  if (swap)
  {
    auto * bytes = reinterpret_cast<unsigned char *>(&value);
    std::reverse(bytes, bytes + sizeof(T));
  }
  return value;
}

bool
IsGzip(const std::string & prefix)
{
  return prefix.size() >= 2 && static_cast<unsigned char>(prefix[0]) == 0x1f &&
         static_cast<unsigned char>(prefix[1]) == 0x8b;
}

DeclaredImageData
CheckNIfTI(const std::string & path)
{
  constexpr std::size_t Header2Bytes = 540;
  std::string           header = ReadPrefix(path, Header2Bytes);
  const bool            gzipped = IsGzip(header);
  if (gzipped)
  {
    gzFile in = gzopen(path.c_str(), "rb");
    if (in == nullptr)
    {
      Fail(path, "cannot open (not readable)");
    }
    header.assign(Header2Bytes, '\0');
    const int got = gzread(in, &header[0], static_cast<unsigned>(Header2Bytes));
    gzclose(in);
    header.resize(got > 0 ? static_cast<std::size_t>(got) : 0);
  }
  if (header.size() < 348)
  {
    Fail(path, "NIfTI header is " + std::to_string(header.size()) + " bytes, 348 or more expected (truncated file)");
  }
  const auto sizeofHeader = ReadValue<std::int32_t>(header, 0, false);
  bool       swap = false;
  int        version = 0;
  for (const bool s : { false, true })
  {
    const auto value = ReadValue<std::int32_t>(header, 0, s);
    if (value == 348 || (value == 540 && header.size() >= Header2Bytes))
    {
      swap = s;
      version = value == 348 ? 1 : 2;
      break;
    }
  }
  if (version == 0)
  {
    Fail(path, "not a NIfTI file (header size field is " + std::to_string(sizeofHeader) + ", 348 or 540 expected)");
  }
  std::array<std::int64_t, 8> dim{};
  std::array<double, 8>       pixdim{};
  int                         datatype = 0;
  double                      voxOffset = 0.0;
  if (version == 1)
  {
    for (int i = 0; i < 8; ++i)
    {
      dim[i] = ReadValue<std::int16_t>(header, 40 + 2 * i, swap);
      pixdim[i] = ReadValue<float>(header, 76 + 4 * i, swap);
    }
    datatype = ReadValue<std::int16_t>(header, 70, swap);
    voxOffset = ReadValue<float>(header, 108, swap);
  }
  else
  {
    for (int i = 0; i < 8; ++i)
    {
      dim[i] = ReadValue<std::int64_t>(header, 16 + 8 * i, swap);
      pixdim[i] = ReadValue<double>(header, 104 + 8 * i, swap);
    }
    datatype = ReadValue<std::int16_t>(header, 12, swap);
    voxOffset = static_cast<double>(ReadValue<std::int64_t>(header, 168, swap));
  }
  if (dim[0] < 1 || dim[0] > 7)
  {
    Fail(path, "NIfTI dim[0] (the number of dimensions) is " + std::to_string(dim[0]) + ", 1 to 7 expected");
  }
  std::vector<std::uint64_t> sizes;
  for (int i = 1; i <= dim[0]; ++i)
  {
    if (dim[i] < 1)
    {
      Fail(path,
           "NIfTI dim[" + std::to_string(i) + "] is " + std::to_string(dim[i]) + " (a size of 1 or more expected)");
    }
    if (!std::isfinite(pixdim[i]))
    {
      Fail(path, "NIfTI pixdim[" + std::to_string(i) + "] (a voxel spacing) is not a finite number");
    }
    sizes.push_back(static_cast<std::uint64_t>(dim[i]));
  }
  {
    // ITK's NIfTI IO takes the direction from the qform or sform (through an SVD that aborts the program on a
    // NaN or infinity, VNL's assert_finite): each must be finite, and small enough that NIfTI's float arithmetic
    // on them stays finite. pixdim[0] is qfac; pixdim[1..3] scale the qform's rotation.
    constexpr double Largest = 1e12;
    const auto       check = [&](const std::string & field, double value) {
      if (!std::isfinite(value) || std::abs(value) > Largest)
      {
        Fail(path, "NIfTI " + field + " is " + (std::isfinite(value) ? "beyond 1e12" : "not a finite number"));
      }
    };
    const bool v1 = version == 1;
    const int  qformCode = v1 ? ReadValue<std::int16_t>(header, 252, swap) : ReadValue<std::int32_t>(header, 344, swap);
    const int  sformCode = v1 ? ReadValue<std::int16_t>(header, 254, swap) : ReadValue<std::int32_t>(header, 348, swap);
    const auto value = [&](std::size_t offset1, std::size_t offset2) {
      return v1 ? static_cast<double>(ReadValue<float>(header, offset1, swap))
                : ReadValue<double>(header, offset2, swap);
    };
    for (int i = 0; i <= 3; ++i)
    {
      check("pixdim[" + std::to_string(i) + "]", pixdim[i]);
    }
    if (qformCode > 0)
    {
      const char * names[6] = { "quatern_b", "quatern_c", "quatern_d", "qoffset_x", "qoffset_y", "qoffset_z" };
      for (std::size_t i = 0; i < 6; ++i)
      {
        check(names[i], value(256 + 4 * i, 352 + 8 * i));
      }
    }
    if (sformCode > 0)
    {
      for (std::size_t i = 0; i < 12; ++i)
      {
        check(std::string("srow_") + "xyz"[i / 4] + "[" + std::to_string(i % 4) + "]", value(280 + 4 * i, 400 + 8 * i));
      }
    }
  }
  const std::uint64_t typeSize = NIfTITypeSize(datatype);
  if (typeSize == 0)
  {
    Fail(path, "NIfTI datatype " + std::to_string(datatype) + " is not a type NIfTI defines");
  }
  if (!std::isfinite(voxOffset) || voxOffset < 0.0 || voxOffset > 1e15)
  {
    Fail(path, "NIfTI vox_offset " + std::to_string(voxOffset) + " is not a byte offset");
  }
  DeclaredImageData declared;
  declared.BytesPerVoxel = typeSize;
  declared.Voxels = 1;
  for (const auto s : sizes)
  {
    declared.Voxels = ResourceLimits::SaturatingBytes({ declared.Voxels, s }, 1);
  }
  const std::string magic = version == 1 ? header.substr(344, 3) : header.substr(4, 3);
  const bool        singleFile = magic == "n+1" || magic == "n+2";
  std::string       dataPath = path;
  if (!singleFile)
  {
    // A header/image pair (.hdr + .img, or ANALYZE): the data are in the .img beside the header.
    fs::path img(path);
    if (img.extension() == ".gz")
    {
      img.replace_extension("");
    }
    img.replace_extension(".img");
    std::error_code ec;
    dataPath = fs::is_regular_file(img, ec) ? img.string() : img.string() + ".gz";
    if (!fs::is_regular_file(dataPath, ec))
    {
      Fail(path, "NIfTI header without its image file " + img.filename().string());
    }
  }
  const std::uint64_t dataSize = FileSize(dataPath);
  const auto          offset = singleFile ? static_cast<std::uint64_t>(voxOffset) : 0;
  std::string         prefix = ReadPrefix(dataPath, 2);
  if (IsGzip(prefix))
  {
    CheckDataBytes(path, sizes, typeSize, dataSize, true, dataPath == path ? "the file" : "the image file");
  }
  else
  {
    if (offset > dataSize)
    {
      Fail(path, "NIfTI vox_offset " + std::to_string(offset) + " lies beyond the end of the file");
    }
    CheckDataBytes(path,
                   sizes,
                   typeSize,
                   dataSize - offset,
                   false,
                   dataPath == path ? "the file after vox_offset" : "the image file");
  }
  return declared;
}
// ----------------------------------------------------------------------------------------------------- DICOM
/** The DICOM VRs (PS 3.5 6.2) and whether their explicit length is 32-bit (after two reserved bytes). GDCM takes
 * any other printable pair for UN, which no valid file meta information holds. */
bool
DICOMVR(const std::string & vr, bool & longLength)
{
  static const std::map<std::string, bool> vrs = {
    { "AE", false }, { "AS", false }, { "AT", false }, { "CS", false }, { "DA", false }, { "DS", false },
    { "DT", false }, { "FD", false }, { "FL", false }, { "IS", false }, { "LO", false }, { "LT", false },
    { "PN", false }, { "SH", false }, { "SL", false }, { "SS", false }, { "ST", false }, { "TM", false },
    { "UI", false }, { "UL", false }, { "US", false }, { "OB", true },  { "OD", true },  { "OF", true },
    { "OL", true },  { "OV", true },  { "OW", true },  { "SQ", true },  { "SV", true },  { "UC", true },
    { "UN", true },  { "UR", true },  { "UT", true },  { "UV", true },
  };
  const auto found = vrs.find(vr);
  longLength = found != vrs.end() && found->second;
  return found != vrs.end();
}

/** Little-endian reads from a file at absolute offsets, through a window of it (the walk reads a few bytes per
 * element, forward); false past its end. */
class DICOMBytes
{
public:
  explicit DICOMBytes(const std::string & path)
    : m_In(path, std::ios::binary)
    , m_Size(FileSize(path))
  {}
  bool
  Open() const
  {
    return static_cast<bool>(m_In);
  }
  std::uint64_t
  Size() const
  {
    return m_Size;
  }
  bool
  Read(std::uint64_t offset, std::size_t count, std::string & bytes)
  {
    if (offset > m_Size || m_Size - offset < count)
    {
      return false;
    }
    if (offset < m_WindowStart || offset + count > m_WindowStart + m_Window.size())
    {
      m_WindowStart = offset;
      m_Window.assign(static_cast<std::size_t>(std::min<std::uint64_t>(std::max(count, WindowBytes), m_Size - offset)),
                      '\0');
      m_In.clear();
      m_In.seekg(static_cast<std::streamoff>(offset));
      m_In.read(&m_Window[0], static_cast<std::streamsize>(m_Window.size()));
      if (m_In.gcount() != static_cast<std::streamsize>(m_Window.size()))
      {
        m_Window.clear();
        return false;
      }
    }
    bytes.assign(m_Window, static_cast<std::size_t>(offset - m_WindowStart), count);
    return true;
  }
  bool
  Integer(std::uint64_t offset, std::size_t count, std::uint32_t & value)
  {
    std::string bytes;
    if (!Read(offset, count, bytes))
    {
      return false;
    }
    value = 0;
    for (std::size_t i = count; i-- > 0;)
    {
      value = (value << 8) | static_cast<unsigned char>(bytes[i]);
    }
    return true;
  }

private:
  static constexpr std::size_t WindowBytes = 64 * 1024;
  std::ifstream                m_In;
  std::uint64_t                m_Size;
  std::uint64_t                m_WindowStart{ 0 };
  std::string                  m_Window;
};

std::string
DICOMTag(std::uint32_t group, std::uint32_t element)
{
  std::ostringstream out;
  out << '(' << std::hex << std::setfill('0') << std::setw(4) << group << ',' << std::setw(4) << element << ')';
  return out.str();
}

/** Sequences nested deeper than this are damage (GDCM reads them recursively). */
constexpr int MaximumDICOMNesting = 32;

/** Walks the data elements of a DICOM data set. Each defined length must fit in the file (GDCM allocates and
 * zero-fills a value's declared length before it reads it), and the structure must be one GDCM reads without its
 * recoveries for non-conforming writers (re-reads with other encodings, which assert on damage): known VRs,
 * undefined lengths on sequences (and on OB/OW pixel data, as fragments), items inside sequences only. */
class DICOMDataSetWalk
{
public:
  DICOMDataSetWalk(DICOMBytes & file, bool explicitVR, bool bigEndian)
    : m_File(file)
    , m_Explicit(explicitVR)
    , m_BigEndian(bigEndian)
  {}

  /** The elements from `offset` up to `end` or, inside an item of undefined length (`delimited`), up to its
   * delimiter; `offset` is left after them. Returns the problem, or empty. */
  std::string
  Elements(std::uint64_t & offset, std::uint64_t end, int depth, bool delimited)
  {
    if (depth > MaximumDICOMNesting)
    {
      return "sequences nested more than " + std::to_string(MaximumDICOMNesting) + " deep";
    }
    // Fewer than 4 bytes: GDCM stops at the end of the file; from a tag on it reads a whole header (and asserts
    // when the file ends inside it).
    while (offset < end && end - offset >= 4)
    {
      const std::uint32_t group = Integer(offset, 2);
      const std::uint32_t element = Integer(offset + 2, 2);
      const std::string   tag = "element " + DICOMTag(group, element);
      if (end - offset < 8)
      {
        return "the file ends inside the header of " + tag + " (truncated file)";
      }
      if (group == 0xfffe)
      {
        offset += 8;
        if (element == 0xe00d && delimited)
        {
          return "";
        }
        return "an item tag " + DICOMTag(group, element) + " outside a sequence";
      }
      std::string   vr;
      bool          longLength = true;
      std::uint32_t length = 0;
      if (m_Explicit)
      {
        m_File.Read(offset + 4, 2, vr);
        if (!DICOMVR(vr, longLength))
        {
          return tag + " has VR '" + QuoteInputBytes(vr) + "', not a DICOM VR";
        }
        if (longLength && end - offset < 12)
        {
          return "the file ends inside the header of " + tag + " (truncated file)";
        }
        length = Integer(offset + (longLength ? 8 : 6), longLength ? 4 : 2);
        offset += longLength ? 12 : 8;
      }
      else
      {
        length = Integer(offset + 4, 4);
        offset += 8;
      }
      const bool pixelData = group == 0x7fe0 && element == 0x0010;
      if (length == 0xffffffffu)
      {
        // Explicit VR: GDCM asserts on an undefined length other than a sequence's, UN's (CP-246: implicit VR
        // inside) or OB/OW pixel data's (fragments).
        if (m_Explicit && (pixelData ? vr != "OB" && vr != "OW" && vr != "UN" : vr != "SQ" && vr != "UN"))
        {
          return tag + " of VR " + vr + " has an undefined length";
        }
        const bool explicitVR = m_Explicit;
        m_Explicit = m_Explicit && vr != "UN";
        const std::string problem = Items(offset, m_File.Size(), true, pixelData, depth, tag);
        m_Explicit = explicitVR;
        if (!problem.empty())
        {
          return problem;
        }
        continue;
      }
      const std::uint64_t left = m_File.Size() - std::min(m_File.Size(), offset);
      if (length > left)
      {
        return (pixelData ? std::string("the pixel data (7fe0,0010)") : tag) + " declares " + std::to_string(length) +
               " bytes, " + std::to_string(length - left) +
               " more than the file holds (truncated file or damaged length)";
      }
      if (depth == 0)
      {
        const std::string problem = Attribute(group, element, vr, offset, length);
        if (!problem.empty())
        {
          return problem;
        }
      }
      if (m_Explicit && vr == "SQ" && pixelData && length > 0)
      {
        return "the pixel data (7fe0,0010) have VR SQ"; // GDCM asserts
      }
      if (m_Explicit && vr == "SQ")
      {
        std::uint64_t     items = offset;
        const std::string problem = Items(items, offset + length, false, false, depth, tag);
        if (!problem.empty())
        {
          return problem;
        }
      }
      offset += length;
    }
    if (delimited)
    {
      return "the file ends inside an item of " + std::string("undefined length (truncated file)");
    }
    return depth == 0 ? ImageAttributesProblem() : "";
  }

private:
  /** A top-level attribute of the image modules, which GDCM's image reader takes with gdcm::Attribute: it asserts
   * that an explicit VR is the dictionary's (or UN). Keeps the values the image reader asserts on. */
  std::string
  Attribute(std::uint32_t group, std::uint32_t element, const std::string & vr, std::uint64_t offset,
            std::uint32_t length)
  {
    if (group != 0x0008 && group != 0x0018 && group != 0x0020 && group != 0x0028)
    {
      return "";
    }
    const gdcm::Tag tag(static_cast<std::uint16_t>(group), static_cast<std::uint16_t>(element));
    if (m_Explicit && vr != "UN")
    {
      const gdcm::VR expected = gdcm::Global::GetInstance().GetDicts().GetDictEntry(tag).GetVR();
      if (expected != gdcm::VR::INVALID && !expected.Compatible(gdcm::VR(gdcm::VR::GetVRType(vr.c_str()))))
      {
        return "element " + DICOMTag(group, element) + " has VR " + vr + ", not the " +
               gdcm::VR::GetVRString(expected) + " of the DICOM dictionary";
      }
    }
    if (tag == gdcm::Tag(0x0008, 0x0010) || tag == gdcm::Tag(0x0028, 0x0002) || tag == gdcm::Tag(0x0028, 0x0004))
    {
      std::string value;
      m_File.Read(offset, std::min<std::uint32_t>(length, 64), value);
      m_Values[group << 16 | element] = value;
    }
    return "";
  }

  /** What GDCM's image reader asserts on: a recognition code other than ACR-NEMA's, samples per pixel other than
   * 1, 3 or 4; palette color (its lookup tables) is not a CT and is refused whole. */
  std::string
  ImageAttributesProblem()
  {
    const auto recognition = m_Values.find(0x00080010);
    if (recognition != m_Values.end() && !recognition->second.empty() &&
        recognition->second.rfind("ACR-NEMA", 0) != 0 && recognition->second.rfind("ACRNEMA", 0) != 0)
    {
      return "the recognition code (0008,0010) '" + QuoteInputBytes(recognition->second) + "' is not ACR-NEMA's";
    }
    const auto samples = m_Values.find(0x00280002);
    if (samples != m_Values.end() && samples->second.size() >= 2)
    {
      const auto & b = samples->second;
      const int    value = m_BigEndian ? static_cast<unsigned char>(b[0]) << 8 | static_cast<unsigned char>(b[1])
                                       : static_cast<unsigned char>(b[1]) << 8 | static_cast<unsigned char>(b[0]);
      if (value != 1 && value != 3 && value != 4)
      {
        return "samples per pixel (0028,0002) is " + std::to_string(value) + ", not 1, 3 or 4";
      }
    }
    const auto photometric = m_Values.find(0x00280004);
    if (photometric != m_Values.end() && Trim(photometric->second).rfind("PALETTE", 0) == 0)
    {
      return "a palette color image (0028,0004), not a CT";
    }
    return "";
  }

  std::uint32_t
  Integer(std::uint64_t offset, std::size_t count)
  {
    std::uint32_t value = 0;
    std::string   bytes;
    if (m_File.Read(offset, count, bytes))
    {
      for (std::size_t i = 0; i < count; ++i)
      {
        const auto b = static_cast<unsigned char>(bytes[m_BigEndian ? i : count - 1 - i]);
        value = (value << 8) | b;
      }
    }
    return value;
  }

  /** The items of `tag`, a sequence or pixel data's `fragments` (raw bytes of defined length each), up to `end` or
   * (`delimited`) its delimiter. */
  std::string
  Items(std::uint64_t & offset, std::uint64_t end, bool delimited, bool fragments, int depth, const std::string & tag)
  {
    while (offset < end)
    {
      if (end - offset < 8)
      {
        return "the file ends inside an item header of " + tag + " (truncated file)";
      }
      const std::uint32_t group = Integer(offset, 2);
      const std::uint32_t element = Integer(offset + 2, 2);
      const std::uint32_t length = Integer(offset + 4, 4);
      offset += 8;
      if (delimited && group == 0xfffe && element == 0xe0dd)
      {
        return "";
      }
      if (group != 0xfffe || element != 0xe000)
      {
        return tag + " holds " + DICOMTag(group, element) + " where an item is expected";
      }
      if (length == 0xffffffffu && fragments)
      {
        return "a fragment of the pixel data (7fe0,0010) has an undefined length";
      }
      if (length == 0xffffffffu)
      {
        const std::string problem = Elements(offset, m_File.Size(), depth + 1, true);
        if (!problem.empty())
        {
          return problem;
        }
        continue;
      }
      if (length > m_File.Size() - std::min(m_File.Size(), offset))
      {
        return "an item of " + tag + " declares " + std::to_string(length) +
               " bytes, past the end of the file (truncated file or damaged length)";
      }
      std::uint64_t     nested = offset;
      const std::string problem = fragments ? "" : Elements(nested, offset + length, depth + 1, false);
      if (!problem.empty())
      {
        return problem;
      }
      offset += length;
    }
    return delimited ? "the file ends inside " + tag + " (truncated file)" : "";
  }

  DICOMBytes &                         m_File;
  bool                                 m_Explicit;
  bool                                 m_BigEndian;
  std::map<std::uint32_t, std::string> m_Values;
};
} // namespace

std::string
DICOMFileProblem(const std::string & path)
{
  DICOMBytes    file(path);
  std::string   magic;
  std::uint32_t group = 0;
  if (!file.Open())
  {
    return "";
  }
  const bool          preamble = file.Read(128, 4, magic) && magic == "DICM";
  const std::uint64_t start = preamble ? 132 : 0;
  if (!file.Integer(start, 2, group))
  {
    // GDCM reads the tag after "DICM" and then asserts on its stream's state.
    return preamble ? "the file ends after its DICM prefix (no file meta information)" : "";
  }
  if (group != 0x0002)
  {
    // No file meta information: the data set's encoding as GDCM guesses it from the first element (little endian
    // only; GDCM refuses what it cannot guess).
    std::uint32_t element = 0;
    std::string   vr;
    bool          longLength = false;
    file.Integer(start + 2, 2, element);
    const bool hasVR = file.Read(start + 4, 2, vr) && DICOMVR(vr, longLength);
    bool       explicitVR = hasVR;
    bool       bigEndian = false;
    if (group == 0x0800)
    {
      bigEndian = true; // ACR-NEMA big endian; GDCM refuses it without VRs
    }
    else if (group != 0x0008 && element == 0x0010)
    {
      explicitVR = false; // a private creator first
    }
    else if (group != 0x0008 && hasVR)
    {
      bigEndian = group > 0xff || element > 0xff;
    }
    if ((group == 0x0800 || (group != 0x0008 && element != 0x0010)) && !hasVR)
    {
      return "";
    }
    std::uint64_t    offset = start;
    DICOMDataSetWalk walk(file, explicitVR, bigEndian);
    return walk.Elements(offset, file.Size(), 0, false);
  }
  std::string   firstVR;
  bool          longLength = false;
  const bool    isExplicit = file.Read(start + 4, 2, firstVR) && DICOMVR(firstVR, longLength);
  std::uint64_t groupEnd = file.Size(); // (0002,0000), when present, bounds the group
  bool          groupLength = false;
  std::string   transferSyntax;
  std::uint64_t offset = start;
  for (int index = 1;; ++index)
  {
    std::uint32_t element = 0;
    if (!file.Integer(offset, 2, group) || !file.Integer(offset + 2, 2, element))
    {
      return offset == file.Size()
               ? "the file ends with its file meta information (no data set)"
               : "the file ends inside the tag of file meta information element " + std::to_string(index);
    }
    if (group != 0x0002)
    {
      break;
    }
    const std::string where = "file meta information element " + std::to_string(index) + " " + DICOMTag(group, element);
    if (groupLength && offset >= groupEnd)
    {
      return where + " lies past the end its group length (0002,0000) declares";
    }
    std::uint32_t length = 0;
    std::uint64_t value = 0;
    std::string   vr;
    if (isExplicit)
    {
      if (!file.Read(offset + 4, 2, vr))
      {
        return "the file ends inside the VR of " + where;
      }
      if (!DICOMVR(vr, longLength))
      {
        return where + " has VR '" + QuoteInputBytes(vr) + "', not a DICOM VR";
      }
      if (vr == "SQ")
      {
        return where + " is a sequence (SQ), which the file meta information cannot hold";
      }
      value = offset + (longLength ? 12 : 8);
      if (!file.Integer(offset + (longLength ? 8 : 6), longLength ? 4 : 2, length))
      {
        return "the file ends inside the length of " + where;
      }
    }
    else
    {
      value = offset + 8;
      if (!file.Integer(offset + 4, 4, length))
      {
        return "the file ends inside the length of " + where;
      }
    }
    if (length == 0xffffffffu)
    {
      return where + " has an undefined length, which the file meta information cannot hold";
    }
    if (value + length > file.Size())
    {
      return where + " declares " + std::to_string(length) + " bytes, past the end of the file (truncated file or " +
             "damaged length)";
    }
    if (groupLength && value + length > groupEnd)
    {
      return where + " declares " + std::to_string(length) + " bytes, past the end of the group length (0002,0000)";
    }
    if (element == 0x0000 && index == 1 && length == 4 && (!isExplicit || vr == "UL"))
    {
      std::uint32_t declared = 0;
      file.Integer(value, 4, declared);
      groupLength = true;
      groupEnd = value + 4 + declared;
    }
    if (element == 0x0010)
    {
      std::string uid;
      file.Read(value, length, uid);
      while (!uid.empty() && (uid.back() == '\0' || uid.back() == ' '))
      {
        uid.pop_back();
      }
      if (uid.empty() || uid.size() > 64 ||
          !std::all_of(uid.begin(), uid.end(), [](char c) { return c == '.' || (c >= '0' && c <= '9'); }))
      {
        return "the transfer syntax UID (0002,0010) '" + QuoteInputBytes(uid) + "' is not a UID";
      }
      transferSyntax = uid;
    }
    offset = value + length;
  }
  if (transferSyntax.empty())
  {
    return "the file meta information has no transfer syntax UID (0002,0010)";
  }
  // The data set (deflated data sets are not walked: GDCM inflates them as it reads).
  if (transferSyntax == "1.2.840.10008.1.2.1.99")
  {
    return "";
  }
  DICOMDataSetWalk walk(file, transferSyntax != "1.2.840.10008.1.2", transferSyntax == "1.2.840.10008.1.2.2");
  return walk.Elements(offset, file.Size(), 0, false);
}

DeclaredImageData
CheckImageFileHeader(const std::string & path, const std::string & ioClass)
{
  if (ioClass == "NrrdImageIO")
  {
    return CheckNRRD(path);
  }
  if (ioClass == "MetaImageIO")
  {
    return CheckMetaImage(path);
  }
  if (ioClass == "NiftiImageIO")
  {
    return CheckNIfTI(path);
  }
  return {};
}
} // namespace detail
} // namespace cf
