#include "cfPCAShapeModelEstimator.h"
#include "cfShapeModelTestData.h"

#include "itkMultiThreaderBase.h"

#include <Eigen/SVD>
#include <gtest/gtest.h>

#include <limits>

using namespace cf;

namespace
{
ShapeModel::Pointer
Build(const ShapeSampleSet * samples, PCAShapeModelEstimator::ModeSelectionType sel, double rv, unsigned modes,
      bool fixedZeroNoise)
{
  auto estimator = PCAShapeModelEstimator::New();
  estimator->SetInput(samples);
  estimator->SetModeSelection(sel);
  estimator->SetRetainedVariance(rv);
  estimator->SetNumberOfModes(modes);
  if (fixedZeroNoise)
  {
    estimator->SetNoiseVarianceMode(PCAShapeModelEstimator::NoiseVarianceModeType::Fixed);
    estimator->SetNoiseVariance(0.0);
  }
  estimator->Update();
  ShapeModel::Pointer model = estimator->GetOutput();
  model->DisconnectPipeline();
  return model;
}
} // namespace

TEST(PCAShapeModelEstimator, EqualsIndependentSVD)
{
  auto            rep = test::MakeCraniofacialRepresenter(10);
  auto            truth = test::MakeGaussianShapeModel(rep, 8, 0.3, 11);
  std::mt19937_64 generator(5);
  auto            samples = truth.DrawSamples(40, generator);
  auto            model = Build(samples, PCAShapeModelEstimator::ModeSelectionType::RetainedVariance, 1.0, 0, true);

  // Independent route: SVD of the centred data matrix (n × d).
  const Eigen::MatrixXd          X = samples->GetData();
  const Eigen::VectorXd          mean = X.rowwise().mean();
  const Eigen::MatrixXd          X0 = (X.colwise() - mean).transpose();
  Eigen::BDCSVD<Eigen::MatrixXd> svd(X0, Eigen::ComputeThinV);
  const Eigen::VectorXd          lambda = svd.singularValues().array().square() / (X.cols() - 1);

  ASSERT_EQ(model->GetNumberOfModes(), X.cols() - 1);
  EXPECT_LT(test::RelativeDifference(model->GetMean(), mean), 1e-12);
  EXPECT_LT(test::RelativeDifference(model->GetVariance(), lambda.head(X.cols() - 1)), 1e-8);
  // Modes orthonormal and equal to the SVD's up to sign.
  const Eigen::MatrixXd & U = model->GetBasis();
  EXPECT_LT((U.transpose() * U - Eigen::MatrixXd::Identity(U.cols(), U.cols())).cwiseAbs().maxCoeff(), 1e-10);
  for (int j = 0; j < 10; ++j)
  {
    EXPECT_NEAR(std::abs(U.col(j).dot(svd.matrixV().col(j))), 1.0, 1e-8) << "mode " << j;
  }
  // Projection of a training subject with all modes reproduces it (< 1e-6 mm).
  for (int i = 0; i < 3; ++i)
  {
    const Eigen::VectorXd x = X.col(i);
    EXPECT_LT((model->Project(x) - x).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LT((model->DrawSample(model->ComputeCoefficients(x)) - x).cwiseAbs().maxCoeff(), 1e-6);
    // stored scores are those coefficients
    EXPECT_LT((model->GetScores().col(i) - model->ComputeCoefficients(x)).cwiseAbs().maxCoeff(), 1e-8);
  }
}

TEST(PCAShapeModelEstimator, ModeSelectionAndNoiseVariance)
{
  auto            rep = test::MakeCraniofacialRepresenter(10);
  auto            truth = test::MakeGaussianShapeModel(rep, 5, 0.5, 3);
  std::mt19937_64 generator(9);
  auto            samples = truth.DrawSamples(200, generator);
  auto            estimator = PCAShapeModelEstimator::New();
  estimator->SetInput(samples);
  estimator->SetModeSelection(PCAShapeModelEstimator::ModeSelectionType::NumberOfModes);
  estimator->SetNumberOfModes(5);
  estimator->Update();
  auto model = estimator->GetOutput();
  EXPECT_EQ(model->GetNumberOfModes(), 5);
  // PPCA's σ² recovers the noise (0.25 mm²) within 10 %.
  EXPECT_NEAR(model->GetNoiseVariance(), 0.25, 0.025);
  // statismo's convention: variance = λ − σ²
  const auto & lambda = estimator->GetSampleEigenvalues();
  EXPECT_NEAR(model->GetVariance()[0] + model->GetNoiseVariance(), lambda[0], 1e-9 * lambda[0]);

  // 95 % retained variance: the smallest count that reaches it.
  estimator->SetModeSelection(PCAShapeModelEstimator::ModeSelectionType::RetainedVariance);
  estimator->SetRetainedVariance(0.95);
  estimator->Update();
  const auto   m = estimator->GetOutput()->GetNumberOfModes();
  const double total = lambda.sum();
  EXPECT_GE(lambda.head(m).sum(), 0.95 * total * (1 - 1e-12));
  EXPECT_LT(lambda.head(m - 1).sum(), 0.95 * total);
}

TEST(PCAShapeModelEstimator, SameResultAtAnyThreadCount)
{
  auto            rep = test::MakeCraniofacialRepresenter(10);
  auto            truth = test::MakeGaussianShapeModel(rep, 6, 0.3, 4);
  std::mt19937_64 generator(2);
  auto            samples = truth.DrawSamples(300, generator);
  const auto      saved = itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads();
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(1);
  auto a = Build(samples, PCAShapeModelEstimator::ModeSelectionType::NumberOfModes, 0, 20, false);
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(4);
  auto b = Build(samples, PCAShapeModelEstimator::ModeSelectionType::NumberOfModes, 0, 20, false);
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(saved);
  EXPECT_EQ((a->GetBasis() - b->GetBasis()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((a->GetVariance() - b->GetVariance()).cwiseAbs().maxCoeff(), 0.0);
}

TEST(PCAShapeModelEstimator, RejectsBadInput)
{
  auto            rep = test::MakeCraniofacialRepresenter(6);
  auto            truth = test::MakeGaussianShapeModel(rep, 3, 0.1, 4);
  std::mt19937_64 generator(2);
  auto            two = truth.DrawSamples(2, generator);
  auto            estimator = PCAShapeModelEstimator::New();
  estimator->SetInput(two);
  try
  {
    estimator->Update();
    FAIL() << "two subjects accepted";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("at least 3"), std::string::npos) << e.GetDescription();
  }
  // a subject whose cranium has another vertex count
  auto samples = truth.DrawSamples(4, generator);
  auto small = test::MakeSpherePatch(4, 4, 80, Eigen::Vector3d::Zero(), 0, 1);
  auto meshes = samples->GetSubjectMeshes(0);
  try
  {
    samples->AddSubject("odd", { small, meshes[1], meshes[2] });
    FAIL() << "a cranium with another vertex count accepted";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("odd cranium"), std::string::npos) << e.GetDescription();
  }
  // invalid parameter
  estimator->SetInput(samples);
  estimator->SetRetainedVariance(1.5);
  EXPECT_THROW(estimator->Update(), itk::ExceptionObject);
}

TEST(PCAShapeModelEstimator, MissingDataModelUsesPartialSubjects)
{
  // Half the subjects miss the vault (cranium points above z = 60 mm).
  auto            rep = test::MakeCraniofacialRepresenter(10);
  auto            truth = test::MakeGaussianShapeModel(rep, 6, 0.3, 21);
  std::mt19937_64 generator(7);
  auto            samples = truth.DrawSamples(40, generator);
  test::RemoveVaultInHalf(*samples, "cranium", 60.0);
  ASSERT_TRUE(samples->HasMissingData());

  auto estimator = PCAShapeModelEstimator::New();
  estimator->SetInput(samples);
  estimator->SetModeSelection(PCAShapeModelEstimator::ModeSelectionType::NumberOfModes);
  estimator->SetNumberOfModes(6);
  estimator->SetMissingDataMethod(PCAShapeModelEstimator::MissingDataMethodType::MinimalFittingVolume);
  estimator->Update();
  ShapeModel::Pointer mfv = estimator->GetOutput();
  mfv->DisconnectPipeline();
  EXPECT_LT(mfv->GetRepresenter()->GetSegmentNumberOfPoints(0), rep->GetSegmentNumberOfPoints(0));
  EXPECT_EQ(mfv->GetRepresenter()->GetSegmentNumberOfPoints(2), rep->GetSegmentNumberOfPoints(2));

  estimator->SetMissingDataMethod(PCAShapeModelEstimator::MissingDataMethodType::PPCA);
  estimator->Update();
  ShapeModel::Pointer em = estimator->GetOutput();
  EXPECT_TRUE(estimator->GetConverged()) << estimator->GetNumberOfIterations();
  EXPECT_EQ(em->GetRepresenter()->GetNumberOfPoints(), rep->GetNumberOfPoints());
  const Eigen::MatrixXd & U = em->GetBasis();
  EXPECT_LT((U.transpose() * U - Eigen::MatrixXd::Identity(6, 6)).cwiseAbs().maxCoeff(), 1e-10);
  // ML σ² is biased low by about (n − 1 − q)/n on few subjects: 0.09 × 33/40 ≈ 0.074.
  EXPECT_NEAR(em->GetNoiseVariance(), 0.074, 0.015);

  // The EM model's subspace matches the true one: new complete subjects are reconstructed to the noise level
  // over the whole cranium, vault included.
  double err = 0.0;
  int    count = 0;
  for (int i = 0; i < 20; ++i)
  {
    const Eigen::VectorXd x = truth.Draw(generator);
    const Eigen::VectorXd p = em->Project(x);
    const auto            o = rep->GetSegmentPointOffset(0);
    for (Eigen::Index v = 0; v < rep->GetSegmentNumberOfPoints(0); ++v)
    {
      err += (p.segment<3>(3 * (o + v)) - x.segment<3>(3 * (o + v))).norm();
      ++count;
    }
  }
  err /= count;
  // 0.3 mm noise per coordinate → ≈ 0.48 mm mean 3D distance
  EXPECT_LT(err, 0.6);
}
