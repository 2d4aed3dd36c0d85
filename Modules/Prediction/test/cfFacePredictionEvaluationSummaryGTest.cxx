#include "cfFacePredictionEvaluationSummary.h"
#include "cfShapeModelTestData.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace cf;

namespace
{
/** Three subjects on the same mean; the third one's face moved by 3 mm along x. */
ShapeSampleSet::Pointer
ThreeSubjects(bool thirdFaceMissing)
{
  auto                               rep = test::MakeCraniofacialRepresenter(4);
  const auto                         truth = test::MakeGaussianShapeModel(rep, 2, 0.0, 3);
  const unsigned                     face = rep->RequireSegment("face");
  const Eigen::Index                 offset = rep->GetSegmentPointOffset(face);
  const Eigen::Index                 points = rep->GetSegmentNumberOfPoints(face);
  ShapeSampleSet::MatrixType         X = truth.Mean.replicate(1, 3);
  ShapeSampleSet::ValidityMatrixType V = ShapeSampleSet::ValidityMatrixType::Constant(X.rows() / 3, 3, true);
  for (Eigen::Index p = offset; p < offset + points; ++p)
  {
    X(3 * p, 2) += 3.0;
    V(p, 2) = !thirdFaceMissing;
  }
  auto samples = ShapeSampleSet::New();
  samples->SetRepresenter(rep);
  samples->SetData(X, V);
  return samples;
}
} // namespace

TEST(FacePredictionEvaluationSummary, LeaveOneOutMeanShapeErrorIsTheErrorOfGuessingTheOthersMean)
{
  // The two equal subjects are guessed 1.5 mm off (the mean of 0 and 3), the moved one 3 mm: mean 2 mm.
  EXPECT_NEAR(LeaveOneOutMeanShapeError(*ThreeSubjects(false), "face"), 2.0, 1e-12);
  // The cranium did not move.
  EXPECT_NEAR(LeaveOneOutMeanShapeError(*ThreeSubjects(false), "cranium"), 0.0, 1e-12);
  // A face missing in the third subject is neither guessed nor part of the others' mean.
  EXPECT_NEAR(LeaveOneOutMeanShapeError(*ThreeSubjects(true), "face"), 0.0, 1e-12);
  EXPECT_ANY_THROW(LeaveOneOutMeanShapeError(*ThreeSubjects(false), "nose"));
}

TEST(FacePredictionEvaluationSummary, PerRegionTableAndWithin2Sd)
{
  CSVTable summary({ "subjects", "mean_error_mm", "mean_error_forehead", "mean_error_chin", "within_2sd" });
  summary.AddRow({ "3", "2.5", "1.25", "4", "0.9" });
  const CSVTable regions = PerRegionErrorTable(summary);
  ASSERT_EQ(regions.GetNumberOfRows(), 2u);
  EXPECT_EQ(regions.Get(0, "region"), "forehead");
  EXPECT_EQ(regions.Get(0, "mean_error_mm"), "1.25");
  EXPECT_EQ(regions.Get(1, "region"), "chin");
  EXPECT_EQ(Within2SdFraction(summary), 0.9);

  CSVTable leastSquares({ "subjects", "mean_error_mm", "within_2sd" });
  leastSquares.AddRow({ "3", "2.5", "" });
  EXPECT_TRUE(std::isnan(Within2SdFraction(leastSquares)));
  EXPECT_EQ(PerRegionErrorTable(leastSquares).GetNumberOfRows(), 0u);
  EXPECT_TRUE(std::isnan(Within2SdFraction(CSVTable({ "subjects", "mean_error_mm" }))));
}
