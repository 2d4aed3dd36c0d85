#include "cfSampleStatistics.h"

#include <algorithm>
#include <cstddef>

namespace cf
{
namespace test
{
double
Quantile(std::vector<double> v, double q)
{
  if (v.empty())
  {
    return 0.0;
  }
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

double
SortedQuantile(const std::vector<double> & sorted, double q)
{
  return sorted.empty() ? 0.0 : sorted[static_cast<size_t>(q * static_cast<double>(sorted.size() - 1))];
}

double
Mean(const std::vector<double> & v)
{
  double s = 0.0;
  for (double x : v)
  {
    s += x;
  }
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}
} // namespace test
} // namespace cf
