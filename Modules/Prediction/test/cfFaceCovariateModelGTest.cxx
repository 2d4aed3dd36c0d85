#include "cfFaceCovariateModel.h"

#include "cfFaceFromSkullReconstructor.h"
#include "cfFacePredictionCalibrationHDF5IO.h"
#include "cfFacePredictionCalibrator.h"
#include "cfMeshMeasures.h"
#include "cfShapeModelTestData.h"

#include "itkMultiThreaderBase.h"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

using namespace cf;
using Selection = FaceFromSkullReconstructor::NoiseVarianceSelectionType;

namespace
{
/** A cohort of the synthetic skull–face model whose covariates are latent factors: sex the sign of a shared factor
 * (the skull shows it), age and BMI two face-only factors (nothing on the skull predicts them), as on real heads. */
struct CovariateCohort
{
  ShapeSampleSet::Pointer          Samples;
  std::vector<FaceCovariateValues> Covariates;
};

constexpr int Shared = 3, SkullOnly = 5, FaceOnly = 3;

CovariateCohort
DrawCohort(const test::GaussianShapeModel & truth, int n, std::mt19937_64 & g, const std::string & prefix)
{
  CovariateCohort c;
  c.Samples = ShapeSampleSet::New();
  c.Samples->SetRepresenter(truth.Representer);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int i = 0; i < n; ++i)
  {
    Eigen::VectorXd z(truth.W.cols());
    for (Eigen::Index j = 0; j < z.size(); ++j)
    {
      z[j] = normal(g);
    }
    Eigen::VectorXd x = truth.Mean + truth.W * z;
    for (Eigen::Index r = 0; r < x.size(); ++r)
    {
      x[r] += truth.NoiseSD * normal(g);
    }
    c.Samples->AddSubjectVector(prefix + std::to_string(i), x);
    FaceCovariateValues v;
    v.Set(FaceCovariate::Sex, z[0] >= 0.0 ? 1.0 : -1.0, "test");
    v.Set(FaceCovariate::Age, std::clamp(45.0 + 12.0 * z[Shared + SkullOnly], 1.0, 120.0), "test");
    v.Set(FaceCovariate::BodyMassIndex, std::clamp(25.0 + 4.0 * z[Shared + SkullOnly + 1], 11.0, 90.0), "test");
    c.Covariates.push_back(v);
  }
  return c;
}

/** Mean face vertex error (mm) of the predictions of `test` given the covariates named in `given`. */
double
MeanFaceError(FaceFromSkullReconstructor * r, const CovariateCohort & test, const std::vector<std::string> & given)
{
  const auto * rep = test.Samples->GetRepresenter();
  const auto   f = rep->RequireSegment("face");
  const auto   o = rep->GetSegmentPointOffset(f), nf = rep->GetSegmentNumberOfPoints(f);
  double       sum = 0.0;
  for (Eigen::Index j = 0; j < test.Samples->GetNumberOfSubjects(); ++j)
  {
    r->SetCovariates(test.Covariates[static_cast<size_t>(j)].Restricted(given));
    const Eigen::VectorXd x = test.Samples->GetData().col(j);
    const auto            p = r->Predict(x, test.Samples->GetValidity().col(j));
    for (Eigen::Index v = 0; v < nf; ++v)
    {
      sum += (x.segment<3>(3 * (o + v)) - p.Shape.segment<3>(3 * (o + v))).norm();
    }
  }
  return sum / static_cast<double>(nf * test.Samples->GetNumberOfSubjects());
}

struct Fixture
{
  ShapeRepresenter::Pointer Representer = test::MakeCraniofacialRepresenter(8);
  test::GaussianShapeModel  Truth = test::MakeSkullFaceModel(Representer, Shared, SkullOnly, FaceOnly, 0.2, 17);
  std::mt19937_64           Generator{ 3 };
  CovariateCohort           Train = DrawCohort(Truth, 40, Generator, "train");
  CovariateCohort           Test = DrawCohort(Truth, 30, Generator, "test");
  ShapeModel::Pointer       Model = test::BuildModel(Train.Samples);
  FaceCovariateModel        Covariates = FaceCovariateModel::Estimate(*Model, Train.Covariates);

  /** A calibration of face-from-skull prediction on the training subjects, with their covariates. */
  FacePredictionCalibrator::Pointer
  NewCalibrator() const
  {
    auto calibrator = FacePredictionCalibrator::New();
    calibrator->SetSamples(Train.Samples);
    calibrator->SetModelBuilder([](const ShapeSampleSet * s) { return test::BuildModel(s); });
    calibrator->SetKnownSegments({ "cranium", "mandible" });
    calibrator->SetTargetSegment("face");
    calibrator->SetSubjectCovariates(Train.Covariates);
    return calibrator;
  }
};
} // namespace

namespace
{
/** `cohort` with each face moved by `millimetres` · ((age − 45) / 12)² towards −y: a face that changes faster the
 * further the age is from the middle, as the soft tissue does in old age. */
CovariateCohort
WithQuadraticAgeEffect(const CovariateCohort & cohort, double millimetres)
{
  CovariateCohort c{ ShapeSampleSet::New(), cohort.Covariates };
  const auto *    rep = cohort.Samples->GetRepresenter();
  c.Samples->SetRepresenter(rep);
  const auto face = rep->RequireSegment("face");
  const auto o = rep->GetSegmentPointOffset(face), nf = rep->GetSegmentNumberOfPoints(face);
  for (Eigen::Index j = 0; j < cohort.Samples->GetNumberOfSubjects(); ++j)
  {
    Eigen::VectorXd x = cohort.Samples->GetData().col(j);
    const double    a = (cohort.Covariates[static_cast<size_t>(j)].Get(FaceCovariate::Age) - 45.0) / 12.0;
    for (Eigen::Index v = 0; v < nf; ++v)
    {
      x[3 * (o + v) + 1] -= millimetres * a * a;
    }
    c.Samples->AddSubjectVector("q" + std::to_string(j), x);
  }
  return c;
}

/** Least-squares regression of the columns of X on the rows of T (with an intercept), evaluated at t. */
Eigen::VectorXd
RegressionAt(const Eigen::MatrixXd & X, const Eigen::MatrixXd & T, const Eigen::VectorXd & t)
{
  Eigen::MatrixXd D(X.cols(), T.rows() + 1);
  D.col(0).setOnes();
  D.rightCols(T.rows()) = T.transpose();
  const Eigen::MatrixXd B = D.colPivHouseholderQr().solve(X.transpose()); // (1 + p) × 3N
  Eigen::VectorXd       d(T.rows() + 1);
  d << 1.0, t;
  return B.transpose() * d;
}
} // namespace

// The conditional model is the Gaussian conditioning of the joint model: with ν = 0 and every subject's value known it
// is the least-squares regression of the training shapes on the covariate's terms (the mean) — age alone for degree 1,
// age and its square for degree 2 — and, knowing nothing, the model.
TEST(FaceCovariateModel, ConditioningIsTheRegressionOnTheCovariates)
{
  Fixture               f;
  const Eigen::MatrixXd X = f.Train.Samples->GetData();
  Eigen::VectorXd       age(X.cols());
  for (Eigen::Index i = 0; i < X.cols(); ++i)
  {
    age[i] = f.Train.Covariates[static_cast<size_t>(i)].Get(FaceCovariate::Age);
  }
  const double given = 0.5 * (age.mean() + age.maxCoeff()); // inside the training range: no tangent
  for (const unsigned degree : { 1u, 2u })
  {
    const auto cm = FaceCovariateModel::Estimate(*f.Model, f.Train.Covariates, { 0.0, degree });
    ASSERT_EQ(cm.Names, (std::vector<std::string>{ "sex", "age", "bmi" }));
    ASSERT_EQ(cm.Terms.size(), degree == 1 ? 3u : 5u); // sex, age, bmi (, age², bmi²)
    EXPECT_EQ(cm.GetDegree(), degree);
    EXPECT_TRUE(cm.GetNote().empty());
    cm.Validate(*f.Model);

    const auto same = cm.Condition(*f.Model, FaceCovariateValues());
    EXPECT_LT(test::RelativeDifference(same->GetMean(), f.Model->GetMean()), 1e-12);
    EXPECT_LT(test::RelativeDifference(same->GetBasis(), f.Model->GetBasis()), 1e-12);

    Eigen::MatrixXd terms(degree, X.cols());
    terms.row(0) = age.transpose();
    Eigen::VectorXd at(degree);
    at[0] = given;
    if (degree == 2)
    {
      terms.row(1) = age.array().square().matrix().transpose();
      at[1] = given * given;
    }
    FaceCovariateValues known;
    known.Set(FaceCovariate::Age, given, "test");
    const auto conditional = cm.Condition(*f.Model, known);
    EXPECT_LT(test::RelativeDifference(conditional->GetMean(), RegressionAt(X, terms, at)), 1e-6) << degree;
    EXPECT_LT(test::RelativeDifference(cm.ConditionalMean(*f.Model, known), conditional->GetMean()), 1e-12);
    // The directions age's terms explain have no variance left in the training span: one mode fewer per term.
    EXPECT_EQ(conditional->GetNumberOfModes(), f.Model->GetNumberOfModes() - static_cast<int>(degree));
    EXPECT_LT(conditional->GetVariance().sum(), f.Model->GetVariance().sum());
    // Orthonormal modes, statismo's invariant.
    const Eigen::MatrixXd UtU = conditional->GetBasis().transpose() * conditional->GetBasis();
    EXPECT_LT((UtU - Eigen::MatrixXd::Identity(UtU.rows(), UtU.cols())).cwiseAbs().maxCoeff(), 1e-9);
  }
}

// A face that changes faster in old age (and youth) than in middle age: the square of age follows it, the linear
// design cannot; beyond the training range the square continues along its tangent, so the prediction moves on
// linearly instead of curving away.
TEST(FaceCovariateModel, SquaredAgeFollowsAFaceThatChangesFasterInOldAge)
{
  Fixture                    f;
  const CovariateCohort      train = WithQuadraticAgeEffect(DrawCohort(f.Truth, 60, f.Generator, "train"), 4.0);
  const CovariateCohort      test = WithQuadraticAgeEffect(f.Test, 4.0);
  const auto                 model = test::BuildModel(train.Samples);
  std::map<unsigned, double> error;
  for (const unsigned degree : { 1u, 2u })
  {
    auto r = FaceFromSkullReconstructor::New();
    r->SetModel(model);
    r->SetKnownSegments({ "cranium", "mandible" });
    r->SetCovariateModel(FaceCovariateModel::Estimate(*model, train.Covariates, { 0.0, degree }));
    error[degree] = MeanFaceError(r, test, { "age" });
    std::cout << "degree " << degree << ", given age: " << error[degree] << " mm\n";
  }
  EXPECT_LT(error[2], 0.8 * error[1]);

  const auto cm = FaceCovariateModel::Estimate(*model, train.Covariates, { 0.0, 2 });
  const auto at = [&](double a) {
    FaceCovariateValues known;
    known.Set(FaceCovariate::Age, a, "test");
    return cm.ConditionalMean(*model, known);
  };
  const double          high = cm.Maximum[1];
  const Eigen::VectorXd slope = at(high) - at(high - 1.0);
  EXPECT_LT(test::RelativeDifference(at(high + 10.0) - at(high), 10.0 * slope), 0.1)
    << "beyond the training range: the tangent";
}

// What the issue asks of the model: knowing age and BMI (face factors the skull cannot show) predicts new subjects'
// faces much better than the skull alone, each alone helps, knowing sex (shown by the skull) does not hurt, and the
// cross-validated calibration of each covariate set keeps the uncertainty calibrated.
TEST(FaceCovariateModel, KnownCovariatesPredictNewFacesBetterThanTheSkullAlone)
{
  Fixture f;
  auto    calibrator = f.NewCalibrator();
  calibrator->SetCovariateSubsets(AllFaceCovariateSubsets());
  calibrator->Compute();
  const auto calibrations = calibrator->GetCalibrationsFor(f.Model);
  ASSERT_EQ(calibrations.size(), 8u);
  EXPECT_TRUE(calibrations.front().KnownCovariates.empty());

  auto r = FaceFromSkullReconstructor::New();
  r->SetModel(f.Model);
  r->SetKnownSegments({ "cranium", "mandible" });
  r->SetCalibrations(calibrations);
  r->SetCovariateModel(f.Covariates);
  std::map<std::string, double> error;
  for (const auto & subset : AllFaceCovariateSubsets())
  {
    std::string name;
    for (const auto & c : subset)
    {
      name += (name.empty() ? "" : "+") + c;
    }
    error[name] = MeanFaceError(r, f.Test, subset);
    EXPECT_TRUE(r->GetUsedModelCalibration()) << name;
    std::cout << (name.empty() ? "skull only" : name) << ": " << error[name] << " mm\n";
  }
  const double skull = error[""];
  EXPECT_LT(error["sex+age+bmi"], 0.9 * skull);
  EXPECT_LT(error["age"], skull);
  EXPECT_LT(error["bmi"], skull);
  EXPECT_LT(error["age+bmi"], std::min(error["age"], error["bmi"]));
  EXPECT_LT(error["sex"], 1.02 * skull);
  EXPECT_LT(error["sex+age+bmi"], 1.02 * error["age+bmi"]);
  for (const auto & c : calibrations)
  {
    EXPECT_GT(c.FractionWithin2Sd, 0.88) << c;
    EXPECT_LT(c.FractionWithin2Sd, 0.995) << c;
  }
}

// ν chosen by the calibration: the candidate whose cross-validated error given all the covariates is smallest. On
// this cohort the faces depend exactly linearly on the covariates and 40 subjects estimate that well, so exact
// conditioning or nearly so wins, and the model conditioned with the chosen ν predicts new faces given all three at
// least as well as with the default ν. The skull-only calibration does not depend on ν.
TEST(FaceCovariateModel, TheCalibrationChoosesTheNoiseVarianceThatPredictsHeldOutFacesBest)
{
  Fixture f;
  auto    calibrate = [&](bool choose) {
    auto calibrator = f.NewCalibrator();
    calibrator->SetCovariateSubsets({ {}, { "sex", "age", "bmi" } });
    FaceCovariateDesign design;
    design.ChooseNoiseVariance = choose;
    calibrator->SetCovariateDesign(design);
    calibrator->Compute();
    return calibrator;
  };
  const auto fixed = calibrate(false);
  EXPECT_TRUE(fixed->GetNoiseVarianceCandidateErrors().empty());
  EXPECT_EQ(fixed->GetCalibratedCovariateDesign().NoiseVariance, FaceCovariateDesign::DefaultNoiseVariance);

  const auto   chosen = calibrate(true);
  const auto & errors = chosen->GetNoiseVarianceCandidateErrors();
  const auto   candidates = FaceCovariateDesign::NoiseVarianceCandidates();
  ASSERT_EQ(errors.size(), candidates.size());
  const size_t best = static_cast<size_t>(std::min_element(errors.begin(), errors.end()) - errors.begin());
  const double nu = chosen->GetCalibratedCovariateDesign().NoiseVariance;
  EXPECT_EQ(nu, candidates[best]);
  EXPECT_LE(nu, 0.1);
  for (size_t v = 0; v < errors.size(); ++v)
  {
    std::cout << "nu " << candidates[v] << ": cross-validated face error given all three " << errors[v] << " mm\n";
  }
  // The set given all three was calibrated at the chosen ν: its cross-validated error is that candidate's.
  EXPECT_NEAR(chosen->GetCalibrationsFor(f.Model)[1].MeanError, errors[best], 1e-9);
  EXPECT_EQ(chosen->GetCalibrationsFor(f.Model)[0].MeanError, fixed->GetCalibrationsFor(f.Model)[0].MeanError);
  EXPECT_EQ(chosen->GetCalibrationsFor(f.Model)[0].NoiseVariance, fixed->GetCalibrationsFor(f.Model)[0].NoiseVariance);

  auto predictNew = [&](const FacePredictionCalibrator * calibrator) {
    auto r = FaceFromSkullReconstructor::New();
    r->SetModel(f.Model);
    r->SetKnownSegments({ "cranium", "mandible" });
    r->SetCalibrations(calibrator->GetCalibrationsFor(f.Model));
    r->SetCovariateModel(
      FaceCovariateModel::Estimate(*f.Model, f.Train.Covariates, calibrator->GetCalibratedCovariateDesign()));
    return MeanFaceError(r, f.Test, { "sex", "age", "bmi" });
  };
  const double withChosen = predictNew(chosen), withDefault = predictNew(fixed);
  std::cout << "new faces given all three: " << withChosen << " mm with the chosen nu, " << withDefault
            << " mm with the default\n";
  EXPECT_LT(withChosen, withDefault);
}

// Faces drawn from the posterior: their spread along the normals is the predicted σ, and a seed reproduces them.
TEST(FaceCovariateModel, PosteriorSamplesSpreadAsThePredictedStd)
{
  Fixture f;
  auto    r = FaceFromSkullReconstructor::New();
  r->SetModel(f.Model);
  r->SetCovariateModel(f.Covariates);
  r->SetNoiseVarianceSelection(Selection::Fixed);
  r->SetNoiseVariance(1.0);
  const auto meshes = f.Test.Samples->GetSubjectMeshes(0);
  r->SetSegmentInput("cranium", meshes[0]);
  r->SetSegmentInput("mandible", meshes[1]);
  FaceCovariateValues known = f.Test.Covariates[0];
  known.Forget(FaceCovariate::Sex);
  r->SetCovariates(known);
  // 400 draws: the spread of 100 is itself uncertain by ~7 % along the few modes that dominate a vertex.
  r->SetNumberOfSamples(400);
  r->SetSampleSeed(7);
  r->Update();
  ASSERT_EQ(r->GetSamples().size(), 400u);
  const auto &        predicted = r->GetOutput()->GetPointData(FaceFromSkullReconstructor::PredictedStdArrayName);
  const auto &        spread = r->GetOutput()->GetPointData(FaceFromSkullReconstructor::SampleStdArrayName);
  std::vector<double> ratio;
  for (Eigen::Index v = 0; v < predicted.rows(); ++v)
  {
    ratio.push_back(spread(v, 0) / predicted(v, 0));
  }
  std::nth_element(ratio.begin(), ratio.begin() + ratio.size() / 2, ratio.end());
  const double median = ratio[ratio.size() / 2];
  std::cout << "median sample sd / predicted sd: " << median << '\n';
  EXPECT_GT(median, 0.9);
  EXPECT_LT(median, 1.1);

  const TriangleMesh::PointArrayType first = r->GetSamples()[3]->GetPoints();
  r->SetNumberOfSamples(5);
  r->Modified();
  r->Update();
  EXPECT_EQ((r->GetSamples()[3]->GetPoints() - first).cwiseAbs().maxCoeff(), 0.0) << "same seed, same faces";
  r->SetSampleSeed(8);
  r->Update();
  EXPECT_GT((r->GetSamples()[3]->GetPoints() - first).cwiseAbs().maxCoeff(), 0.0);
}

// The prediction, its σ and the drawn faces do not depend on the number of threads (the draws and the products are
// split into pieces of a fixed size, each sample with its own generator).
TEST(FaceCovariateModel, SameFaceAndSamplesAtAnyThreadCount)
{
  Fixture                            f;
  const auto                         meshes = f.Test.Samples->GetSubjectMeshes(0);
  const itk::ThreadIdType            saved = itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads();
  std::vector<TriangleMesh::Pointer> faces, thirdSamples;
  for (const itk::ThreadIdType threads : { 1u, 3u })
  {
    itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(threads);
    auto r = FaceFromSkullReconstructor::New();
    r->SetModel(f.Model);
    r->SetCovariateModel(f.Covariates);
    r->SetSegmentInput("cranium", meshes[0]);
    r->SetSegmentInput("mandible", meshes[1]);
    r->SetCovariates(f.Test.Covariates[0]);
    r->SetNumberOfSamples(20);
    r->Update();
    faces.push_back(r->GetOutput());
    thirdSamples.push_back(r->GetSamples()[2]);
  }
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(saved);
  EXPECT_EQ((faces[0]->GetPoints() - faces[1]->GetPoints()).cwiseAbs().maxCoeff(), 0.0);
  for (const char * name :
       { FaceFromSkullReconstructor::PredictedStdArrayName, FaceFromSkullReconstructor::SampleStdArrayName })
  {
    EXPECT_EQ((faces[0]->GetPointData(name) - faces[1]->GetPointData(name)).cwiseAbs().maxCoeff(), 0.0) << name;
  }
  EXPECT_EQ((thirdSamples[0]->GetPoints() - thirdSamples[1]->GetPoints()).cwiseAbs().maxCoeff(), 0.0);
}

// The reconstructor keeps the model's basis and applies the conditional modes as a rotation of it; the prediction, its
// σ, the drawn faces and the σ² and PLS size chosen by cross-validation are those of the conditional model as a
// ShapeModel (Condition) given to a reconstructor without covariates. The skull warp is off: its geometry is the
// model's mean, which the conditional ShapeModel does not carry.
TEST(FaceCovariateModel, PredictingGivenCovariatesIsPredictingWithTheConditionalModel)
{
  Fixture             f;
  const auto          meshes = f.Test.Samples->GetSubjectMeshes(1);
  FaceCovariateValues known = f.Test.Covariates[1];
  known.Forget(FaceCovariate::BodyMassIndex);
  const auto conditional = f.Covariates.Condition(*f.Model, known);
  using Method = FaceFromSkullReconstructor::MethodType;
  for (const auto [method, selection] : { std::pair{ Method::Posterior, Selection::Fixed },
                                          std::pair{ Method::Posterior, Selection::LeaveOneOut },
                                          std::pair{ Method::PartialLeastSquares, Selection::Fixed } })
  {
    std::vector<FaceFromSkullReconstructor::Pointer> r;
    for (const bool rotated : { true, false })
    {
      auto p = FaceFromSkullReconstructor::New();
      p->SetModel(rotated ? f.Model.GetPointer() : conditional.GetPointer());
      p->SetCovariateModel(f.Covariates);
      p->SetCovariates(rotated ? known : FaceCovariateValues());
      p->SetMethod(method);
      p->SetNoiseVarianceSelection(selection);
      p->SetNoiseVariance(0.5);
      p->SetSkullWarp(false);
      p->SetNumberOfSamples(method == Method::Posterior ? 10 : 0);
      p->SetSegmentInput("cranium", meshes[0]);
      p->SetSegmentInput("mandible", meshes[1]);
      p->Update();
      r.push_back(p);
    }
    const std::string what =
      FacePredictionMethodName(method) + std::string(selection == Selection::Fixed ? "" : " LOO");
    EXPECT_LT(test::RelativeDifference(r[0]->GetOutput()->GetPoints(), r[1]->GetOutput()->GetPoints()), 1e-9) << what;
    EXPECT_NEAR(r[0]->GetSelectedNoiseVariance(), r[1]->GetSelectedNoiseVariance(), 1e-12) << what;
    EXPECT_EQ(r[0]->GetSelectedNumberOfPLSComponents(), r[1]->GetSelectedNumberOfPLSComponents()) << what;
    EXPECT_NEAR(r[0]->GetMahalanobisDistance(), r[1]->GetMahalanobisDistance(), 1e-9) << what;
    if (method == Method::Posterior)
    {
      const char * name = FaceFromSkullReconstructor::PredictedStdArrayName;
      EXPECT_LT(test::RelativeDifference(r[0]->GetOutput()->GetPointData(name), r[1]->GetOutput()->GetPointData(name)),
                1e-9)
        << what;
      ASSERT_EQ(r[0]->GetSamples().size(), 10u);
      EXPECT_LT(test::RelativeDifference(r[0]->GetSamples()[9]->GetPoints(), r[1]->GetSamples()[9]->GetPoints()), 1e-9)
        << what;
    }
  }
}

TEST(FaceCovariateModel, IsStoredInTheModelFile)
{
  Fixture           f;
  const std::string file = (std::filesystem::temp_directory_path() / "cf_covariates.h5").string();
  FacePredictionCalibrationHDF5IO::Contents contents;
  const auto quadratic = FaceCovariateModel::Estimate(*f.Model, f.Train.Covariates, { 0.25, 2 });
  contents.Covariates = quadratic;
  FacePredictionCalibrationHDF5IO::Write(f.Model, contents, file);
  FacePredictionCalibrationHDF5IO::Contents read;
  auto                                      model = FacePredictionCalibrationHDF5IO::Read(file, read);
  std::filesystem::remove(file);
  ASSERT_TRUE(read.Covariates);
  EXPECT_EQ(read.Covariates->Names, quadratic.Names);
  EXPECT_EQ(read.Covariates->NoiseVariance, 0.25);
  EXPECT_LT(test::RelativeDifference(read.Covariates->ShapeCovariance, quadratic.ShapeCovariance), 1e-12);
  EXPECT_LT(test::RelativeDifference(read.Covariates->Covariance, quadratic.Covariance), 1e-12);
  EXPECT_EQ(read.Covariates->Mean, quadratic.Mean);
  ASSERT_EQ(read.Covariates->Terms.size(), quadratic.Terms.size());
  for (size_t j = 0; j < quadratic.Terms.size(); ++j)
  {
    EXPECT_EQ(read.Covariates->Terms[j].Covariate, quadratic.Terms[j].Covariate);
    EXPECT_EQ(read.Covariates->Terms[j].Power, quadratic.Terms[j].Power);
    EXPECT_EQ(read.Covariates->Terms[j].Mean, quadratic.Terms[j].Mean);
    EXPECT_EQ(read.Covariates->Terms[j].Scale, quadratic.Terms[j].Scale);
  }
  EXPECT_EQ(read.Covariates->GetDegree(), 2u);
  EXPECT_EQ(read.Covariates->Terms.size(), 5u);
  EXPECT_TRUE(read.Calibrations.empty());
}

// A model file written before the terms were stored (no terms, no numberOfTerms) reads as the linear design.
TEST(FaceCovariateModel, FileWithoutTermsReadsAsLinear)
{
  Fixture           f;
  const std::string file = (std::filesystem::temp_directory_path() / "cf_covariates_linear.h5").string();
  FacePredictionCalibrationHDF5IO::Contents contents;
  contents.Covariates = FaceCovariateModel::Estimate(*f.Model, f.Train.Covariates, { 0.3, 1 });
  FacePredictionCalibrationHDF5IO::Write(f.Model, contents, file);
  const hid_t h5 = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(h5, 0);
  EXPECT_GE(H5Ldelete(h5, "/cranioface/covariates/terms", H5P_DEFAULT), 0);
  EXPECT_GE(H5Ldelete(h5, "/cranioface/covariates/numberOfTerms", H5P_DEFAULT), 0);
  H5Fclose(h5);
  FacePredictionCalibrationHDF5IO::Contents read;
  FacePredictionCalibrationHDF5IO::Read(file, read);
  std::filesystem::remove(file);
  ASSERT_TRUE(read.Covariates);
  EXPECT_EQ(read.Covariates->GetDegree(), 1u);
  ASSERT_EQ(read.Covariates->Terms.size(), 3u);
  for (Eigen::Index j = 0; j < 3; ++j)
  {
    EXPECT_EQ(read.Covariates->Terms[static_cast<size_t>(j)].Covariate, j);
    EXPECT_EQ(read.Covariates->Terms[static_cast<size_t>(j)].Power, 1u);
  }
  EXPECT_LT(test::RelativeDifference(read.Covariates->ShapeCovariance, contents.Covariates->ShapeCovariance), 1e-12);
}

TEST(FaceCovariateModel, ModelWithoutCovariatesRefusesThemInOneLine)
{
  Fixture f;
  auto    r = FaceFromSkullReconstructor::New();
  r->SetModel(f.Model);
  FaceCovariateValues known;
  known.Set(FaceCovariate::BodyMassIndex, 30.0, "test");
  r->SetCovariates(known);
  const auto meshes = f.Test.Samples->GetSubjectMeshes(0);
  r->SetSegmentInput("cranium", meshes[0]);
  r->SetSegmentInput("mandible", meshes[1]);
  try
  {
    r->Update();
    FAIL() << "covariates accepted by a model without them";
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string message = e.GetDescription();
    EXPECT_NE(message.find("the model has no covariates"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
  // A covariate the model lacks: left out when too few subjects have it.
  std::vector<FaceCovariateValues> partial = f.Train.Covariates;
  for (size_t i = 3; i < partial.size(); ++i)
  {
    partial[i].Forget(FaceCovariate::BodyMassIndex);
  }
  for (size_t i = FaceCovariateModel::MinimumNumberOfSubjectsForSquare - 1; i < partial.size(); ++i)
  {
    partial[i].Forget(FaceCovariate::Age);
  }
  const auto cm = FaceCovariateModel::Estimate(*f.Model, partial, { 0.3, 2 });
  EXPECT_FALSE(cm.Has("bmi"));
  EXPECT_TRUE(cm.Has("age"));
  EXPECT_EQ(cm.Terms.size(), 2u) << "too few subjects with an age for its square";
  EXPECT_NE(cm.GetNote().find("bmi left out (3 subject(s) with a value"), std::string::npos) << cm.GetNote();
  EXPECT_NE(cm.GetNote().find("age² left out (19 subject(s) with a value, at least 20 needed for a square): linear in "
                              "age"),
            std::string::npos)
    << cm.GetNote();
  EXPECT_THROW(cm.RequireCovariates(known), itk::ExceptionObject);
}

namespace
{
std::string
WriteText(const std::string & name, const std::string & text)
{
  const std::string file = (std::filesystem::temp_directory_path() / name).string();
  std::ofstream(file, std::ios::binary) << text;
  return file;
}

std::string
TableError(const std::string & text)
{
  const std::string file = WriteText("cf_covariates_bad.csv", text);
  try
  {
    ReadFaceCovariateTable(file);
  }
  catch (const itk::ExceptionObject & e)
  {
    std::filesystem::remove(file);
    const std::string message = e.GetDescription();
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_NE(message.find(file), std::string::npos) << message;
    return message;
  }
  std::filesystem::remove(file);
  return "";
}
} // namespace

TEST(FaceCovariateTable, ReadsSpreadsheetExportsWithMissingValues)
{
  const std::string file = WriteText("cf_covariates.csv",
                                     "\xEF\xBB\xBFSubject,Sex,Age,BMI,notes\r\n"
                                     "s1,M,34.5,22.1,\"quoted, with comma\"\r\n"
                                     "s2,female,,NA,\r\n"
                                     "\r\n"
                                     "\"s 3\",,61,31,x\r\n");
  const auto        table = ReadFaceCovariateTable(file);
  std::filesystem::remove(file);
  ASSERT_EQ(table.size(), 3u);
  EXPECT_EQ(table.at("s1").Get(FaceCovariate::Sex), 1.0);
  EXPECT_EQ(table.at("s1").Get(FaceCovariate::Age), 34.5);
  EXPECT_EQ(table.at("s1").Get(FaceCovariate::BodyMassIndex), 22.1);
  EXPECT_EQ(table.at("s2").Get(FaceCovariate::Sex), -1.0);
  EXPECT_EQ(table.at("s2").KnownNames(), (std::vector<std::string>{ "sex" }));
  EXPECT_EQ(table.at("s 3").KnownNames(), (std::vector<std::string>{ "age", "bmi" }));
}

TEST(FaceCovariateTable, RefusesWhatIsNotACovariateInOneLine)
{
  EXPECT_NE(TableError("subject,sex\ns1,x\n").find("sex \"x\" is not one of"), std::string::npos);
  EXPECT_NE(TableError("subject,age\ns1,forty\n").find("age \"forty\" is not a number"), std::string::npos);
  EXPECT_NE(TableError("subject,age\ns1,200\n").find("age 200 is not a plausible value"), std::string::npos);
  EXPECT_NE(TableError("subject,bmi\ns1,3\n").find("bmi 3 is not a plausible value"), std::string::npos);
  EXPECT_NE(TableError("subject,age\ns1,30\ns1,31\n").find("has a second row"), std::string::npos);
  EXPECT_NE(TableError("name,age\ns1,30\n").find("no column \"subject\""), std::string::npos);
  EXPECT_NE(TableError("subject,height\ns1,170\n").find("none of the columns sex, age, bmi"), std::string::npos);
  EXPECT_NE(TableError("subject,age\ns1,30,4\n").find("line 2: 3 cells for 2 columns"), std::string::npos);
  EXPECT_NE(TableError("subject,age\n\"s1,30\n").find("a quote that does not end"), std::string::npos);
  EXPECT_NE(TableError("").find("empty table"), std::string::npos);
}
