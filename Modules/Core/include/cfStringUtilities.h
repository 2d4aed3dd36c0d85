#ifndef cfStringUtilities_h
#define cfStringUtilities_h

#include <algorithm>
#include <cctype>
#include <string>

namespace cf
{
/** ASCII lower case (file extensions, keywords, option values). \ingroup CranioFaceCore */
inline std::string
ToLower(std::string s)
{
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

/** Whether `s` ends with `suffix` (case-sensitive: lower both for file extensions). \ingroup CranioFaceCore */
inline bool
EndsWith(const std::string & s, const std::string & suffix)
{
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/** `s` without leading and trailing spaces, tabs, carriage returns and newlines. \ingroup CranioFaceCore */
inline std::string
Trim(const std::string & s)
{
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos)
  {
    return "";
  }
  return s.substr(first, s.find_last_not_of(" \t\r\n") - first + 1);
}

/** Bytes taken from an input file, made safe to put in a one-line message: printable ASCII kept, every
 * other byte (newlines, NUL, control and non-ASCII bytes) written as \xHH, and the result cut to
 * `maximumLength` characters with "..." so that a damaged file cannot flood the terminal.
 * \ingroup CranioFaceCore */
inline std::string
QuoteInputBytes(const std::string & bytes, size_t maximumLength = 40)
{
  static const char hex[] = "0123456789abcdef";
  std::string       quoted;
  for (const char c : bytes)
  {
    const auto u = static_cast<unsigned char>(c);
    if (quoted.size() >= maximumLength)
    {
      quoted += "...";
      break;
    }
    if (u >= 0x20 && u < 0x7f)
    {
      quoted += c;
    }
    else
    {
      quoted += "\\x";
      quoted += hex[u >> 4];
      quoted += hex[u & 15];
    }
  }
  return quoted;
}

/** A message made one line: every run of spaces, tabs, carriage returns and newlines becomes one space (none at
 * the ends), and any other control byte is written \\xHH (libraries quote input bytes in their messages).
 * \ingroup CranioFaceCore */
inline std::string
OneLine(const std::string & s)
{
  std::string out;
  bool        blank = false;
  for (const char c : s)
  {
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r')
    {
      blank = true;
      continue;
    }
    if (blank && !out.empty())
    {
      out += ' ';
    }
    blank = false;
    const auto u = static_cast<unsigned char>(c);
    out += u < 0x20 || u == 0x7f ? QuoteInputBytes(std::string(1, c)) : std::string(1, c);
  }
  return out;
}
} // namespace cf

#endif
