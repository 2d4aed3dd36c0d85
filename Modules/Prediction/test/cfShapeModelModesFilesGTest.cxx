#include "cfShapeModelModesFiles.h"
#include "cfMeshIO.h"
#include "cfShapeModelTestData.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

using namespace cf;

namespace
{
std::set<std::string>
FilesIn(const std::filesystem::path & folder)
{
  std::set<std::string> names;
  for (const auto & entry : std::filesystem::directory_iterator(folder))
  {
    names.insert(entry.path().filename().string());
  }
  return names;
}

std::filesystem::path
EmptyFolder(const std::string & name)
{
  const auto folder = std::filesystem::path(CRANIOFACE_TEST_OUTPUT_DIR) / name;
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  return folder;
}
} // namespace

TEST(ShapeModelModesFiles, VarianceTableHasOneRowPerModeWithTheFractions)
{
  Eigen::VectorXd variances(2);
  variances << 3.0, 1.0;
  const CSVTable table = ModeVarianceTable(ComputeModeVariances(variances));
  ASSERT_EQ(table.GetNumberOfRows(), 2u);
  EXPECT_EQ(table.Get(0, "mode"), "1");
  EXPECT_DOUBLE_EQ(table.GetNumber(0, "explained_fraction"), 0.75);
  EXPECT_DOUBLE_EQ(table.GetNumber(1, "cumulative_fraction"), 1.0);
  EXPECT_DOUBLE_EQ(table.GetNumber(1, "standard_deviation"), 1.0);
}

TEST(ShapeModelModesFiles, FolderHoldsTheMeanBothSidesOfEachModeAndTheSkullModes)
{
  auto            rep = test::MakeCraniofacialRepresenter(6);
  auto            truth = test::MakeSkullFaceModel(rep, 3, 2, 2, 0.05, 5);
  std::mt19937_64 g(4);
  auto            model = test::BuildModel(truth.DrawSamples(15, g));
  auto            modes = ShapeModelModes::New();
  modes->SetModel(model);
  auto skull = SkullFaceModes::New();
  skull->SetModel(model, "the model", std::nullopt);

  const auto            folder = EmptyFolder("cfShapeModelModesFolder");
  const unsigned        beyondSkull = skull->GetNumberOfSkullModes() + 1;
  std::vector<unsigned> batch{ 1, 2 };
  if (beyondSkull <= model->GetNumberOfModes())
  {
    batch.push_back(beyondSkull); // a model mode the skull does not have: the model's files only
  }
  WriteModesFolder(*modes, skull, batch, folder.string(), ".vtk", "model.h5");
  std::set<std::string> expected{ "mean.vtk", "variance.csv", "variance.svg", "skull_variance.csv" };
  const double          k = modes->GetStandardDeviations();
  for (const unsigned j : batch)
  {
    for (const double kj : { -k, k })
    {
      expected.insert(modes->MakeShapeName(j, kj) + ".vtk");
      if (j < beyondSkull)
      {
        expected.insert(modes->MakeShapeName(j, kj, "skullmode") + "_skull.vtk");
        expected.insert(modes->MakeShapeName(j, kj, "skullmode") + "_face.vtk");
      }
    }
  }
  EXPECT_EQ(FilesIn(folder), expected);
  // The face written for a skull mode is the face segment alone.
  const auto face = ReadMesh((folder / (modes->MakeShapeName(1, k, "skullmode") + "_face.vtk")).string());
  EXPECT_EQ(face->GetNumberOfPoints(), rep->GetSegmentNumberOfPoints(rep->RequireSegment("face")));

  // Without the skull modes: the model's modes only.
  const auto plain = EmptyFolder("cfShapeModelModesFolderPlain");
  WriteModesFolder(*modes, nullptr, { 1 }, plain.string(), ".vtp", "model.h5");
  EXPECT_EQ(FilesIn(plain),
            (std::set<std::string>{ "mean.vtp",
                                    modes->MakeShapeName(1, -k) + ".vtp",
                                    modes->MakeShapeName(1, k) + ".vtp",
                                    "variance.csv",
                                    "variance.svg" }));
}
