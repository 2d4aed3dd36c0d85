#include "cfPCAShapeModelEstimator.h"
#include "cfShapeModelEvaluation.h"
#include "cfShapeModelTestData.h"

#include <gtest/gtest.h>

#include <fstream>

using namespace cf;

TEST(ShapeModelEvaluation, MetricsOnAKnownCohort)
{
  auto            rep = test::MakeCraniofacialRepresenter(8);
  auto            truth = test::MakeGaussianShapeModel(rep, 4, 0.3, 31);
  std::mt19937_64 g(6);
  auto            samples = truth.DrawSamples(15, g);
  auto            estimator = PCAShapeModelEstimator::New();
  estimator->SetRetainedVariance(1.0);
  auto model = estimator->Estimate(*samples);

  const auto compact = ComputeCompactness(*model);
  ASSERT_EQ(compact.GetNumberOfRows(), static_cast<size_t>(model->GetNumberOfModes()));
  for (size_t r = 1; r < compact.GetNumberOfRows(); ++r)
  {
    EXPECT_GE(compact.GetNumber(r, "cumulative_fraction"), compact.GetNumber(r - 1, "cumulative_fraction"));
  }
  EXPECT_NEAR(compact.GetNumber(compact.GetNumberOfRows() - 1, "cumulative_fraction"), 1.0, 1e-6);

  // Fig. 6: training subjects, reconstruction error falls to 0 with all modes.
  const auto rec = ComputeReconstructionErrorVersusModes(*model, *samples, "face");
  EXPECT_GT(rec.GetNumber(0, "mean_error_mm"), 1.0);
  EXPECT_LT(rec.GetNumber(rec.GetNumberOfRows() - 1, "mean_error_mm"), 1e-6);

  const auto gen = ComputeGeneralization(*samples, estimator, "cranium", 6);
  EXPECT_LT(gen.GetNumber(3, "mean_error_mm"), gen.GetNumber(0, "mean_error_mm"));
  EXPECT_NEAR(gen.GetNumber(0, "coverage"), 1.0, 1e-12);
  // with the true rank (4) the left-out error is about the noise (0.3 mm per coordinate → ≈ 0.5 mm)
  EXPECT_LT(gen.GetNumber(3, "mean_error_mm"), 0.8);

  const auto spec = ComputeSpecificity(*model, *samples, "", 3, 20, 1);
  EXPECT_EQ(spec.GetNumberOfRows(), 3u);
  EXPECT_GT(spec.GetNumber(0, "mean_error_mm"), 0.0);

  auto       reconstructor = FaceFromSkullReconstructor::New();
  const auto loo = EvaluateLeaveOneOutFacePrediction(*samples, estimator, reconstructor);
  ASSERT_EQ(loo.PerSubject.GetNumberOfRows(), 15u);
  const double looError = loo.Summary.GetNumber(0, "mean_error_mm");
  const auto   training = EvaluateFacePrediction(*model, *samples, reconstructor);
  const double trainingError = training.Summary.GetNumber(0, "mean_error_mm");
  std::cout << "face error: training " << trainingError << " mm, leave-one-out " << looError << " mm\n";
  EXPECT_LT(trainingError, looError);
  EXPECT_LT(looError, 1.5);
  ASSERT_TRUE(loo.ErrorMesh->HasPointData("MeanError"));
  EXPECT_NEAR(loo.ErrorMesh->GetPointData("MeanError").mean(), looError, 1e-6 * looError + 1e-9);
  // region columns (the test face has three latitude bands)
  EXPECT_NO_THROW(loo.PerSubject.Get(0, "mean_error_region_1"));

  const std::string file = std::string(CRANIOFACE_TEST_OUTPUT_DIR) + "/cfShapeModelLOO.csv";
  loo.PerSubject.Write(file);
  std::ifstream in(file);
  std::string   line;
  int           lines = 0;
  while (std::getline(in, line))
  {
    ++lines;
  }
  EXPECT_EQ(lines, 16);
}

TEST(ShapeModelEvaluation, MissingDataModelBeatsMinimalFittingVolume)
{
  // Half the subjects miss the vault. The paper's model drops the vault for everyone; the missing-data model
  // keeps it, so it generalises over the whole cranium, and predicts the face no worse.
  auto            rep = test::MakeCraniofacialRepresenter(8);
  auto            truth = test::MakeGaussianShapeModel(rep, 5, 0.3, 41);
  std::mt19937_64 g(8);
  auto            samples = truth.DrawSamples(24, g);
  test::RemoveVaultInHalf(*samples, "cranium", 60.0);

  auto estimator = PCAShapeModelEstimator::New();
  estimator->SetModeSelection(PCAShapeModelEstimator::ModeSelectionType::NumberOfModes);
  estimator->SetNumberOfModes(5);
  estimator->SetMissingDataMethod(PCAShapeModelEstimator::MissingDataMethodType::MinimalFittingVolume);
  const auto genMFV = ComputeGeneralization(*samples, estimator, "cranium", 5);
  auto       reconstructor = FaceFromSkullReconstructor::New();
  const auto faceMFV = EvaluateLeaveOneOutFacePrediction(*samples, estimator, reconstructor);
  estimator->SetMissingDataMethod(PCAShapeModelEstimator::MissingDataMethodType::PPCA);
  const auto genEM = ComputeGeneralization(*samples, estimator, "cranium", 5);
  const auto faceEM = EvaluateLeaveOneOutFacePrediction(*samples, estimator, reconstructor);

  const double covMFV = genMFV.GetNumber(4, "coverage"), covEM = genEM.GetNumber(4, "coverage");
  const double errMFV = genMFV.GetNumber(4, "mean_error_mm"), errEM = genEM.GetNumber(4, "mean_error_mm");
  const double fMFV = faceMFV.Summary.GetNumber(0, "mean_error_mm"), fEM = faceEM.Summary.GetNumber(0, "mean_error_mm");
  std::cout << "cranium generalisation (5 modes): MFV " << errMFV << " mm on " << covMFV << " of the points, PPCA "
            << errEM << " mm on " << covEM << "; LOO face: MFV " << fMFV << " mm, PPCA " << fEM << " mm\n";
  EXPECT_NEAR(covEM, 1.0, 1e-12);
  EXPECT_LT(covMFV, 0.95);
  EXPECT_LT(errEM, 1.2 * errMFV); // over more points (the vault) at about the same error
  EXPECT_LE(fEM, 1.05 * fMFV);

  // Region by region: on the points every subject has, both models see the same data; on the vault only the
  // missing-data model has anything to say.
  const ShapeRepresenter::ValidityType shared = samples->GetCommonValidity();
  const ShapeRepresenter::ValidityType vault = !shared;
  estimator->SetMissingDataMethod(PCAShapeModelEstimator::MissingDataMethodType::MinimalFittingVolume);
  const auto sharedMFV = ComputeGeneralization(*samples, estimator, "cranium", 5, shared);
  const auto vaultMFV = ComputeGeneralization(*samples, estimator, "cranium", 5, vault);
  estimator->SetMissingDataMethod(PCAShapeModelEstimator::MissingDataMethodType::PPCA);
  const auto sharedEM = ComputeGeneralization(*samples, estimator, "cranium", 5, shared);
  const auto vaultEM = ComputeGeneralization(*samples, estimator, "cranium", 5, vault);
  std::cout << "shared region: MFV " << sharedMFV.GetNumber(4, "mean_error_mm") << " mm, PPCA "
            << sharedEM.GetNumber(4, "mean_error_mm") << " mm; vault: PPCA " << vaultEM.GetNumber(4, "mean_error_mm")
            << " mm on " << vaultEM.GetNumber(4, "coverage") << " of it\n";
  EXPECT_NEAR(sharedMFV.GetNumber(4, "coverage"), 1.0, 1e-12);
  EXPECT_NEAR(sharedEM.GetNumber(4, "coverage"), 1.0, 1e-12);
  EXPECT_EQ(vaultMFV.GetNumber(4, "coverage"), 0.0);
  EXPECT_TRUE(std::isnan(vaultMFV.GetNumber(4, "mean_error_mm")));
  EXPECT_NEAR(vaultEM.GetNumber(4, "coverage"), 1.0, 1e-12);
  EXPECT_LT(sharedEM.GetNumber(4, "mean_error_mm"), 1.2 * sharedMFV.GetNumber(4, "mean_error_mm"));
  EXPECT_LT(vaultEM.GetNumber(4, "mean_error_mm"), 3.0 * sharedEM.GetNumber(4, "mean_error_mm"));
  EXPECT_THROW(
    ComputeGeneralization(*samples, estimator, "cranium", 5, ShapeRepresenter::ValidityType::Constant(3, true)),
    itk::ExceptionObject);
}
