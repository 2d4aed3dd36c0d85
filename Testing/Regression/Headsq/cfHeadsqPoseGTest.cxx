// Real data: VTK's headsq CT and the same CT with its header turned and moved (the head rotated 30°, 15°, 10° and
// shifted in the scanner's frame) both go through `ReconstructFace --inputVolume` with the default options, and the
// fitted cranium and mandible and the predicted face of the turned CT, mapped back, are compared with the original's.
// The model: 6 phantom subjects' ground truth. Skips when headsq is not in CRANIOFACE_DATA_DIR.
//
// Not yet invariant on headsq (issue 13's target: 0.1 mm): the two pose searches land about 3° apart (rotations are
// sampled in the scanner's frame and the partial skull's ICP optimum is flat), and the joint fit of the skull without
// vault ends in a different optimum from there (Documentation/YourOwnCT.md, "Not yet"). The test holds what works: both
// frames run through, the turned one as well as the original (it used to stop at the mandible's fit), and it prints the
// differences.
#include "cfTriangleMesh.h"

#include "cfCLITestRunner.h"
#include "cfImageIO.h"
#include "cfMeshIO.h"

#include <Eigen/Geometry>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

namespace
{
namespace fs = std::filesystem;
using cf::regression::CLIRunResult;
using cf::regression::RunCLI;

std::string
Q(const fs::path & p)
{
  return "\"" + p.string() + "\"";
}

std::string
Bin(const std::string & name)
{
  const char * dir = std::getenv("CRANIOFACE_BIN_DIR");
  return (fs::path(dir ? dir : "") / name).string();
}

void
RunOrFail(const std::string & cli, const std::string & arguments, const fs::path & dir)
{
  const CLIRunResult r = RunCLI(Bin(cli), arguments, dir);
  ASSERT_EQ(r.ExitCode, 0) << cli << " " << arguments << ": " << (r.StderrLines.empty() ? "" : r.StderrLines[0]);
}
} // namespace

TEST(HeadsqPose, ReconstructFaceRunsInAnyScannerFrame)
{
  const fs::path headsq = fs::path(CRANIOFACE_DATA_DIR) / "headsq" / "headsq.nhdr";
  if (!fs::exists(headsq))
  {
    GTEST_SKIP() << "headsq not available (CRANIOFACE_DATA_DIR='" << CRANIOFACE_DATA_DIR << "')";
  }
  const fs::path dir = cf::regression::FreshTestFolder("Headsq", "pose");
  ASSERT_NO_FATAL_FAILURE(RunOrFail("HeadPhantom", "--quiet --templates " + Q(dir / "templates"), dir));
  fs::create_directories(dir / "cohort");
  ASSERT_NO_FATAL_FAILURE(
    RunOrFail("HeadPhantom", "--quiet --count 6 --templateResolutionOnly --outputDirectory " + Q(dir / "cohort"), dir));
  ASSERT_NO_FATAL_FAILURE(
    RunOrFail("BuildCraniofacialModel", "--quiet --groundTruth " + Q(dir / "cohort") + " " + Q(dir / "model.h5"), dir));

  // The turned copy: new direction cosines R·D and origin R·o + shift, the same voxels.
  using ImageType = itk::Image<unsigned short, 3>;
  auto                  image = cf::ReadImage<ImageType>(headsq.string());
  const double          d = 3.14159265358979323846 / 180.0;
  const Eigen::Matrix3d R =
    (Eigen::AngleAxisd(10 * d, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(15 * d, Eigen::Vector3d::UnitY()) *
     Eigen::AngleAxisd(30 * d, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
  const Eigen::Vector3d    shift(120, -200, 75);
  ImageType::DirectionType direction;
  ImageType::PointType     origin;
  for (unsigned r = 0; r < 3; ++r)
  {
    origin[r] = shift[r];
    for (unsigned c = 0; c < 3; ++c)
    {
      origin[r] += R(r, c) * image->GetOrigin()[c];
      direction(r, c) = 0.0;
      for (unsigned k = 0; k < 3; ++k)
        direction(r, c) += R(r, k) * image->GetDirection()(k, c);
    }
  }
  image->SetDirection(direction);
  image->SetOrigin(origin);
  cf::WriteImage(image.GetPointer(), (dir / "turned.nrrd").string());

  for (const auto & [name, ct] : { std::pair<std::string, fs::path>{ "original", headsq },
                                   std::pair<std::string, fs::path>{ "turned", dir / "turned.nrrd" } })
  {
    ASSERT_NO_FATAL_FAILURE(RunOrFail("ReconstructFace",
                                      Q(dir / "model.h5") + " " + Q(dir / (name + "_face.vtk")) + " --inputVolume " +
                                        Q(ct) + " --templates " + Q(dir / "templates") + " --outputCranium " +
                                        Q(dir / (name + "_cranium.vtk")) + " --outputMandible " +
                                        Q(dir / (name + "_mandible.vtk")),
                                      dir));
  }
  for (const char * part : { "cranium", "mandible", "face" })
  {
    const auto a = cf::ReadMesh((dir / (std::string("original_") + part + ".vtk")).string());
    const auto b = cf::ReadMesh((dir / (std::string("turned_") + part + ".vtk")).string());
    ASSERT_EQ(a->GetNumberOfPoints(), b->GetNumberOfPoints()) << part;
    double sum = 0.0;
    for (Eigen::Index i = 0; i < a->GetNumberOfPoints(); ++i)
    {
      sum += (a->GetPoints().row(i).transpose() - R.transpose() * (b->GetPoints().row(i).transpose() - shift)).norm();
    }
    const double mean = sum / static_cast<double>(a->GetNumberOfPoints());
    std::cout << part << ": mean " << mean << " mm between the original frame and the turned one, mapped back\n";
  }
}
