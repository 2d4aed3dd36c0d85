// Runs the TemplateMeshRegistration CLI as a user would: a real fit of a small template onto a subject made by a
// known deformation (accuracy, correspondence, the transform file and the displacement field's convention), and bad
// input (each must give one line on stderr, a non-zero exit code and no output file).
#include "cfRegistrationTestData.h"

#include "cfMeshIO.h"
#include "cfOctreeTrilinearTransform.h"

#include "itkImageFileReader.h"
#include "itkTransformFileReader.h"
#include "itkVectorLinearInterpolateImageFunction.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "../Common/cfCLITestRunner.h"

namespace fs = std::filesystem;

namespace
{
using RunResult = cf::regression::CLIRunResult;

fs::path
WorkDir(const std::string & name)
{
  return cf::regression::FreshTestFolder("TemplateMeshRegistration", name);
}

/** The test inputs, written once per test process into a folder of the test's own (ctest -j runs each test in
 * its own process, in parallel). */
const fs::path &
Data()
{
  static const fs::path dir = [] {
    const fs::path d = WorkDir(std::string("data-") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    cf::regtest::WriteRegistrationTestData(d);
    return d;
  }();
  return dir;
}

std::string
Q(const fs::path & p)
{
  return "\"" + p.string() + "\"";
}

RunResult
RunCLI(const std::string & arguments, const fs::path & dir)
{
  return cf::regression::RunCLI(CRANIOFACE_REGISTRATION_CLI, arguments, dir);
}

void
ExpectCleanFailure(const RunResult & r, const fs::path & dir, const std::vector<std::string> & mentions)
{
  EXPECT_NE(r.ExitCode, 0);
  ASSERT_EQ(r.StderrLines.size(), 1u) << "expected one line on stderr";
  for (const auto & m : mentions)
  {
    EXPECT_NE(r.StderrLines[0].find(m), std::string::npos) << "'" << m << "' not in: " << r.StderrLines[0];
  }
  for (const char * o : { "fitted.vtp", "fit.h5", "field.nrrd", "ret.txt" })
  {
    EXPECT_FALSE(fs::exists(dir / o)) << o << " must not be written";
  }
  // Nor a temporary left behind.
  for (const auto & entry : fs::directory_iterator(dir))
  {
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
  }
}

const std::string Outputs = " --fittedMesh fitted.vtp --outputTransform fit.h5 --displacementField field.nrrd";
} // namespace

// The full run: landmarks (template .mrk.json in LPS, subject .fcsv in RAS), every output.
TEST(TemplateMeshRegistrationCLI, FitsADeformedTemplateWithLandmarks)
{
  const auto & data = Data();
  const auto   dir = WorkDir("landmarks");
  const auto   r =
    RunCLI(Q(data / "template.vtk") + " " + Q(data / "subject.vtp") + " --templateLandmarks " +
             Q(data / "template.mrk.json") + " --subjectLandmarks " + Q(data / "subject.fcsv") + " --fittedMesh " +
             Q(dir / "fitted.vtp") + " --outputTransform " + Q(dir / "fit.h5") + " --displacementField " +
             Q(dir / "field.nrrd") + " --returnparameterfile " + Q(dir / "ret.txt"),
           dir);
  ASSERT_EQ(r.ExitCode, 0) << (r.StderrLines.empty() ? "" : r.StderrLines[0]);
  EXPECT_TRUE(r.StderrLines.empty()) << r.StderrLines[0];
  EXPECT_NE(r.Stdout.find("<filter-end><filter-name>Template fitting</filter-name>"), std::string::npos);

  // Return parameters: the fit reaches the subject in both directions.
  auto       ret = cf::regression::ReadNumericReturnParameters(dir / "ret.txt");
  const auto templ = cf::regtest::MakeTemplate();
  std::cout << "mean " << ret["meanDistance"] << " p95 " << ret["p95Distance"] << " p99 " << ret["p99Distance"]
            << " max " << ret["maxDistance"] << "; reverse mean " << ret["reverseMeanDistance"] << " max "
            << ret["reverseMaxDistance"] << "; valid " << ret["validVertexCount"] << "; iterations "
            << ret["iterations"] << "; landmarks " << ret["matchedLandmarks"] << " rms " << ret["landmarkRMS"] << "\n";
  EXPECT_LT(ret["meanDistance"], 0.1);
  EXPECT_LT(ret["p99Distance"], 0.5);
  EXPECT_LT(ret["maxDistance"], 1.0);
  EXPECT_LT(ret["reverseMeanDistance"], 0.15);
  EXPECT_LT(ret["reverseMaxDistance"], 1.5);
  EXPECT_LE(ret["p95Distance"], ret["p99Distance"]);
  EXPECT_LE(ret["p99Distance"], ret["maxDistance"]);
  EXPECT_EQ(ret["validVertexCount"], static_cast<double>(templ->GetNumberOfPoints())); // closed subject: all valid
  EXPECT_GT(ret["iterations"], 0.0);
  EXPECT_EQ(ret["matchedLandmarks"], 6.0);
  EXPECT_LT(ret["landmarkRMS"], 1.0); // the .fcsv is RAS: a wrong conversion would put them ~100 mm off
  EXPECT_GT(ret["minimumJacobianDeterminant"], 0.0);

  // The fitted mesh: the template's triangles, the arrays, and correspondence (not only surface distance).
  const auto fitted = cf::ReadMesh((dir / "fitted.vtp").string());
  ASSERT_EQ(fitted->GetNumberOfPoints(), templ->GetNumberOfPoints());
  EXPECT_TRUE(fitted->GetTriangles() == templ->GetTriangles());
  ASSERT_TRUE(fitted->HasPointData("Distance"));
  ASSERT_TRUE(fitted->HasPointData("Valid"));
  EXPECT_LT(fitted->GetPointData("Distance").maxCoeff(), 1.0);
  EXPECT_EQ(fitted->GetPointData("Valid").minCoeff(), 1.0);
  const auto & X = templ->GetPoints();
  const auto & Y = fitted->GetPoints();
  double       correspondence = 0, before = 0;
  for (Eigen::Index i = 0; i < X.rows(); ++i)
  {
    correspondence += (Y.row(i) - cf::regtest::Phi(X.row(i))).norm();
    before += (X.row(i) - cf::regtest::Phi(X.row(i))).norm();
  }
  correspondence /= static_cast<double>(X.rows());
  before /= static_cast<double>(X.rows());
  std::cout << "mean correspondence error " << correspondence << " mm (" << before << " mm before the fit)\n";
  // The surface terms do not see sliding along the surface: only the 6 landmarks and the regulariser hold it, so
  // the correspondence error is well above the surface distance (measured 1.07 mm against 0.05 mm).
  EXPECT_LT(correspondence, 1.5);
  EXPECT_LT(correspondence, 0.2 * before);

  // The transform file reads back (factory registration) and maps the template onto the fitted mesh.
  cf::OctreeTrilinearTransform::RegisterWithTransformFactory();
  auto reader = itk::TransformFileReaderTemplate<double>::New();
  reader->SetFileName((dir / "fit.h5").string());
  reader->Update();
  ASSERT_EQ(reader->GetTransformList()->size(), 1u);
  auto * transform = dynamic_cast<cf::OctreeTrilinearTransform *>(reader->GetTransformList()->front().GetPointer());
  ASSERT_NE(transform, nullptr) << reader->GetTransformList()->front()->GetNameOfClass();
  double roundTrip = 0;
  for (Eigen::Index i = 0; i < X.rows(); ++i)
  {
    cf::OctreeTrilinearTransform::InputPointType x;
    for (unsigned a = 0; a < 3; ++a)
      x[a] = X(i, a);
    const auto y = transform->TransformPoint(x);
    for (unsigned a = 0; a < 3; ++a)
      roundTrip = std::max(roundTrip, std::abs(y[a] - Y(i, a)));
  }
  EXPECT_LT(roundTrip, 1e-6);

  // The displacement field, ITK's resampling convention (what Slicer expects of a grid transform): at a subject-space
  // point p it holds u with p + u = the template point that maps to p. At the fitted vertices: p + u(p) ≈ x.
  using FieldType = cf::OctreeTrilinearTransform::DisplacementFieldType;
  auto fieldReader = itk::ImageFileReader<FieldType>::New();
  fieldReader->SetFileName((dir / "field.nrrd").string());
  fieldReader->Update();
  auto interpolator = itk::VectorLinearInterpolateImageFunction<FieldType, double>::New();
  interpolator->SetInputImage(fieldReader->GetOutput());
  double worst = 0, mean = 0;
  for (Eigen::Index i = 0; i < Y.rows(); ++i)
  {
    FieldType::PointType p;
    for (unsigned a = 0; a < 3; ++a)
      p[a] = Y(i, a);
    ASSERT_TRUE(interpolator->IsInsideBuffer(p));
    const auto   u = interpolator->Evaluate(p);
    const double e =
      std::sqrt((p[0] + u[0] - X(i, 0)) * (p[0] + u[0] - X(i, 0)) + (p[1] + u[1] - X(i, 1)) * (p[1] + u[1] - X(i, 1)) +
                (p[2] + u[2] - X(i, 2)) * (p[2] + u[2] - X(i, 2)));
    worst = std::max(worst, e);
    mean += e / static_cast<double>(Y.rows());
  }
  std::cout << "displacement field at the fitted vertices: p + u(p) vs template vertex, mean " << mean << " max "
            << worst << " mm\n";
  EXPECT_LT(mean, 0.05); // trilinear interpolation of a smooth field on a 2 mm grid
  EXPECT_LT(worst, 0.3);
}

// Without landmarks, other formats (.tfm transform, .nii.gz field, .vtk mesh) and the one-sided cost.
TEST(TemplateMeshRegistrationCLI, FitsWithoutLandmarksInOtherFormats)
{
  const auto & data = Data();
  const auto   dir = WorkDir("plain");
  for (const std::string matching : { "symmetric", "one-sided" })
  {
    const auto r = RunCLI(Q(data / "template.vtk") + " " + Q(data / "subject.vtp") + " --matching " + matching +
                            " --fittedMesh " + Q(dir / ("fitted-" + matching + ".vtk")) + " --outputTransform " +
                            Q(dir / "fit.tfm") + " --displacementField " + Q(dir / "field.nii.gz") +
                            " --displacementFieldSpacing 4 --returnparameterfile " + Q(dir / "ret.txt"),
                          dir);
    ASSERT_EQ(r.ExitCode, 0) << (r.StderrLines.empty() ? "" : r.StderrLines[0]);
    auto ret = cf::regression::ReadNumericReturnParameters(dir / "ret.txt");
    std::cout << matching << ": mean " << ret["meanDistance"] << " max " << ret["maxDistance"] << "; reverse mean "
              << ret["reverseMeanDistance"] << "\n";
    EXPECT_LT(ret["meanDistance"], 0.15) << matching;
    EXPECT_LT(ret["reverseMeanDistance"], 0.3) << matching;
    EXPECT_EQ(ret["matchedLandmarks"], 0.0);
    const auto fitted = cf::ReadMesh((dir / ("fitted-" + matching + ".vtk")).string());
    EXPECT_TRUE(fitted->HasPointData("Valid"));
    EXPECT_TRUE(fs::exists(dir / "fit.tfm"));
    EXPECT_TRUE(fs::exists(dir / "field.nii.gz"));
  }
}

TEST(TemplateMeshRegistrationCLI, EmptyTemplateFailsCleanly)
{
  const auto dir = WorkDir("empty");
  const auto r = RunCLI(Q(Data() / "empty.vtk") + " " + Q(Data() / "subject.vtp") + " --fittedMesh " +
                          Q(dir / "fitted.vtp") + " --returnparameterfile " + Q(dir / "ret.txt"),
                        dir);
  ExpectCleanFailure(r, dir, { "empty.vtk" });
}

TEST(TemplateMeshRegistrationCLI, NonTriangleTemplateFailsCleanly)
{
  const auto dir = WorkDir("quads");
  const auto r = RunCLI(Q(Data() / "quads.vtk") + " " + Q(Data() / "subject.vtp") + " --fittedMesh " +
                          Q(dir / "fitted.vtp") + " --outputTransform " + Q(dir / "fit.h5"),
                        dir);
  ExpectCleanFailure(r, dir, { "quads.vtk", "6 cells are not triangles" });
}

TEST(TemplateMeshRegistrationCLI, NaNCoordinateFailsCleanly)
{
  const auto dir = WorkDir("nan");
  const auto r = RunCLI(Q(Data() / "template.vtk") + " " + Q(Data() / "nan.vtk") + " --fittedMesh " +
                          Q(dir / "fitted.vtp") + " --displacementField " + Q(dir / "field.nrrd"),
                        dir);
  ExpectCleanFailure(r, dir, { "nan.vtk", "non-finite" });
}

// The crashes fuzzing found (issue 16), as the same mutations of the test subject: one line, no output.
TEST(TemplateMeshRegistrationCLI, DamagedSubjectFilesFailCleanly)
{
  const auto dir = WorkDir("damaged");
  auto       subject = cf::ReadMesh((Data() / "subject.vtp").string());
  const auto slurp = [](const fs::path & path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  cf::WriteMesh(subject, (dir / "ascii.ply").string(), false);
  cf::WriteMesh(subject, (dir / "ascii.vtp").string(), false);
  std::string ply = slurp(dir / "ascii.ply");
  ply[ply.find('\n', ply.find("end_header")) + 3] = '\0'; // a NUL in the first vertex row
  std::string       vtp = slurp(dir / "ascii.vtp");
  const std::string points = "NumberOfPoints=\"" + std::to_string(subject->GetNumberOfPoints()) + "\"";
  const std::pair<std::string, std::string> cases[] = {
    { "nul.ply", ply },
    { "negative-points.vtp", std::string(vtp).replace(vtp.find(points), points.size(), "NumberOfPoints=\"-1\"") },
    { "huge-components.vtp",
      std::string(vtp).replace(vtp.find("NumberOfComponents=\"3\""), 22, "NumberOfComponents=\"4294967295\"") },
  };
  fs::remove(dir / "ascii.ply");
  fs::remove(dir / "ascii.vtp");
  for (const auto & c : cases)
  {
    SCOPED_TRACE(c.first);
    std::ofstream(dir / c.first, std::ios::binary) << c.second;
    const auto r =
      RunCLI(Q(Data() / "template.vtk") + " " + Q(dir / c.first) + " --fittedMesh " + Q(dir / "out.vtk"), dir);
    ExpectCleanFailure(r, dir, { c.first });
    EXPECT_FALSE(fs::exists(dir / "out.vtk"));
  }
}

TEST(TemplateMeshRegistrationCLI, UnmatchedLandmarkLabelsFailCleanly)
{
  const auto dir = WorkDir("labels");
  auto       r = RunCLI(Q(Data() / "template.vtk") + " " + Q(Data() / "subject.vtp") + " --templateLandmarks " +
                    Q(Data() / "template.mrk.json") + " --subjectLandmarks " + Q(Data() / "other.mrk.json") +
                    " --fittedMesh " + Q(dir / "fitted.vtp") + " --returnparameterfile " + Q(dir / "ret.txt"),
                  dir);
  ExpectCleanFailure(r, dir, { "other.mrk.json", "no label matches", "template.mrk.json" });
  // Half a pair of files is a mistake too, caught before any work.
  r = RunCLI(Q(Data() / "template.vtk") + " " + Q(Data() / "subject.vtp") + " --templateLandmarks " +
               Q(Data() / "template.mrk.json") + " --fittedMesh " + Q(dir / "fitted.vtp"),
             dir);
  ExpectCleanFailure(r, dir, { "--subjectLandmarks" });
}

TEST(TemplateMeshRegistrationCLI, SubjectWithoutOverlapFailsCleanly)
{
  const auto dir = WorkDir("far");
  const auto r = RunCLI(Q(Data() / "template.vtk") + " " + Q(Data() / "far.vtp") + " --start identity --fittedMesh " +
                          Q(dir / "fitted.vtp") + " --outputTransform " + Q(dir / "fit.h5") +
                          " --returnparameterfile " + Q(dir / "ret.txt"),
                        dir);
  ExpectCleanFailure(r, dir, { "far.vtp", "no overlap with the template", "identity start" });
  // The default start searches for the pose, and --start centroids is the simple remedy: both then fit.
  for (const std::string start : { "", " --start centroids" })
  {
    const auto ok = RunCLI(Q(Data() / "template.vtk") + " " + Q(Data() / "far.vtp") + start + " --fittedMesh " +
                             Q(dir / "fitted.vtp") + " --returnparameterfile " + Q(dir / "ret.txt"),
                           dir);
    ASSERT_EQ(ok.ExitCode, 0) << start << ": " << (ok.StderrLines.empty() ? "" : ok.StderrLines[0]);
    EXPECT_LT(cf::regression::ReadNumericReturnParameters(dir / "ret.txt")["meanDistance"], 0.15) << start;
  }
}

TEST(TemplateMeshRegistrationCLI, BadOptionsFailBeforeAnyWork)
{
  const auto dir = WorkDir("options");
  auto       r = RunCLI(
    Q(Data() / "template.vtk") + " " + Q(Data() / "subject.vtp") + " --outputTransform " + Q(dir / "fit.xyz"), dir);
  ExpectCleanFailure(r, dir, { "fit.xyz", ".h5,.tfm" });
  r = RunCLI(Q(Data() / "template.vtk") + " " + Q(Data() / "subject.vtp"), dir);
  ExpectCleanFailure(r, dir, { "no output requested" });
  r = RunCLI(Q(Data() / "template.vtk") + " " + Q(Data() / "subject.vtp") + " --levels 12 --fittedMesh " +
               Q(dir / "fitted.vtp"),
             dir);
  ExpectCleanFailure(r, dir, { "levels" });
}
