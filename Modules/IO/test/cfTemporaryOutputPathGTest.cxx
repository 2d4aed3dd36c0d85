#include "cfTemporaryOutputPath.h"

#include "itkMacro.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace
{
fs::path
Folder()
{
  const auto *   info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(CRANIOFACE_TEST_OUTPUT_DIR) / "IO" / "Temporary" / info->name();
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(TemporaryOutputPath, CommitMovesTheFileAndItsCompanionsIntoPlace)
{
  const fs::path dir = Folder();
  const fs::path target = dir / "volume.nhdr";
  {
    cf::TemporaryOutputPath output(target.string());
    EXPECT_EQ(fs::path(output.GetPath()).filename(), "volume.nhdr");
    EXPECT_NE(fs::path(output.GetPath()).parent_path(), dir);
    std::ofstream(output.GetPath()) << "header";
    std::ofstream(fs::path(output.GetPath()).parent_path() / "volume.raw.gz") << "data";
    EXPECT_FALSE(fs::exists(target));
    output.Commit();
  }
  EXPECT_TRUE(fs::exists(target));
  EXPECT_TRUE(fs::exists(dir / "volume.raw.gz"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 2);
}

TEST(TemporaryOutputPath, WithoutCommitNothingAppearsAndAnOldFileIsKept)
{
  const fs::path dir = Folder();
  const fs::path target = dir / "mesh.vtk";
  std::ofstream(target) << "old";
  {
    cf::TemporaryOutputPath output(target.string());
    std::ofstream(output.GetPath()) << "half-written";
  } // e.g. an exception while writing
  std::ifstream in(target);
  std::string   content;
  in >> content;
  EXPECT_EQ(content, "old");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST(TemporaryOutputPath, MissingFolderOrNoOutputThrow)
{
  const fs::path dir = Folder();
  EXPECT_THROW(cf::TemporaryOutputPath((dir / "nope" / "x.vtk").string()), itk::ExceptionObject);
  EXPECT_THROW(cf::TemporaryOutputPath(""), itk::ExceptionObject);
  cf::TemporaryOutputPath output((dir / "never-written.vtk").string());
  EXPECT_THROW(output.Commit(), itk::ExceptionObject);
}
} // namespace
