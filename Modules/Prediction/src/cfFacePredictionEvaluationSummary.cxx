#include "cfFacePredictionEvaluationSummary.h"

#include <algorithm>
#include <limits>

namespace cf
{
double
LeaveOneOutMeanShapeError(const ShapeSampleSet & samples, const std::string & segment)
{
  const ShapeRepresenter * representer = samples.GetRepresenter();
  const unsigned           s = representer->RequireSegment(segment);
  const Eigen::Index       offset = representer->GetSegmentPointOffset(s);
  const Eigen::Index       points = representer->GetSegmentNumberOfPoints(s);
  const auto &             X = samples.GetData();
  const auto &             V = samples.GetValidity();
  const Eigen::Index       n = X.cols();
  double                   total = 0.0;
  Eigen::Index             count = 0;
  for (Eigen::Index i = 0; i < n; ++i)
  {
    for (Eigen::Index p = offset; p < offset + points; ++p)
    {
      if (!V(p, i))
      {
        continue;
      }
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      Eigen::Index    others = 0;
      for (Eigen::Index j = 0; j < n; ++j)
      {
        if (j != i && V(p, j))
        {
          sum += X.col(j).segment<3>(3 * p);
          ++others;
        }
      }
      if (others > 0)
      {
        total += (X.col(i).segment<3>(3 * p) - sum / double(others)).norm();
        ++count;
      }
    }
  }
  return count > 0 ? total / double(count) : 0.0;
}

CSVTable
PerRegionErrorTable(const CSVTable & summary)
{
  const std::string prefix = "mean_error_";
  CSVTable          regions({ "region", "mean_error_mm" });
  for (const std::string & column : summary.GetColumns())
  {
    if (column.rfind(prefix, 0) == 0 && column != "mean_error_mm" && summary.GetNumberOfRows() > 0)
    {
      regions.AddRow({ column.substr(prefix.size()), summary.Get(0, column) });
    }
  }
  return regions;
}

double
Within2SdFraction(const CSVTable & summary)
{
  const auto & columns = summary.GetColumns();
  if (std::find(columns.begin(), columns.end(), "within_2sd") != columns.end() && summary.GetNumberOfRows() > 0 &&
      !summary.Get(0, "within_2sd").empty())
  {
    return summary.GetNumber(0, "within_2sd");
  }
  return std::numeric_limits<double>::quiet_NaN();
}
} // namespace cf
