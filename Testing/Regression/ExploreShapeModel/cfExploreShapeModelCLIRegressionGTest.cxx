// ExploreShapeModel on a small skull-face model (the ExploreShapeModelModel fixture): the files it writes checked
// against the model it read, and bad inputs refused in one line with nothing written.
#include "cfCLITestRunner.h"
#include "cfCSVTable.h"
#include "cfMeshIO.h"
#include "cfShapeModelHDF5IO.h"

#include <vtkPolyData.h>
#include <vtkPolyDataReader.h>
#include <vtkSmartPointer.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace
{
namespace fs = std::filesystem;
using cf::regression::RunCLI;

cf::ShapeModel::Pointer
Model()
{
  return cf::ShapeModelHDF5IO::Read(CF_EXPLORE_MODEL);
}

/** The points of a mesh file stacked as a model vector. */
Eigen::VectorXd
Points(const fs::path & file)
{
  auto mesh = cf::ReadMesh(file.string());
  return Eigen::Map<const Eigen::VectorXd>(mesh->GetPoints().data(), 3 * mesh->GetNumberOfPoints());
}

std::vector<std::string>
Listing(const fs::path & dir)
{
  std::vector<std::string> names;
  for (const auto & e : fs::directory_iterator(dir))
  {
    names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}
} // namespace

TEST(ExploreShapeModelCLI, MeanAndModeMeshesAreTheModelsShapes)
{
  const fs::path dir = cf::regression::FreshTestFolder("ExploreShapeModelCLI", "Meshes");
  const auto     r = RunCLI(CF_EXPLORE_CLI,
                        std::string(CF_EXPLORE_MODEL) + " --mean " + (dir / "mean.vtk").string() + " --modeMinus " +
                          (dir / "minus.vtp").string() + " --modePlus " + (dir / "plus.vtk").string() +
                          " --mode 2 --standardDeviations 2 --quiet",
                        dir,
                        true);
  ASSERT_EQ(r.ExitCode, 0) << (r.StderrLines.empty() ? "" : r.StderrLines.front());
  auto                  model = Model();
  const Eigen::VectorXd step = 2.0 * std::sqrt(model->GetVariance()[1]) * model->GetBasis().col(1);
  EXPECT_LT((Points(dir / "mean.vtk") - model->GetMean()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((Points(dir / "minus.vtp") - (model->GetMean() - step)).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((Points(dir / "plus.vtk") - (model->GetMean() + step)).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT(step.cwiseAbs().maxCoeff(), 0.1); // the sides differ from the mean
  auto mean = cf::ReadMesh((dir / "mean.vtk").string());
  ASSERT_TRUE(mean->HasPointData("Segment"));
  EXPECT_EQ(mean->GetPointData("Segment").maxCoeff(), 2.0); // cranium, mandible, face
  EXPECT_NEAR(std::stod(r.Returns.at("modeStandardDeviation")), std::sqrt(model->GetVariance()[1]), 1e-4);
  EXPECT_EQ(r.Returns.at("modelModes"), std::to_string(model->GetNumberOfModes()));

  // --segments face: the face alone.
  const auto f =
    RunCLI(CF_EXPLORE_CLI,
           std::string(CF_EXPLORE_MODEL) + " --segments face --mean " + (dir / "face.vtk").string() + " --quiet",
           dir);
  ASSERT_EQ(f.ExitCode, 0);
  const unsigned s = model->GetRepresenter()->RequireSegment("face");
  EXPECT_EQ(cf::ReadMesh((dir / "face.vtk").string())->GetNumberOfPoints(),
            model->GetRepresenter()->GetSegmentNumberOfPoints(s));
}

TEST(ExploreShapeModelCLI, VarianceTableAndPlotDescribeEveryMode)
{
  const fs::path dir = cf::regression::FreshTestFolder("ExploreShapeModelCLI", "Variance");
  const auto     r =
    RunCLI(CF_EXPLORE_CLI,
           std::string(CF_EXPLORE_MODEL) + " --varianceTable " + (dir / "variance.csv").string() + " --variancePlot " +
             (dir / "variance.svg").string() + " --skullVarianceTable " + (dir / "skull.csv").string() + " --quiet",
           dir);
  ASSERT_EQ(r.ExitCode, 0) << (r.StderrLines.empty() ? "" : r.StderrLines.front());
  auto          model = Model();
  std::ifstream in(dir / "variance.csv");
  std::string   header;
  std::getline(in, header);
  EXPECT_EQ(header, "mode,variance,standard_deviation,explained_fraction,cumulative_fraction");
  double   sum = 0.0, last = 0.0;
  unsigned rows = 0;
  for (std::string line; std::getline(in, line); ++rows)
  {
    std::vector<double> v;
    std::stringstream   ss(line);
    for (std::string cell; std::getline(ss, cell, ',');)
    {
      v.push_back(std::stod(cell));
    }
    ASSERT_EQ(v.size(), 5u);
    EXPECT_EQ(v[0], rows + 1);
    EXPECT_NEAR(v[1], model->GetVariance()[rows], 1e-5 * model->GetVariance()[0]);
    sum += v[3];
    last = v[4];
  }
  EXPECT_EQ(rows, model->GetNumberOfModes());
  EXPECT_NEAR(sum, 1.0, 1e-5);
  EXPECT_NEAR(last, 1.0, 1e-6);
  std::ifstream svg(dir / "variance.svg");
  std::string   first;
  std::getline(svg, first);
  EXPECT_EQ(first.rfind("<svg", 0), 0u);
  EXPECT_TRUE(fs::file_size(dir / "skull.csv") > 0);
}

TEST(ExploreShapeModelCLI, FolderHoldsTheModesInReadingOrderAndTheFacesOfTheSkullModes)
{
  const fs::path dir = cf::regression::FreshTestFolder("ExploreShapeModelCLI", "Folder");
  const auto     r = RunCLI(CF_EXPLORE_CLI,
                        std::string(CF_EXPLORE_MODEL) + " --outputDirectory " + (dir / "modes").string() +
                          " --numberOfModes 2 --quiet",
                        dir);
  ASSERT_EQ(r.ExitCode, 0) << (r.StderrLines.empty() ? "" : r.StderrLines.front());
  const std::vector<std::string> expected{ "mean.vtk",
                                           "mode_01_minus3sd.vtk",
                                           "mode_01_plus3sd.vtk",
                                           "mode_02_minus3sd.vtk",
                                           "mode_02_plus3sd.vtk",
                                           "skull_variance.csv",
                                           "skullmode_01_minus3sd_face.vtk",
                                           "skullmode_01_minus3sd_skull.vtk",
                                           "skullmode_01_plus3sd_face.vtk",
                                           "skullmode_01_plus3sd_skull.vtk",
                                           "skullmode_02_minus3sd_face.vtk",
                                           "skullmode_02_minus3sd_skull.vtk",
                                           "skullmode_02_plus3sd_face.vtk",
                                           "skullmode_02_plus3sd_skull.vtk",
                                           "variance.csv",
                                           "variance.svg" };
  EXPECT_EQ(Listing(dir / "modes"), expected);
  // A skull mode moves the skull, and the face predicted for it moves with it (in opposite ways on either side).
  auto           model = Model();
  const auto *   rep = model->GetRepresenter();
  const unsigned f = rep->RequireSegment("face");
  const auto     meanFace =
    model->GetMean().segment(3 * rep->GetSegmentPointOffset(f), 3 * rep->GetSegmentNumberOfPoints(f));
  const Eigen::VectorXd minus = Points(dir / "modes" / "skullmode_01_minus3sd_face.vtk") - meanFace;
  const Eigen::VectorXd plus = Points(dir / "modes" / "skullmode_01_plus3sd_face.vtk") - meanFace;
  EXPECT_GT(plus.norm(), 0.1);
  EXPECT_LT(minus.dot(plus), 0.0);
  EXPECT_TRUE(cf::ReadMesh((dir / "modes" / "skullmode_01_plus3sd_face.vtk").string())->HasPointData("PredictedStd"));
  EXPECT_EQ(cf::ReadMesh((dir / "modes" / "skullmode_01_plus3sd_skull.vtk").string())->GetNumberOfPoints(),
            rep->GetNumberOfPoints() - rep->GetSegmentNumberOfPoints(f));
}

TEST(ExploreShapeModelCLI, BadInputsAreRefusedInOneLineWithNothingWritten)
{
  const fs::path dir = cf::regression::FreshTestFolder("ExploreShapeModelCLI", "Bad");
  // A one-segment model (as statismo's own files load): the skull outputs need bones and a face.
  auto model = Model();
  auto rep = cf::ShapeRepresenter::New();
  rep->AddSegment("shape", model->GetRepresenter()->GetSegmentMesh(0));
  const auto n = rep->GetDimension();
  auto       single = cf::ShapeModel::New();
  single->SetParameters(rep, model->GetMean().head(n), Eigen::MatrixXd::Identity(n, 1), Eigen::VectorXd::Ones(1), 0.0);
  cf::ShapeModelHDF5IO::Write(single, (dir / "single.h5").string());

  const std::string model5 = CF_EXPLORE_MODEL;
  const std::string out = (dir / "out.vtk").string();
  const struct
  {
    std::string Arguments, Expected;
  } cases[] = {
    { (dir / "missing.h5").string() + " --mean " + out, "missing.h5: no such file" },
    { model5 + " --mode 6 --modePlus " + out, "no mode 6 (the model has 5 modes" },
    { model5 + " --modes 1,9 --outputDirectory " + (dir / "folder").string(), "no mode 9" },
    { model5 + " --standardDeviations 0 --modePlus " + out, "standardDeviations" },
    { model5 + " --standardDeviations -2 --modePlus " + out, "standardDeviations" },
    { model5 + " --standardDeviations nan --modePlus " + out, "standardDeviations" },
    { model5 + " --standardDeviations inf --modePlus " + out, "standardDeviations" },
    { (dir / "single.h5").string() + " --mean " + (dir / "mean.vtk").string() + " --facePlus " + out,
      "single.h5: not a skull-face model" },
    { model5 + " --segments skull --mean " + out, "no segment 'skull'" },
  };
  for (const auto & c : cases)
  {
    fs::create_directories(dir / "folder");
    fs::remove_all(dir / "folder");
    const auto r = RunCLI(CF_EXPLORE_CLI, c.Arguments, dir);
    EXPECT_NE(r.ExitCode, 0) << c.Arguments;
    ASSERT_EQ(r.StderrLines.size(), 1u) << c.Arguments;
    EXPECT_NE(r.StderrLines[0].find(c.Expected), std::string::npos) << c.Arguments << " -> " << r.StderrLines[0];
    EXPECT_FALSE(fs::exists(out)) << c.Arguments;
    EXPECT_FALSE(fs::exists(dir / "mean.vtk")) << c.Arguments;
    EXPECT_FALSE(fs::exists(dir / "folder")) << c.Arguments;
  }
  // The one-segment model is fine for everything generic.
  const auto ok = RunCLI(CF_EXPLORE_CLI, (dir / "single.h5").string() + " --modePlus " + out + " --quiet", dir);
  EXPECT_EQ(ok.ExitCode, 0);
  EXPECT_TRUE(fs::exists(out));
}

// statismo's own example model, a line mesh (2-D hand contours, cells 2×1590): the mean and modes must come out as
// lines (and a .stl output is refused: STL cannot hold lines).
TEST(ExploreShapeModelCLI, StatismoHandModelIsWrittenAsLines)
{
  const fs::path hand = fs::path(CRANIOFACE_DATA_DIR) / "statismo" / "statismo-hand-model.h5";
  if (!fs::exists(hand))
  {
    GTEST_SKIP() << hand << " is absent (../shared/data)";
  }
  const fs::path dir = cf::regression::FreshTestFolder("ExploreShapeModelCLI", "Hand");
  const auto     r = RunCLI(CF_EXPLORE_CLI,
                        hand.string() + " --mean " + (dir / "mean.vtk").string() + " --outputDirectory " +
                          (dir / "modes").string() + " --quiet",
                        dir);
  ASSERT_EQ(r.ExitCode, 0) << (r.StderrLines.empty() ? "" : r.StderrLines.front());
  for (const fs::path file : { dir / "mean.vtk", dir / "modes" / "mode_03_plus3sd.vtk" })
  {
    auto reader = vtkSmartPointer<vtkPolyDataReader>::New();
    reader->SetFileName(file.c_str());
    reader->Update();
    EXPECT_EQ(reader->GetOutput()->GetNumberOfPoints(), 1590) << file;
    EXPECT_EQ(reader->GetOutput()->GetNumberOfLines(), 1590) << file;
    EXPECT_EQ(reader->GetOutput()->GetNumberOfPolys(), 0) << file;
  }
  const auto stl = RunCLI(CF_EXPLORE_CLI, hand.string() + " --mean " + (dir / "mean.stl").string() + " --quiet", dir);
  EXPECT_NE(stl.ExitCode, 0);
  ASSERT_EQ(stl.StderrLines.size(), 1u);
  EXPECT_NE(stl.StderrLines.front().find(".vtk or .vtp only"), std::string::npos) << stl.StderrLines.front();
  EXPECT_FALSE(fs::exists(dir / "mean.stl"));
}
