#include "cfShapeModelModes.h"
#include "cfShapeModelTestData.h"

#include <Eigen/QR>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

using namespace cf;

namespace
{
/** A model with known modes: the representer's templates as the mean, an orthonormal basis, variances 9, 4, 1. */
ShapeModel::Pointer
MakeKnownModel(const ShapeRepresenter * rep)
{
  const auto      d = rep->GetDimension();
  Eigen::VectorXd mean(d);
  for (unsigned s = 0; s < rep->GetNumberOfSegments(); ++s)
  {
    const auto & P = rep->GetSegmentMesh(s)->GetPoints();
    for (Eigen::Index p = 0; p < P.rows(); ++p)
    {
      mean.segment<3>(3 * (rep->GetSegmentPointOffset(s) + p)) = P.row(p).transpose();
    }
  }
  std::srand(3);
  const Eigen::MatrixXd basis = Eigen::HouseholderQR<Eigen::MatrixXd>(Eigen::MatrixXd::Random(d, 3)).householderQ() *
                                Eigen::MatrixXd::Identity(d, 3);
  auto model = ShapeModel::New();
  model->SetParameters(rep, mean, basis, Eigen::Vector3d(9.0, 4.0, 1.0), 0.01);
  return model;
}

/** Runs `f`, which must throw one line containing `expected`. */
void
ExpectError(const std::function<void()> & f, const std::string & expected)
{
  try
  {
    f();
    ADD_FAILURE() << "no error, expected '" << expected << "'";
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string what = e.GetDescription();
    EXPECT_NE(what.find(expected), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}
} // namespace

TEST(ShapeModelModes, ModeShapeIsMeanPlusKSigmaTimesTheMode)
{
  auto rep = test::MakeCraniofacialRepresenter(5);
  auto model = MakeKnownModel(rep);
  auto modes = ShapeModelModes::New();
  modes->SetModel(model, "known.h5");
  EXPECT_EQ(modes->GetMode(), 1u);
  EXPECT_EQ(modes->GetStandardDeviations(), 3.0);
  // Mode 2 has variance 4 (σ = 2): +3σ moves every coordinate by 6·u₂.
  const Eigen::VectorXd plus = modes->GetModeShape(2, 3.0);
  const Eigen::VectorXd minus = modes->GetModeShape(2, -3.0);
  const Eigen::VectorXd u2 = model->GetBasis().col(1);
  EXPECT_LT((plus - (model->GetMean() + 6.0 * u2)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((minus - (model->GetMean() - 6.0 * u2)).cwiseAbs().maxCoeff(), 1e-12);
  // statismo's coefficient of that shape: α₂ = d₂/(d₂² + σ²)·u₂ᵀ(x − μ) = 2·6/4.01, i.e. 3 shrunk by the noise.
  EXPECT_NEAR(model->ComputeMahalanobisDistance(plus), 2.0 * 6.0 / 4.01, 1e-9);
  EXPECT_LT((modes->GetModeShape(1, 0.0) - model->GetMean()).norm(), 1e-12);
}

TEST(ShapeModelModes, OneMeshHoldsEverySegmentWithItsLabelOrTheChosenOnes)
{
  auto rep = test::MakeCraniofacialRepresenter(5);
  auto model = MakeKnownModel(rep);
  auto modes = ShapeModelModes::New();
  modes->SetModel(model);
  const Eigen::VectorXd y = modes->GetModeShape(3, 2.0);
  auto                  mesh = modes->MakeMesh(y);
  ASSERT_EQ(mesh->GetNumberOfPoints(), rep->GetNumberOfPoints());
  EXPECT_LT((Eigen::Map<const Eigen::VectorXd>(mesh->GetPoints().data(), y.size()) - y).cwiseAbs().maxCoeff(), 1e-12);
  ASSERT_TRUE(mesh->HasPointData(ShapeModelModes::SegmentArrayName));
  ASSERT_TRUE(mesh->HasPointData(ShapeRepresenter::RegionArrayName)); // the templates' labels travel along
  const auto & label = mesh->GetPointData(ShapeModelModes::SegmentArrayName);
  for (unsigned s = 0; s < rep->GetNumberOfSegments(); ++s)
  {
    EXPECT_EQ(label(rep->GetSegmentPointOffset(s), 0), s);
  }
  TriangleMesh::IndexType triangles = 0;
  for (unsigned s = 0; s < rep->GetNumberOfSegments(); ++s)
  {
    triangles += rep->GetSegmentMesh(s)->GetNumberOfTriangles();
  }
  EXPECT_EQ(mesh->GetNumberOfTriangles(), triangles);
  EXPECT_EQ(mesh->GetTriangles().maxCoeff(), mesh->GetNumberOfPoints() - 1);

  modes->SetSegments({ "face" });
  auto           face = modes->MakeMesh(y);
  const unsigned f = rep->RequireSegment("face");
  EXPECT_EQ(face->GetNumberOfPoints(), rep->GetSegmentNumberOfPoints(f));
  EXPECT_EQ(face->GetPointData(ShapeModelModes::SegmentArrayName)(0, 0), f);
  EXPECT_EQ(face->GetPoints().row(0).transpose(), y.segment<3>(3 * rep->GetSegmentPointOffset(f)));
  ExpectError([&] { modes->SetSegments({ "skull" }); }, "no segment 'skull'");
}

TEST(ShapeModelModes, ExplainedFractionsSumToOne)
{
  auto       rep = test::MakeCraniofacialRepresenter(5);
  auto       modes = ShapeModelModes::New();
  const auto model = MakeKnownModel(rep);
  modes->SetModel(model);
  const auto rows = modes->GetModeVariances();
  ASSERT_EQ(rows.size(), 3u);
  double sum = 0.0;
  for (const auto & r : rows)
  {
    sum += r.ExplainedFraction;
    EXPECT_NEAR(r.CumulativeFraction, sum, 1e-15);
    EXPECT_NEAR(r.StandardDeviation * r.StandardDeviation, r.Variance, 1e-12);
  }
  EXPECT_NEAR(sum, 1.0, 1e-15);
  EXPECT_EQ(rows[0].Mode, 1u);
  EXPECT_NEAR(rows[0].ExplainedFraction, 9.0 / 14.0, 1e-15);
  EXPECT_EQ(rows[2].CumulativeFraction, 1.0);
  ExpectError([] { ComputeModeVariances(Eigen::Vector2d(0.0, 0.0)); }, "no variance");
}

TEST(ShapeModelModes, BadModesAndStandardDeviationsAreRefusedInOneLine)
{
  auto rep = test::MakeCraniofacialRepresenter(5);
  auto model = MakeKnownModel(rep);
  auto modes = ShapeModelModes::New();
  modes->SetModel(model, "known.h5");
  ExpectError([&] { modes->RequireMode(4); }, "known.h5: no mode 4 (the model has 3 modes");
  ExpectError([&] { modes->GetModeShape(0, 1.0); }, "no mode 0");
  ExpectError([&] { modes->GetBatchModes({ 1, 7 }); }, "no mode 7");
  for (const double k :
       { 0.0, -1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity() })
  {
    ExpectError([&] { modes->SetStandardDeviations(k); }, "standardDeviations");
  }
  EXPECT_EQ(modes->GetStandardDeviations(), 3.0);
}

TEST(ShapeModelModes, BatchNamesSortMeanThenEachModesSides)
{
  auto rep = test::MakeCraniofacialRepresenter(5);
  auto model = MakeKnownModel(rep);
  auto modes = ShapeModelModes::New();
  modes->SetModel(model);
  modes->SetNumberOfModes(5);
  EXPECT_EQ(modes->GetBatchModes(), (std::vector<unsigned>{ 1, 2, 3 })); // the model has 3
  modes->SetNumberOfModes(2);
  EXPECT_EQ(modes->GetBatchModes(), (std::vector<unsigned>{ 1, 2 }));
  EXPECT_EQ(modes->GetBatchModes({ 3 }), (std::vector<unsigned>{ 3 }));
  std::vector<std::string> names{ "mean" };
  for (const unsigned j : { 1u, 2u, 3u })
  {
    names.push_back(modes->MakeShapeName(j, -1.5));
    names.push_back(modes->MakeShapeName(j, 1.5));
  }
  EXPECT_EQ(names[1], "mode_01_minus1.5sd");
  EXPECT_EQ(names[2], "mode_01_plus1.5sd");
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
}
