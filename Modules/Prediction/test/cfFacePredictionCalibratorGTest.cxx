#include "cfFacePredictionCalibrator.h"

#include "cfFacePredictionCalibrationHDF5IO.h"
#include "cfFacePredictionTestData.h"
#include "cfFaceFromSkullReconstructor.h"
#include "cfMeshMeasures.h"
#include "cfShapeModelTestData.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <optional>

using namespace cf;
using Method = FaceFromSkullReconstructor::MethodType;
using Selection = FaceFromSkullReconstructor::NoiseVarianceSelectionType;

namespace
{
/** Fraction of the face vertices of `test` whose error along the normal is within 2 predicted sd. */
double
FractionWithin2Sd(FaceFromSkullReconstructor * r, const ShapeSampleSet & test)
{
  const auto * rep = test.GetRepresenter();
  const auto   f = rep->RequireSegment("face");
  const auto   o = rep->GetSegmentPointOffset(f), nf = rep->GetSegmentNumberOfPoints(f);
  double       within = 0, total = 0;
  for (Eigen::Index j = 0; j < test.GetNumberOfSubjects(); ++j)
  {
    const Eigen::VectorXd x = test.GetData().col(j);
    const auto            p = r->Predict(x, test.GetValidity().col(j));
    const auto            normals = ComputeVertexNormals(*rep->VectorToMesh(x, f));
    for (Eigen::Index v = 0; v < nf; ++v)
    {
      const Eigen::Vector3d e = x.segment<3>(3 * (o + v)) - p.Shape.segment<3>(3 * (o + v));
      within += std::abs(normals.row(v).normalized().dot(e.transpose())) <= 2.0 * p.PredictedStd[v] ? 1 : 0;
      ++total;
    }
  }
  return within / total;
}

FacePredictionCalibrator::Pointer
MakeCalibrator(const ShapeSampleSet * samples)
{
  auto c = FacePredictionCalibrator::New();
  c->SetSamples(samples);
  c->SetModelBuilder([](const ShapeSampleSet * s) { return test::BuildModel(s); });
  c->SetKnownSegments({ "cranium", "mandible" });
  c->SetTargetSegment("face");
  return c;
}
} // namespace

// The cohort where least squares over all modes overfits the skull's own variation (30 skull-only factors):
// the calibration's σ², chosen on the training meshes only, must predict new subjects' faces better than least
// squares and better than the in-sample leave-one-out on the scores, with a calibrated uncertainty.
TEST(FacePredictionCalibrator, CrossValidatedNoiseVarianceBeatsLeastSquaresOnNewSubjects)
{
  auto            rep = test::MakeCraniofacialRepresenter(8);
  auto            truth = test::MakeSkullFaceModel(rep, 3, 30, 3, 0.2, 17);
  std::mt19937_64 g(2);
  auto            train = truth.DrawSamples(40, g);
  auto            test = truth.DrawSamples(30, g);
  auto            model = test::BuildModel(train);

  auto calibrator = MakeCalibrator(train);
  calibrator->Compute();
  const FacePredictionCalibration c = calibrator->GetCalibrationFor(model);
  std::cout << "calibration: sigma2 " << c.NoiseVariance << ", scale " << c.UncertaintyScale << ", CV error "
            << c.MeanError << " (least squares " << c.LeastSquaresMeanError << "), within 2 sd " << c.FractionWithin2Sd
            << '\n';
  EXPECT_GT(c.NoiseVariance, 0.0);
  EXPECT_LT(c.MeanError, 0.9 * c.LeastSquaresMeanError);
  EXPECT_EQ(c.NumberOfModes, model->GetNumberOfModes());
  EXPECT_EQ(c.NumberOfFolds, 5u);
  EXPECT_GT(c.FractionWithin2Sd, 0.9);
  EXPECT_LT(c.FractionWithin2Sd, 0.98);

  auto r = FaceFromSkullReconstructor::New();
  r->SetModel(model);
  r->SetCalibration(c);
  r->SetKnownSegments({ "cranium", "mandible" });
  r->SetMethod(Method::LeastSquares);
  const double ls = test::MeanFaceError(r, *test);
  r->SetMethod(Method::Posterior);
  r->SetNoiseVarianceSelection(Selection::LeaveOneOut);
  const double inSample = test::MeanFaceError(r, *test);
  const double inSampleWithin = FractionWithin2Sd(r, *test);
  r->SetNoiseVarianceSelection(Selection::Automatic); // the default: the calibration
  const double calibrated = test::MeanFaceError(r, *test);
  EXPECT_TRUE(r->GetUsedModelCalibration());
  EXPECT_EQ(r->GetSelectedNoiseVariance(), c.NoiseVariance);
  const double within = FractionWithin2Sd(r, *test);
  std::cout << "new subjects: least squares " << ls << " mm, in-sample LOO " << inSample << " mm (" << inSampleWithin
            << " within 2 sd), calibrated " << calibrated << " mm (" << within << " within 2 sd)\n";
  EXPECT_LT(calibrated, 0.9 * ls);
  EXPECT_LE(calibrated, inSample);
  // Not under-covering. The scale is measured on fold models built from 4/5 of the subjects, whose errors are
  // larger than the full model's, so new subjects of this small cohort are slightly over-covered (0.99 here).
  EXPECT_GE(within, 0.90);
  EXPECT_LE(within, 0.995);

  // Calibrated with the skull warp (the default): a reconstructor without it does not use the calibration.
  EXPECT_EQ(c.SkullWarp, calibrator->GetSkullWarp());
  EXPECT_EQ(c.SkullWarp, SkullWarpSettings());
  r->SetSkullWarp(false);
  test::MeanFaceError(r, *test);
  EXPECT_FALSE(r->GetUsedModelCalibration());
  r->SetSkullWarp(true);

  // Another target or other known segments: the calibration does not apply.
  r->SetKnownSegments({ "cranium" });
  test::MeanFaceError(r, *test);
  EXPECT_FALSE(r->GetUsedModelCalibration());
}

TEST(FacePredictionCalibrator, IsStoredInTheModelFileAndRejectsImpossibleValues)
{
  auto            rep = test::MakeCraniofacialRepresenter(6);
  auto            truth = test::MakeGaussianShapeModel(rep, 4, 0.3, 9);
  std::mt19937_64 g(5);
  auto            train = truth.DrawSamples(15, g);
  auto            model = test::BuildModel(train);
  auto            calibrator = MakeCalibrator(train);
  calibrator->SetNumberOfFolds(3);
  calibrator->Compute();
  ASSERT_EQ(calibrator->GetCandidateMeanErrors().size(), calibrator->GetCandidates().size());
  const FacePredictionCalibration a = calibrator->GetCalibrationFor(model);

  const std::string path =
    (std::filesystem::temp_directory_path() / ("cfCalibration_" + std::to_string(::getpid()) + ".h5")).string();
  FacePredictionCalibrationHDF5IO::Write(model, a, path);
  std::optional<FacePredictionCalibration> read;
  auto                                     back = FacePredictionCalibrationHDF5IO::Read(path, read);
  EXPECT_EQ(back->GetNumberOfModes(), model->GetNumberOfModes());
  ASSERT_TRUE(read);
  const FacePredictionCalibration b = *read;
  EXPECT_EQ(b.TargetSegment, "face");
  EXPECT_EQ(b.KnownSegments, a.KnownSegments);
  EXPECT_EQ(b.NumberOfModes, a.NumberOfModes);
  EXPECT_EQ(b.NoiseVariance, a.NoiseVariance);
  EXPECT_EQ(b.UncertaintyScale, a.UncertaintyScale);
  EXPECT_EQ(b.NumberOfFolds, 3u);
  EXPECT_EQ(b.MeanError, a.MeanError);
  EXPECT_EQ(b.LeastSquaresMeanError, a.LeastSquaresMeanError);
  EXPECT_EQ(b.FractionWithin2Sd, a.FractionWithin2Sd);
  EXPECT_EQ(b.SkullWarp, a.SkullWarp);
  EXPECT_GT(b.SkullWarp.ControlPoints, 0u);
  // Without a calibration the file has no /cranioface/prediction, and reads back without one.
  FacePredictionCalibrationHDF5IO::Write(model, std::nullopt, path);
  FacePredictionCalibrationHDF5IO::Read(path, read);
  EXPECT_FALSE(read);
  // Without the warp it is recorded as such (skullWarpControlPoints 0).
  FacePredictionCalibration noWarp = a;
  noWarp.SkullWarp = SkullWarpSettings::Disabled();
  FacePredictionCalibrationHDF5IO::Write(model, noWarp, path);
  FacePredictionCalibrationHDF5IO::Read(path, read);
  ASSERT_TRUE(read);
  EXPECT_EQ(read->SkullWarp, SkullWarpSettings::Disabled());
  std::remove(path.c_str());

  FacePredictionCalibration bad = a;
  bad.NoiseVariance = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(bad.Validate(*model), itk::ExceptionObject);
  bad = a;
  bad.TargetSegment = "ear";
  EXPECT_THROW(bad.Validate(*model), itk::ExceptionObject);
  bad = a;
  bad.UncertaintyScale = 0.0;
  EXPECT_THROW(bad.Validate(*model), itk::ExceptionObject);
  bad = a;
  bad.SkullWarp.Smoothing = -1.0;
  EXPECT_THROW(bad.Validate(*model), itk::ExceptionObject);
  bad = a;
  bad.NumberOfModes = model->GetNumberOfModes() + 1;
  EXPECT_THROW(bad.Validate(*model), itk::ExceptionObject);
  EXPECT_THROW(FacePredictionCalibrationHDF5IO::Write(model, bad, path), itk::ExceptionObject);
  EXPECT_FALSE(std::filesystem::exists(path));
  // A calibration for fewer modes does not fit a model truncated below them.
  EXPECT_THROW(a.Validate(*model->CreateTruncated(1)), itk::ExceptionObject);
}

TEST(FacePredictionCalibrator, RejectsTooFewSubjectsAndMissingBuilder)
{
  auto            rep = test::MakeCraniofacialRepresenter(6);
  auto            truth = test::MakeGaussianShapeModel(rep, 3, 0.3, 4);
  std::mt19937_64 g(6);
  auto            few = truth.DrawSamples(5, g);
  auto            c = MakeCalibrator(few);
  try
  {
    c->Compute(); // 5 folds of 5 subjects: 4 training subjects each, fine
  }
  catch (const itk::ExceptionObject & e)
  {
    FAIL() << e.GetDescription();
  }
  c->SetNumberOfFolds(6);
  EXPECT_THROW(c->Compute(), itk::ExceptionObject);
  c->SetNumberOfFolds(1);
  EXPECT_THROW(c->Compute(), itk::ExceptionObject);
  auto none = FacePredictionCalibrator::New();
  none->SetSamples(few);
  EXPECT_THROW(none->Compute(), itk::ExceptionObject);
  EXPECT_THROW(c->SetCandidates({ -1.0 }), itk::ExceptionObject);
  EXPECT_THROW(none->GetCalibrationFor(test::BuildModel(few)), itk::ExceptionObject);

  // The callers' rule: at most one fold per subject, none when a fold would keep fewer than 3 training subjects.
  EXPECT_EQ(FacePredictionCalibrator::FeasibleNumberOfFolds(5, 100), 5u);
  EXPECT_EQ(FacePredictionCalibrator::FeasibleNumberOfFolds(5, 4), 4u);
  EXPECT_EQ(FacePredictionCalibrator::FeasibleNumberOfFolds(6, 5), 5u);
  EXPECT_EQ(FacePredictionCalibrator::FeasibleNumberOfFolds(5, 3), 0u);
  EXPECT_EQ(FacePredictionCalibrator::FeasibleNumberOfFolds(1, 10), 0u);
  EXPECT_EQ(FacePredictionCalibrator::FeasibleNumberOfFolds(0, 10), 0u);
}

// A statismo model of contours (line mesh, as statismo's hand example) is not a skull–face model: the skull–face
// model reader and the reconstructor refuse it in one line, the reader naming the file.
TEST(FacePredictionCalibrator, SkullFaceUsesRefuseLineMeshModels)
{
  const auto        model = test::MakeContourModel();
  const std::string path = (std::filesystem::path(CRANIOFACE_TEST_OUTPUT_DIR) / "cfLineMeshModel.h5").string();
  FacePredictionCalibrationHDF5IO::Write(model, std::nullopt, path);
  std::optional<FacePredictionCalibration> calibration;
  try
  {
    FacePredictionCalibrationHDF5IO::Read(path, calibration);
    ADD_FAILURE() << "a line-mesh model was read as a skull–face model";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_EQ(std::string(e.GetDescription()),
              path + " is a line-mesh model (2-point cells); a skull–face model of triangle meshes is needed");
  }
  auto reconstructor = FaceFromSkullReconstructor::New();
  reconstructor->SetModel(model);
  try
  {
    reconstructor->Update();
    ADD_FAILURE() << "the reconstructor accepted a line-mesh model";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("face reconstruction: the model is a line-mesh model"),
              std::string::npos)
      << e.GetDescription();
  }
  std::remove(path.c_str());
}
