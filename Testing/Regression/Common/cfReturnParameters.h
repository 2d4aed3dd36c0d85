#ifndef cfReturnParameters_h
#define cfReturnParameters_h

// Reading the file a CLI writes with --returnparameterfile (Slicer's protocol: one "name = value" line per return
// parameter), for the regression tests and the benchmarks that run CLIs (header-only, tests only).

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

namespace cf
{
namespace regression
{
/** The values a CLI wrote with --returnparameterfile ("name = value" lines); empty when there is no file. */
inline std::map<std::string, std::string>
ReadReturnParameters(const std::filesystem::path & path)
{
  std::map<std::string, std::string> values;
  std::ifstream                      in(path);
  for (std::string line; std::getline(in, line);)
  {
    const auto eq = line.find(" = ");
    if (eq != std::string::npos)
    {
      values[line.substr(0, eq)] = line.substr(eq + 3);
    }
  }
  return values;
}

/** The numeric return parameters only (a word such as "startedFrom = search" is left out). */
inline std::map<std::string, double>
ReadNumericReturnParameters(const std::filesystem::path & path)
{
  std::map<std::string, double> numbers;
  for (const auto & [name, text] : ReadReturnParameters(path))
  {
    char *       end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (end != text.c_str() && *end == '\0')
    {
      numbers[name] = value;
    }
  }
  return numbers;
}

} // namespace regression
} // namespace cf

#endif
