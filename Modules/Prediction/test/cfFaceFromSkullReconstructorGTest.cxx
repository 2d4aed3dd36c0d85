#include "cfFaceFromSkullReconstructor.h"
#include "cfGeneralizedProcrustesFilter.h"

#include "itkCommand.h"

#include <Eigen/Geometry>
#include "cfMeshMeasures.h"
#include "cfPCAShapeModelEstimator.h"
#include "cfFacePredictionTestData.h"
#include "cfShapeModelTestData.h"

#include <gtest/gtest.h>

#include <limits>

using namespace cf;
using Method = FaceFromSkullReconstructor::MethodType;

namespace
{
using test::BuildModel;
using test::MakeSkullFaceModel;
using test::MeanFaceError;
} // namespace

TEST(FaceFromSkullReconstructor, LeastSquaresIsExactOnANoiselessLowRankCohort)
{
  auto            rep = test::MakeCraniofacialRepresenter(8);
  auto            truth = test::MakeGaussianShapeModel(rep, 4, 0.0, 3);
  std::mt19937_64 g(1);
  auto            train = truth.DrawSamples(20, g);
  auto            model = BuildModel(train);
  EXPECT_EQ(model->GetNumberOfModes(), 4);
  auto r = FaceFromSkullReconstructor::New();
  r->SetModel(model);
  r->SetMethod(Method::LeastSquares);
  auto test = truth.DrawSamples(5, g);
  EXPECT_LT(MeanFaceError(r, *test), 1e-6);
}

TEST(FaceFromSkullReconstructor, PosteriorIsNeverWorseThanOverfittingLeastSquares)
{
  auto            rep = test::MakeCraniofacialRepresenter(8);
  auto            truth = MakeSkullFaceModel(rep, 3, 30, 3, 0.2, 17);
  std::mt19937_64 g(2);
  auto            train = truth.DrawSamples(40, g);
  auto            test = truth.DrawSamples(30, g);
  auto            model = BuildModel(train); // all 39 modes: least squares overfits

  auto r = FaceFromSkullReconstructor::New();
  r->SetModel(model);
  r->SetMethod(Method::LeastSquares);
  const double ls = MeanFaceError(r, *test);
  r->SetMethod(Method::Posterior);
  const double post = MeanFaceError(r, *test);
  r->SetMethod(Method::PartialLeastSquares);
  const double pls = MeanFaceError(r, *test);
  // predicting the mean face: the error with no information
  r->SetMethod(Method::Posterior);
  r->SetNoiseVarianceSelection(FaceFromSkullReconstructor::NoiseVarianceSelectionType::Fixed);
  r->SetNoiseVariance(1e12);
  const double meanFace = MeanFaceError(r, *test);
  std::cout << "face error (mm): least squares " << ls << ", posterior " << post << ", PLS " << pls << ", mean face "
            << meanFace << '\n';
  EXPECT_LE(post, ls);
  EXPECT_LT(post, 0.9 * ls); // clearly better where least squares overfits
  EXPECT_LT(post, meanFace);
  EXPECT_LT(pls, 0.9 * meanFace);
}

TEST(FaceFromSkullReconstructor, SkullWarpCarriesAnAffineSkullDeformationOntoTheFace)
{
  // A skull deformed by an affine map the model has never seen: with the coefficients held at zero (σ² huge) the
  // face comes only from the spline, which reproduces affine maps exactly.
  auto            rep = test::MakeCraniofacialRepresenter(8);
  auto            truth = test::MakeGaussianShapeModel(rep, 3, 0.0, 31);
  std::mt19937_64 g(6);
  auto            model = BuildModel(truth.DrawSamples(10, g));
  Eigen::Matrix3d M;
  M << 1.08, 0.05, 0.0, -0.03, 0.94, 0.04, 0.02, 0.0, 1.03;
  const Eigen::Vector3d t(3.0, -2.0, 1.5);
  const auto &          mu = model->GetMean();
  Eigen::VectorXd       x(mu.size());
  for (Eigen::Index i = 0; i < mu.size() / 3; ++i)
  {
    x.segment<3>(3 * i) = M * mu.segment<3>(3 * i) + t;
  }
  auto r = FaceFromSkullReconstructor::New();
  r->SetModel(model);
  r->SetNoiseVarianceSelection(FaceFromSkullReconstructor::NoiseVarianceSelectionType::Fixed);
  r->SetNoiseVariance(1e12);
  const auto f = rep->RequireSegment("face");
  const auto o = rep->GetSegmentPointOffset(f), nf = rep->GetSegmentNumberOfPoints(f);
  auto       faceError = [&](bool warp) {
    r->SetSkullWarp(warp);
    const auto p = r->Predict(x, ShapeRepresenter::ValidityType::Constant(rep->GetNumberOfPoints(), true));
    EXPECT_EQ(p.PredictedStd.size(), nf);
    EXPECT_TRUE(p.PredictedStd.allFinite());
    return (p.Shape.segment(3 * o, 3 * nf) - x.segment(3 * o, 3 * nf)).cwiseAbs().maxCoeff();
  };
  const double withWarp = faceError(true), without = faceError(false);
  std::cout << "affine skull deformation, max face error: with the skull warp " << withWarp << " mm, without "
            << without << " mm\n";
  EXPECT_LT(withWarp, 1e-6);
  EXPECT_GT(without, 3.0);

  // Too few valid skull points for a spline (5): the prediction goes on without it.
  ShapeRepresenter::ValidityType few = ShapeRepresenter::ValidityType::Constant(rep->GetNumberOfPoints(), false);
  few.head(5).setConstant(true);
  r->SetSkullWarp(true);
  const auto p = r->Predict(x, few);
  EXPECT_TRUE(p.Shape.allFinite());
}

TEST(FaceFromSkullReconstructor, SkullWarpHelpsWhenTheFaceFollowsTheSkull)
{
  // Every factor is a smooth (quadratic) displacement field moving skull and face alike, all of the same size, and
  // there are more of them (30) than training subjects (12): the model cannot learn them all, the spline carries
  // what it misses.
  auto            rep = test::MakeCraniofacialRepresenter(8);
  auto            truth = test::MakeGaussianShapeModel(rep, 1, 0.05, 41);
  std::mt19937_64 g(7);
  truth.W.resize(truth.Mean.size(), 30);
  for (Eigen::Index j = 0; j < truth.W.cols(); ++j)
  {
    const int a = static_cast<int>(j % 3), m = static_cast<int>(j / 3); // coordinate, monomial
    for (Eigen::Index i = 0; i < truth.Mean.size() / 3; ++i)
    {
      const Eigen::Vector3d y = truth.Mean.segment<3>(3 * i) / 80.0;
      const double          monomial[] = { 1,           y[0],        y[1],        y[2],        y[0] * y[0],
                                           y[1] * y[1], y[2] * y[2], y[0] * y[1], y[1] * y[2], y[0] * y[2] };
      truth.W.col(j).segment<3>(3 * i).setZero();
      truth.W(3 * i + a, j) = 3.0 * monomial[m];
    }
  }
  auto model = BuildModel(truth.DrawSamples(12, g));
  auto test = truth.DrawSamples(20, g);
  auto r = FaceFromSkullReconstructor::New();
  r->SetModel(model);
  r->SetNoiseVarianceSelection(FaceFromSkullReconstructor::NoiseVarianceSelectionType::Fixed);
  auto best = [&](bool warp) {
    r->SetSkullWarp(warp);
    double e = std::numeric_limits<double>::infinity();
    for (double s2 : { 0.0, 0.01, 0.1, 1.0, 10.0, 100.0, 1e4 })
    {
      r->SetNoiseVariance(s2);
      e = std::min(e, MeanFaceError(r, *test));
    }
    return e;
  };
  const double withWarp = best(true), without = best(false);
  std::cout << "face error at the best sigma2: with the skull warp " << withWarp << " mm, without " << without
            << " mm\n";
  EXPECT_LT(withWarp, 0.5 * without);
}

TEST(FaceFromSkullReconstructor, PredictedStandardDeviationIsCalibrated)
{
  auto            rep = test::MakeCraniofacialRepresenter(8);
  auto            truth = test::MakeGaussianShapeModel(rep, 5, 0.5, 23);
  std::mt19937_64 g(3);
  auto            train = truth.DrawSamples(200, g);
  auto            model = BuildModel(train, 5);
  auto            r = FaceFromSkullReconstructor::New();
  r->SetModel(model);
  auto         test = truth.DrawSamples(50, g);
  const auto   f = rep->RequireSegment("face");
  const auto   o = rep->GetSegmentPointOffset(f), nf = rep->GetSegmentNumberOfPoints(f);
  Eigen::Index within = 0, total = 0;
  for (Eigen::Index j = 0; j < test->GetNumberOfSubjects(); ++j)
  {
    const Eigen::VectorXd x = test->GetData().col(j);
    const auto            p = r->Predict(x, test->GetValidity().col(j));
    ASSERT_EQ(p.PredictedStd.size(), nf);
    const auto normals = ComputeVertexNormals(*rep->VectorToMesh(p.Shape, f));
    for (Eigen::Index v = 0; v < nf; ++v)
    {
      const Eigen::Vector3d e = x.segment<3>(3 * (o + v)) - p.Shape.segment<3>(3 * (o + v));
      within += std::abs(normals.row(v).dot(e.transpose())) <= 2.0 * p.PredictedStd[v] ? 1 : 0;
      ++total;
    }
    EXPECT_FALSE(p.OutsideModel) << "subject " << j << " Mahalanobis " << p.MahalanobisDistance;
  }
  const double fraction = static_cast<double>(within) / static_cast<double>(total);
  std::cout << "fraction within 2 sd: " << fraction << ", selected sigma2 " << r->GetSelectedNoiseVariance()
            << ", calibration " << r->GetUncertaintyScale() << '\n';
  EXPECT_GE(fraction, 0.90);
  EXPECT_LE(fraction, 0.98);
}

TEST(FaceFromSkullReconstructor, PipelineOutputAndBadInput)
{
  auto            rep = test::MakeCraniofacialRepresenter(8);
  auto            truth = test::MakeGaussianShapeModel(rep, 5, 0.3, 5);
  std::mt19937_64 g(4);
  auto            train = truth.DrawSamples(30, g);
  auto            model = BuildModel(train, 5);
  auto            subject = truth.DrawSamples(1, g);
  auto            meshes = subject->GetSubjectMeshes(0);

  auto r = FaceFromSkullReconstructor::New();
  r->SetModel(model);
  // This model was built without Procrustes (its modes include pose), so the skull is used as it is.
  r->SetAlignToModel(false);
  r->SetSegmentInput("cranium", meshes[0]);
  r->SetSegmentInput("mandible", meshes[1]);
  r->Update();
  const TriangleMesh * face = r->GetOutput();
  ASSERT_EQ(face->GetNumberOfPoints(), rep->GetSegmentNumberOfPoints(2));
  EXPECT_TRUE(face->GetTriangles() == rep->GetSegmentMesh(2)->GetTriangles());
  ASSERT_TRUE(face->HasPointData(FaceFromSkullReconstructor::PredictedStdArrayName));
  EXPECT_GT(face->GetPointData(FaceFromSkullReconstructor::PredictedStdArrayName).minCoeff(), 0.0);
  EXPECT_GT(r->GetMeanPredictedStd(), 0.0);
  const double err = (face->GetPoints() - meshes[2]->GetPoints()).rowwise().norm().mean();
  EXPECT_LT(err, 2.0);
  EXPECT_FALSE(r->GetOutsideModel());

  // A skull that is not a skull: the cranium replaced by a small sphere.
  auto sphere = test::MakeSpherePatch(8, 16, 40.0, Eigen::Vector3d(0, 0, 40), -0.3, 1.4);
  r->SetSegmentInput("cranium", sphere);
  r->Update();
  EXPECT_TRUE(r->GetOutsideModel());
  EXPECT_GT(r->GetSkullResidualRMS(), 10.0);
  EXPECT_GT(r->GetMahalanobisDistance(), 3.0);

  // Different vertex count, NaN: clear errors naming the input, no output change.
  auto wrong = test::MakeSpherePatch(5, 5, 80.0, Eigen::Vector3d::Zero(), -0.3, 1.4);
  r->SetSegmentInput("cranium", wrong);
  try
  {
    r->Update();
    FAIL() << "a cranium with another vertex count accepted";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("cranium input"), std::string::npos) << e.GetDescription();
  }
  auto nan = TriangleMesh::New();
  nan->DeepCopy(meshes[0]);
  nan->GetPoints()(0, 0) = std::numeric_limits<double>::quiet_NaN();
  r->SetSegmentInput("cranium", nan);
  EXPECT_THROW(r->Update(), itk::ExceptionObject);
  // An unknown target segment.
  r->SetSegmentInput("cranium", meshes[0]);
  r->SetTargetSegment("ears");
  EXPECT_THROW(r->Update(), itk::ExceptionObject);
}

TEST(FaceFromSkullReconstructor, FaceComesBackInTheSubjectsFrame)
{
  auto            rep = test::MakeCraniofacialRepresenter(8);
  auto            truth = test::MakeGaussianShapeModel(rep, 5, 0.3, 5);
  std::mt19937_64 g(9);
  auto            model = BuildModel(truth.DrawSamples(30, g), 5);
  auto            subject = truth.DrawSamples(1, g);
  auto            meshes = subject->GetSubjectMeshes(0);
  auto            r = FaceFromSkullReconstructor::New();
  r->SetModel(model);
  r->SetSegmentInput("cranium", meshes[0]);
  r->SetSegmentInput("mandible", meshes[1]);
  r->Update();
  const TriangleMesh::PointArrayType inModelFrame = r->GetOutput()->GetPoints();
  const double                       std0 = r->GetMeanPredictedStd();

  // The same subject scanned elsewhere: rotated, shifted and 10 % larger.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(40, -25, 300);
  std::vector<TriangleMesh::Pointer> moved;
  for (unsigned s = 0; s < 2; ++s)
  {
    auto m = TriangleMesh::New();
    m->DeepCopy(meshes[s]);
    m->GetPoints() = ((1.1 * m->GetPoints() * R.transpose()).rowwise() + t.transpose()).eval();
    moved.push_back(m);
  }
  r->SetSegmentInput("cranium", moved[0]);
  r->SetSegmentInput("mandible", moved[1]);
  r->Update();
  const TriangleMesh::PointArrayType expected = ((1.1 * inModelFrame * R.transpose()).rowwise() + t.transpose()).eval();
  EXPECT_LT((r->GetOutput()->GetPoints() - expected).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR(r->GetMeanPredictedStd(), 1.1 * std0, 1e-9);
  EXPECT_FALSE(r->GetOutsideModel());
}

TEST(ShapeModelPipeline, OnlyOutOfDateStepsRerun)
{
  auto            rep = test::MakeCraniofacialRepresenter(6);
  auto            truth = test::MakeGaussianShapeModel(rep, 4, 0.3, 5);
  std::mt19937_64 g(10);
  auto            samples = truth.DrawSamples(12, g);
  auto            gpa = GeneralizedProcrustesFilter::New();
  gpa->SetInput(samples);
  auto estimator = PCAShapeModelEstimator::New();
  estimator->SetInput(gpa->GetOutput());
  int  gpaRuns = 0, pcaRuns = 0;
  auto countGPA = itk::CStyleCommand::New();
  countGPA->SetClientData(&gpaRuns);
  countGPA->SetCallback([](itk::Object *, const itk::EventObject &, void * n) { ++*static_cast<int *>(n); });
  auto countPCA = itk::CStyleCommand::New();
  countPCA->SetClientData(&pcaRuns);
  countPCA->SetCallback([](itk::Object *, const itk::EventObject &, void * n) { ++*static_cast<int *>(n); });
  gpa->AddObserver(itk::StartEvent(), countGPA);
  estimator->AddObserver(itk::StartEvent(), countPCA);
  estimator->Update();
  EXPECT_EQ(gpaRuns, 1);
  EXPECT_EQ(pcaRuns, 1);
  estimator->Update();
  EXPECT_EQ(pcaRuns, 1); // nothing changed
  estimator->SetModeSelection(PCAShapeModelEstimator::ModeSelectionType::NumberOfModes);
  estimator->SetNumberOfModes(2);
  estimator->Update();
  EXPECT_EQ(gpaRuns, 1); // alignment is not redone
  EXPECT_EQ(pcaRuns, 2);
  EXPECT_EQ(estimator->GetOutput()->GetNumberOfModes(), 2);
  gpa->SetScaling(false);
  estimator->Update();
  EXPECT_EQ(gpaRuns, 2);
  EXPECT_EQ(pcaRuns, 3);
}
