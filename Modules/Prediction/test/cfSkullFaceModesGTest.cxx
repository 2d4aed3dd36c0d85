#include "cfSkullFaceModes.h"
#include "cfShapeModelTestData.h"

#include <gtest/gtest.h>

#include <string>

using namespace cf;

namespace
{
ShapeModel::Pointer
MakeSkullFaceModel()
{
  auto            rep = test::MakeCraniofacialRepresenter(6);
  auto            truth = test::MakeSkullFaceModel(rep, 3, 2, 2, 0.05, 5);
  std::mt19937_64 g(4);
  return test::BuildModel(truth.DrawSamples(15, g));
}

/** Rows of the skull (every segment but the face) of a model's vectors. */
std::vector<Eigen::Index>
SkullRows(const ShapeModel & model)
{
  const auto                mask = model.GetRepresenter()->GetSegmentsMask({ "cranium", "mandible" });
  std::vector<Eigen::Index> rows;
  for (Eigen::Index p = 0; p < mask.size(); ++p)
  {
    for (int c = 0; mask[p] && c < 3; ++c)
    {
      rows.push_back(3 * p + c);
    }
  }
  return rows;
}
} // namespace

TEST(SkullFaceModes, SkullModesAreOrthonormalEigenvectorsOfTheMarginalSkullCovariance)
{
  auto model = MakeSkullFaceModel();
  auto modes = SkullFaceModes::New();
  modes->SetModel(model, "skullface.h5");
  EXPECT_EQ(modes->GetKnownSegments(), (std::vector<std::string>{ "cranium", "mandible" }));
  const auto & W = modes->GetSkullBasis();
  const auto & lambda = modes->GetSkullVariance();
  ASSERT_GT(modes->GetNumberOfSkullModes(), 2u);
  ASSERT_LE(modes->GetNumberOfSkullModes(), model->GetNumberOfModes());
  EXPECT_LT((W.transpose() * W - Eigen::MatrixXd::Identity(W.cols(), W.cols())).cwiseAbs().maxCoeff(), 1e-10);
  for (Eigen::Index j = 1; j < lambda.size(); ++j)
  {
    EXPECT_GE(lambda[j - 1], lambda[j]);
  }
  // The skull's marginal covariance B_g B_gᵀ (+ σ²I, which shifts every eigenvalue alike), formed explicitly.
  const auto      rows = SkullRows(*model);
  const auto      n = static_cast<Eigen::Index>(rows.size());
  Eigen::MatrixXd Bg(n, model->GetNumberOfModes()), Wg(n, W.cols());
  const auto      B = model->GetScaledBasis();
  for (Eigen::Index i = 0; i < n; ++i)
  {
    Bg.row(i) = B.row(rows[static_cast<size_t>(i)]);
    Wg.row(i) = W.row(rows[static_cast<size_t>(i)]);
  }
  EXPECT_NEAR(Wg.squaredNorm(), static_cast<double>(W.cols()), 1e-9); // nothing off the skull
  const Eigen::MatrixXd cov = Bg * Bg.transpose();
  EXPECT_LT((cov * Wg - Wg * lambda.asDiagonal()).cwiseAbs().maxCoeff(), 1e-9 * lambda[0]);
  EXPECT_NEAR(lambda.sum(), cov.trace(), 1e-9 * cov.trace()); // every skull direction of the model is a mode
  // The skull shape at +2σ of mode 2 moves the skull only, by 2·√λ₂ along w₂.
  const Eigen::VectorXd x = modes->GetSkullModeShape(2, 2.0);
  EXPECT_NEAR((x - model->GetMean()).norm(), 2.0 * std::sqrt(lambda[1]), 1e-9);
  const unsigned f = model->GetRepresenter()->RequireSegment("face");
  const auto     off = 3 * model->GetRepresenter()->GetSegmentPointOffset(f);
  const auto     nf = 3 * model->GetRepresenter()->GetSegmentNumberOfPoints(f);
  EXPECT_EQ((x - model->GetMean()).segment(off, nf).cwiseAbs().maxCoeff(), 0.0);
}

TEST(SkullFaceModes, TheMeanSkullPredictsTheMeanFaceAndAModeSkullItsOwnFace)
{
  auto model = MakeSkullFaceModel();
  auto modes = SkullFaceModes::New();
  modes->SetModel(model);
  const unsigned f = model->GetRepresenter()->RequireSegment("face");
  const auto     off = 3 * model->GetRepresenter()->GetSegmentPointOffset(f);
  const auto     nf = 3 * model->GetRepresenter()->GetSegmentNumberOfPoints(f);
  const auto     mean = modes->PredictFace(modes->GetSkullModeShape(1, 0.0));
  EXPECT_LT((mean.Shape - model->GetMean()).segment(off, nf).cwiseAbs().maxCoeff(), 1e-9);
  auto face = modes->MakeFaceMesh(mean);
  EXPECT_EQ(face->GetNumberOfPoints(), nf / 3);
  EXPECT_TRUE(face->HasPointData(FaceFromSkullReconstructor::PredictedStdArrayName)); // the posterior's default

  // Least squares reproduces a skull inside the model exactly; its face then moves with the skull.
  modes->GetReconstructor()->SetMethod(FaceFromSkullReconstructor::MethodType::LeastSquares);
  const auto plus = modes->PredictFace(modes->GetSkullModeShape(1, 3.0));
  EXPECT_LT(plus.SkullResidualRMS, 1e-8);
  EXPECT_GT((plus.Shape - model->GetMean()).segment(off, nf).norm(), 1.0);
}

TEST(SkullFaceModes, AOneSegmentModelOrAModeBeyondTheSkullIsRefusedInOneLine)
{
  auto model = MakeSkullFaceModel();
  auto modes = SkullFaceModes::New();
  modes->SetModel(model, "skullface.h5");
  try
  {
    modes->GetSkullModeShape(modes->GetNumberOfSkullModes() + 1, 1.0);
    ADD_FAILURE() << "no error";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("skullface.h5: no skull mode"), std::string::npos);
  }

  auto rep = ShapeRepresenter::New();
  rep->AddSegment("shape", model->GetRepresenter()->GetSegmentMesh(0));
  const auto n = rep->GetDimension();
  auto       single = ShapeModel::New();
  single->SetParameters(rep, model->GetMean().head(n), Eigen::MatrixXd::Identity(n, 1), Eigen::VectorXd::Ones(1), 0.0);
  try
  {
    SkullFaceModes::New()->SetModel(single, "hand.h5");
    ADD_FAILURE() << "no error";
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string what = e.GetDescription();
    EXPECT_NE(what.find("hand.h5: not a skull-face model"), std::string::npos) << what;
    EXPECT_NE(what.find("'shape'"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos);
  }
}
