#ifndef cfSampleStatistics_h
#define cfSampleStatistics_h
// The mean and quantiles of a sample of distances, as the tests, study and evaluation programs report them.
#include <vector>

namespace cf
{
namespace test
{
/** The q-quantile (0 ≤ q ≤ 1) of `v`: the element at rank floor(q · n) of the sorted values; 0 for no values. */
double
Quantile(std::vector<double> v, double q);

/** The q-quantile (0 ≤ q ≤ 1) of values sorted already: the element at rank floor(q · (n - 1)), so that q = 1 is
 * the largest; 0 for no values. */
double
SortedQuantile(const std::vector<double> & sorted, double q);

/** The mean of `v`; 0 for no values. */
double
Mean(const std::vector<double> & v);
} // namespace test
} // namespace cf

#endif
