#include "cfGeneralizedProcrustesFilter.h"
#include "cfShapeModelTestData.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

using namespace cf;

namespace
{
Eigen::Matrix3d
RandomRotation(std::mt19937_64 & g)
{
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Quaterniond               q(normal(g), normal(g), normal(g), normal(g));
  return q.normalized().toRotationMatrix();
}

/** Applies x → sRx + t to every point of subject j. */
void
Transform(Eigen::Ref<Eigen::VectorXd> x, double s, const Eigen::Matrix3d & R, const Eigen::Vector3d & t)
{
  for (Eigen::Index i = 0; i < x.size() / 3; ++i)
  {
    x.segment<3>(3 * i) = s * R * x.segment<3>(3 * i) + t;
  }
}

/** The largest distance between a and G(b) for the best single similarity G over the valid points. */
double
ResidualAfterCommonSimilarity(const ShapeSampleSet & aligned, const ShapeSampleSet & original)
{
  const auto A = aligned.GetData();
  const auto B = original.GetData();
  const auto V = aligned.GetValidity();
  const auto p = A.rows() / 3;
  // Estimate G on a complete subject, then check every subject and every segment.
  Eigen::Index c = 0;
  while (!V.col(c).all())
  {
    ++c;
  }
  const Eigen::Matrix<double, 3, Eigen::Dynamic> a0 =
    Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>>(A.col(c).data(), 3, p);
  const Eigen::Matrix<double, 3, Eigen::Dynamic> b0 =
    Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>>(B.col(c).data(), 3, p);
  const Eigen::Matrix4d G = Eigen::umeyama(b0, a0, true);
  double                worst = 0.0;
  for (Eigen::Index j = 0; j < A.cols(); ++j)
  {
    for (Eigen::Index i = 0; i < p; ++i)
    {
      if (V(i, j))
      {
        const Eigen::Vector3d g = G.topLeftCorner<3, 3>() * B.col(j).segment<3>(3 * i) + G.topRightCorner<3, 1>();
        worst = std::max(worst, (g - A.col(j).segment<3>(3 * i)).norm());
      }
    }
  }
  return worst;
}
} // namespace

TEST(GeneralizedProcrustesFilter, UndoesSimilarityTransformsAndCarriesTheFace)
{
  auto rep = test::MakeCraniofacialRepresenter(10);
  // No noise and identical shapes up to the transforms: alignment must be exact.
  auto truth = test::MakeGaussianShapeModel(rep, 1, 0.0, 1);
  truth.W.setZero();
  std::mt19937_64 g(3);
  auto            original = truth.DrawSamples(6, g);
  auto            moved = ShapeSampleSet::New();
  moved->DeepCopy(original);
  std::uniform_real_distribution<double> scale(0.8, 1.25), shift(-40, 40);
  for (Eigen::Index j = 1; j < 6; ++j)
  {
    Transform(moved->GetData().col(j), scale(g), RandomRotation(g), Eigen::Vector3d(shift(g), shift(g), shift(g)));
  }
  auto gpa = GeneralizedProcrustesFilter::New();
  gpa->SetInput(moved);
  gpa->Update();
  EXPECT_LT(gpa->GetResidualRMS(), 1e-8);
  // every subject, face included, equals the original up to one common similarity
  EXPECT_LT(ResidualAfterCommonSimilarity(*gpa->GetOutput(), *original), 1e-7);
  // millimetres are kept: the subjects' scale factors have geometric mean 1
  double logScale = 0.0;
  for (const auto & t : gpa->GetTransforms())
  {
    logScale += std::log(t.Scale);
  }
  EXPECT_NEAR(logScale, 0.0, 1e-9);
}

TEST(GeneralizedProcrustesFilter, OnlyValidPointsDriveTheAlignment)
{
  auto rep = test::MakeCraniofacialRepresenter(10);
  auto truth = test::MakeGaussianShapeModel(rep, 1, 0.0, 1);
  truth.W.setZero();
  std::mt19937_64 g(8);
  auto            original = truth.DrawSamples(6, g);
  auto            moved = ShapeSampleSet::New();
  moved->DeepCopy(original);
  for (Eigen::Index j = 1; j < 6; ++j)
  {
    Transform(moved->GetData().col(j), 1.0, RandomRotation(g), Eigen::Vector3d(5.0 * j, 0, 0));
  }
  // Every second subject misses its vault; its cranium points there are also wrong, which must not matter.
  test::RemoveVaultInHalf(*moved, "cranium", 60.0);
  auto gpa = GeneralizedProcrustesFilter::New();
  gpa->SetInput(moved);
  gpa->SetScaling(false);
  gpa->Update();
  EXPECT_LT(ResidualAfterCommonSimilarity(*gpa->GetOutput(), *original), 1e-7);
  for (const auto & t : gpa->GetTransforms())
  {
    EXPECT_NEAR(t.Scale, 1.0, 1e-12); // rigid on request
  }
}

TEST(GeneralizedProcrustesFilter, ReducesShapeSpreadOnANoisyCohort)
{
  auto            rep = test::MakeCraniofacialRepresenter(10);
  auto            truth = test::MakeGaussianShapeModel(rep, 4, 0.2, 5);
  std::mt19937_64 g(4);
  auto            original = truth.DrawSamples(10, g);
  auto            moved = ShapeSampleSet::New();
  moved->DeepCopy(original);
  for (Eigen::Index j = 0; j < 10; ++j)
  {
    Transform(moved->GetData().col(j), 1.0 + 0.02 * j, RandomRotation(g), Eigen::Vector3d(3.0 * j, -2.0 * j, 1));
  }
  auto gpa = GeneralizedProcrustesFilter::New();
  gpa->SetInput(moved);
  gpa->Update();
  // after alignment the spread is about the shape variation itself (a few mm), not the transforms (tens of mm)
  EXPECT_LT(gpa->GetResidualRMS(), 12.0);
  EXPECT_GT(gpa->GetNumberOfIterations(), 0u);
  const auto A = gpa->GetOutput()->GetData();
  EXPECT_LT(((A.colwise() - A.rowwise().mean()).colwise().norm() / std::sqrt(A.rows() / 3.0)).maxCoeff(), 15.0);
}
