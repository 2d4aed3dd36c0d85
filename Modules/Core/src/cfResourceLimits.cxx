#include "cfResourceLimits.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>

namespace cf
{
namespace
{
std::uint64_t
PhysicalMemory()
{
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long pageSize = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || pageSize <= 0)
  {
    return std::numeric_limits<std::uint64_t>::max();
  }
  return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(pageSize);
}

std::uint64_t
AddressSpaceLimit()
{
  rlimit limit{};
  if (getrlimit(RLIMIT_AS, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY)
  {
    return std::numeric_limits<std::uint64_t>::max();
  }
  return static_cast<std::uint64_t>(limit.rlim_cur);
}
} // namespace

std::uint64_t
ResourceLimits::ParseSize(const std::string & text)
{
  const auto fail = [&text]() {
    return std::invalid_argument(std::string(MemoryLimitVariable) + "='" + text +
                                 "' is not a size (bytes, or a number with K, M, G or T: 48G)");
  };
  if (text.empty() || text.size() > 32)
  {
    throw fail();
  }
  char *       end = nullptr;
  const double number = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || !std::isfinite(number) || number <= 0)
  {
    throw fail();
  }
  double      scale = 1;
  std::string suffix(end);
  if (suffix.size() == 2 && (suffix[1] == 'B' || suffix[1] == 'b'))
  {
    suffix.resize(1);
  }
  if (suffix.size() > 1)
  {
    throw fail();
  }
  if (!suffix.empty())
  {
    switch (suffix[0])
    {
      case 'k':
      case 'K':
        scale = 1024.0;
        break;
      case 'm':
      case 'M':
        scale = 1024.0 * 1024.0;
        break;
      case 'g':
      case 'G':
        scale = 1024.0 * 1024.0 * 1024.0;
        break;
      case 't':
      case 'T':
        scale = 1024.0 * 1024.0 * 1024.0 * 1024.0;
        break;
      default:
        throw fail();
    }
  }
  const double bytes = number * scale;
  if (bytes >= 1.8e19)
  {
    return std::numeric_limits<std::uint64_t>::max();
  }
  return static_cast<std::uint64_t>(bytes);
}

std::uint64_t
ResourceLimits::MemoryLimit()
{
  if (const char * setting = std::getenv(MemoryLimitVariable))
  {
    return ParseSize(setting);
  }
  const std::uint64_t available = std::min(PhysicalMemory(), AddressSpaceLimit());
  return available / 4 * 3;
}

std::uint64_t
ResourceLimits::SaturatingBytes(std::initializer_list<std::uint64_t> counts, std::uint64_t elementSize)
{
  constexpr std::uint64_t maximum = std::numeric_limits<std::uint64_t>::max();
  std::uint64_t           product = elementSize;
  for (const std::uint64_t count : counts)
  {
    if (count != 0 && product > maximum / count)
    {
      return maximum;
    }
    product *= count;
  }
  return product;
}

std::string
ResourceLimits::FormatBytes(std::uint64_t bytes)
{
  static const char * const units[] = { "bytes", "KB", "MB", "GB", "TB", "PB", "EB" };
  double                    value = static_cast<double>(bytes);
  size_t                    unit = 0;
  while (value >= 1000.0 && unit + 1 < sizeof(units) / sizeof(units[0]))
  {
    value /= 1000.0;
    ++unit;
  }
  char text[32];
  if (unit == 0)
  {
    std::snprintf(text, sizeof(text), "%llu bytes", static_cast<unsigned long long>(bytes));
  }
  else
  {
    std::snprintf(text, sizeof(text), "%.3g %s", value, units[unit]);
  }
  return text;
}

void
ResourceLimits::CheckAllocation(std::uint64_t bytes, const std::string & what)
{
  const std::uint64_t limit = MemoryLimit();
  if (bytes > limit)
  {
    throw std::length_error(what + " needs " + FormatBytes(bytes) + ", more than the " + FormatBytes(limit) +
                            " memory limit; set " + MemoryLimitVariable + " (e.g. =64G) to raise it");
  }
}
} // namespace cf
