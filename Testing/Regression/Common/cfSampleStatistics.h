#ifndef cfSampleStatistics_h
#define cfSampleStatistics_h
// The mean and quantiles of a sample of distances, as the study and evaluation programs report them (tests only).
#include <algorithm>
#include <vector>

namespace cf
{
namespace test
{
/** The q-quantile (0 ≤ q ≤ 1) of `v`: the element at rank floor(q · n) of the sorted values; 0 for no values. */
inline double
Quantile(std::vector<double> v, double q)
{
  if (v.empty())
  {
    return 0.0;
  }
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

/** The mean of `v`; 0 for no values. */
inline double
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

#endif
