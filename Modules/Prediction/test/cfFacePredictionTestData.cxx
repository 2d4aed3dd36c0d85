#include "cfFacePredictionTestData.h"

namespace cf
{
namespace test
{
double
MeanFaceError(FaceFromSkullReconstructor * r, const ShapeSampleSet & test)
{
  const auto * rep = test.GetRepresenter();
  const auto   f = rep->RequireSegment("face");
  const auto   o = rep->GetSegmentPointOffset(f), nf = rep->GetSegmentNumberOfPoints(f);
  double       sum = 0.0;
  for (Eigen::Index j = 0; j < test.GetNumberOfSubjects(); ++j)
  {
    const Eigen::VectorXd x = test.GetData().col(j);
    const auto            p = r->Predict(x, test.GetValidity().col(j));
    for (Eigen::Index v = 0; v < nf; ++v)
    {
      sum += (p.Shape.segment<3>(3 * (o + v)) - x.segment<3>(3 * (o + v))).norm();
    }
  }
  return sum / static_cast<double>(nf * test.GetNumberOfSubjects());
}
} // namespace test
} // namespace cf
