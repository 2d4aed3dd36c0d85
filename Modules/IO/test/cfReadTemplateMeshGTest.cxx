// A template must be read as it is: ReadTemplateMesh refuses polygons that ReadMesh would triangulate, and the reader
// says how many cells were not triangles.
#include "cfMeshFileReader.h"
#include "cfMeshIO.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace
{
namespace fs = std::filesystem;

/** A unit cube of six quads, or of twelve triangles, as legacy ASCII .vtk. */
std::string
WriteCube(const std::string & name, bool quads)
{
  const fs::path dir = fs::path(CRANIOFACE_TEST_OUTPUT_DIR) / "cfReadTemplateMesh";
  fs::create_directories(dir);
  const fs::path path = dir / name;
  std::ofstream  f(path);
  const int      q[6][4] = {
         { 0, 1, 2, 3 }, { 4, 7, 6, 5 }, { 0, 4, 5, 1 }, { 1, 5, 6, 2 }, { 2, 6, 7, 3 }, { 3, 7, 4, 0 }
  };
  f << "# vtk DataFile Version 4.2\ncube\nASCII\nDATASET POLYDATA\nPOINTS 8 float\n"
    << "0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1\n";
  if (quads)
  {
    f << "POLYGONS 6 30\n";
    for (const auto & c : q)
    {
      f << "4 " << c[0] << ' ' << c[1] << ' ' << c[2] << ' ' << c[3] << '\n';
    }
  }
  else
  {
    f << "POLYGONS 12 48\n";
    for (const auto & c : q)
    {
      f << "3 " << c[0] << ' ' << c[1] << ' ' << c[2] << "\n3 " << c[0] << ' ' << c[2] << ' ' << c[3] << '\n';
    }
  }
  return path.string();
}
} // namespace

TEST(ReadTemplateMesh, RefusesPolygonsThatReadMeshTriangulates)
{
  const std::string quads = WriteCube("quads.vtk", true);
  auto              reader = cf::MeshFileReader::New();
  reader->SetFileName(quads);
  reader->Update();
  EXPECT_EQ(reader->GetNumberOfNonTriangleCells(), 6);
  EXPECT_EQ(reader->GetOutput()->GetNumberOfTriangles(), 12);

  try
  {
    cf::ReadTemplateMesh(quads);
    FAIL() << "a template of quads was read";
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string message = e.GetDescription();
    EXPECT_NE(message.find("quads.vtk"), std::string::npos) << message;
    EXPECT_NE(message.find("6 cells are not triangles"), std::string::npos) << message;
  }

  const std::string triangles = WriteCube("triangles.vtk", false);
  const auto        mesh = cf::ReadTemplateMesh(triangles);
  EXPECT_EQ(mesh->GetNumberOfTriangles(), 12);
  EXPECT_EQ(mesh->GetNumberOfPoints(), 8);
}
