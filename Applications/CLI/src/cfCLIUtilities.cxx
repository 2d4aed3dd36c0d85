#include "cfCLIUtilities.h"

#include "cfStringUtilities.h"

#include <charconv>
#include <cmath>
#include <system_error>

namespace cf
{
namespace cli
{
std::string
FormatNumber(double value)
{
  // Whole numbers as plain digits: the shortest form of 100000 is "1e+05", which Slicer's panel reads as the
  // integer 0 (QString::toInt).
  if (std::isfinite(value) && value == std::trunc(value) && std::fabs(value) < 1e15)
  {
    return std::to_string(static_cast<long long>(value));
  }
  char       buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

std::string
Trim(const std::string & s)
{
  const char *                 blanks = " \t\r\n";
  const std::string::size_type b = s.find_first_not_of(blanks);
  if (b == std::string::npos)
  {
    return std::string();
  }
  const std::string::size_type e = s.find_last_not_of(blanks);
  return s.substr(b, e - b + 1);
}

std::vector<std::string>
Split(const std::string & s, char separator)
{
  std::vector<std::string> pieces;
  if (Trim(s).empty())
  {
    return pieces;
  }
  std::string::size_type start = 0;
  while (true)
  {
    const std::string::size_type end = s.find(separator, start);
    pieces.push_back(Trim(s.substr(start, end == std::string::npos ? std::string::npos : end - start)));
    if (end == std::string::npos)
    {
      break;
    }
    start = end + 1;
  }
  return pieces;
}

std::string
Join(const std::vector<std::string> & pieces, const std::string & separator)
{
  std::string s;
  for (std::size_t i = 0; i < pieces.size(); ++i)
  {
    if (i)
    {
      s += separator;
    }
    s += pieces[i];
  }
  return s;
}

namespace
{
template <typename T>
bool
ParseWhole(const std::string & text, T & value)
{
  const std::string t = Trim(text);
  const char *      first = t.data();
  if (!t.empty() && t[0] == '+')
  {
    ++first;
  }
  const char * last = t.data() + t.size();
  // from_chars, unlike strtod, ignores the locale: "0.5" is 0.5 whatever LC_NUMERIC says.
  const auto result = std::from_chars(first, last, value);
  return !t.empty() && result.ec == std::errc() && result.ptr == last;
}
} // namespace

bool
ParseInteger(const std::string & text, long long & value)
{
  return ParseWhole(text, value);
}

bool
ParseDouble(const std::string & text, double & value)
{
  return ParseWhole(text, value) && std::isfinite(value);
}

std::vector<std::string>
NumericPieces(ParameterKind kind, const std::string & text)
{
  switch (kind)
  {
    case ParameterKind::IntegerVector:
    case ParameterKind::FloatVector:
    case ParameterKind::DoubleVector:
    case ParameterKind::Point:
    case ParameterKind::Region:
      return Split(text, ',');
    case ParameterKind::Integer:
    case ParameterKind::Float:
    case ParameterKind::Double:
    case ParameterKind::IntegerEnumeration:
    case ParameterKind::FloatEnumeration:
    case ParameterKind::DoubleEnumeration:
      return { text };
    default:
      return {};
  }
}

bool
IsIntegerKind(ParameterKind kind)
{
  return kind == ParameterKind::Integer || kind == ParameterKind::IntegerVector ||
         kind == ParameterKind::IntegerEnumeration;
}

bool
ParseNumbers(ParameterKind kind, const std::vector<std::string> & pieces, std::vector<double> & numbers)
{
  numbers.clear();
  for (const std::string & piece : pieces)
  {
    long long i = 0;
    double    d = 0;
    if (IsIntegerKind(kind) ? !ParseInteger(piece, i) : !ParseDouble(piece, d))
    {
      return false;
    }
    numbers.push_back(IsIntegerKind(kind) ? static_cast<double>(i) : d);
  }
  return true;
}

std::string
XMLEscape(const std::string & s)
{
  std::string out;
  out.reserve(s.size());
  for (const char c : s)
  {
    switch (c)
    {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string
OneLine(const std::string & s)
{
  return cf::OneLine(s);
}
} // namespace cli
} // namespace cf
