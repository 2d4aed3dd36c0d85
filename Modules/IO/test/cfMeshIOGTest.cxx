#include "cfMeshFileReader.h"
#include "cfMeshFileWriter.h"
#include "cfMeshIO.h"
#include "cfMeshMeasures.h"
#include "cfVTKMeshBridge.h"

#include "itkCommand.h"

#include <gtest/gtest.h>

#include <vtkFieldData.h>
#include <vtkPLYWriter.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataReader.h>
#include <vtkPolyDataWriter.h>
#include <vtkSTLWriter.h>
#include <vtkSphereSource.h>
#include <vtkStringArray.h>
#include <vtkXMLPolyDataWriter.h>

#include <filesystem>
#include <fstream>
#include <random>

namespace fs = std::filesystem;

#include "cfIOTestFolder.h"

namespace
{
using cf::iotest::TestFolder;

std::string
OutputDir()
{
  return TestFolder("Mesh").string();
}

std::string
OutputPath(const std::string & name)
{
  return (fs::path(OutputDir()) / name).string();
}

/** A closed sphere (outward triangles) with a scalar, an integral label and a 3-component normal array. */
cf::TriangleMesh::Pointer
MakeMesh()
{
  auto sphere = vtkSmartPointer<vtkSphereSource>::New();
  sphere->SetThetaResolution(16);
  sphere->SetPhiResolution(10);
  sphere->SetRadius(40.0);
  sphere->SetCenter(1.25, -3.5, 7.0);
  sphere->SetOutputPointsPrecision(vtkAlgorithm::DOUBLE_PRECISION);
  sphere->Update();
  auto                            mesh = cf::PolyDataToTriangleMesh(sphere->GetOutput());
  const auto                      n = mesh->GetNumberOfPoints();
  cf::TriangleMesh::DataArrayType thickness(n, 1);
  cf::TriangleMesh::DataArrayType region(n, 1);
  for (Eigen::Index i = 0; i < n; ++i)
  {
    thickness(i, 0) = 0.1 + 1.0 / 3.0 * static_cast<double>(i); // not representable in float
    region(i, 0) = static_cast<double>(i % 5);
  }
  mesh->SetPointData("Thickness", thickness);
  mesh->SetPointData("Region", region, true);
  return mesh;
}

bool
HasTemporaryLeftovers(const std::string & folder)
{
  for (const auto & entry : fs::directory_iterator(folder))
  {
    if (entry.path().filename().string().find(".tmp-") != std::string::npos)
    {
      return true;
    }
  }
  return false;
}

std::string
FirstLines(const std::string & path, int count)
{
  std::ifstream in(path, std::ios::binary);
  std::string   text;
  std::string   line;
  for (int i = 0; i < count && std::getline(in, line); ++i)
  {
    text += line + "\n";
  }
  return text;
}

/** Throws, and the message names the file. */
void
ExpectReadFailureNaming(const std::string & path)
{
  try
  {
    cf::ReadMesh(path);
    ADD_FAILURE() << "no exception reading " << path;
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string message = e.GetDescription();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << "one line expected: " << message;
  }
}

struct FormatCase
{
  std::string Extension;
  bool        Binary;
  bool        DoublePrecision; // coordinates exact, else within float precision
  bool        KeepsPointData;
  bool        KeepsPointOrder; // STL duplicates corners; its reader merges them in order of appearance
};

std::ostream &
operator<<(std::ostream & os, const FormatCase & c)
{
  return os << c.Extension << (c.Binary ? " binary" : " ascii");
}

class MeshRoundTrip : public ::testing::TestWithParam<FormatCase>
{};

TEST_P(MeshRoundTrip, GeometryTrianglesAndArraysAsDocumented)
{
  const FormatCase & c = GetParam();
  auto               mesh = MakeMesh();
  const std::string  path = OutputPath(std::string("roundtrip") + (c.Binary ? "-bin" : "-ascii") + c.Extension);
  fs::remove(path);
  cf::WriteMesh(mesh, path, c.Binary);
  ASSERT_TRUE(fs::exists(path));
  EXPECT_FALSE(HasTemporaryLeftovers(OutputDir()));

  auto reader = cf::MeshFileReader::New();
  reader->SetFileName(path);
  reader->Update();
  const cf::TriangleMesh * back = reader->GetOutput();
  EXPECT_TRUE(reader->GetFileHasCoordinateSystem()) << "SPACE=LPS marking expected in " << path;
  EXPECT_EQ(reader->GetFileCoordinateSystem(), cf::CoordinateSystem::LPS);
  ASSERT_EQ(back->GetNumberOfTriangles(), mesh->GetNumberOfTriangles());
  // Float formats: float epsilon × coordinates ≤ 50 mm. VTK's legacy ASCII writer prints 11 significant digits.
  const double tolerance = c.DoublePrecision ? (c.Extension == ".vtk" && !c.Binary ? 1e-9 : 0.0) : 50.0 * 6e-8;
  if (c.KeepsPointOrder)
  {
    ASSERT_EQ(back->GetNumberOfPoints(), mesh->GetNumberOfPoints());
    EXPECT_LE((back->GetPoints() - mesh->GetPoints()).cwiseAbs().maxCoeff(), tolerance);
    EXPECT_TRUE((back->GetTriangles().array() == mesh->GetTriangles().array()).all());
  }
  else
  {
    // Same triangles corner by corner, whatever the point numbering.
    double worst = 0.0;
    for (Eigen::Index t = 0; t < mesh->GetNumberOfTriangles(); ++t)
    {
      for (int k = 0; k < 3; ++k)
      {
        worst = std::max(
          worst,
          (back->GetPoints().row(back->GetTriangles()(t, k)) - mesh->GetPoints().row(mesh->GetTriangles()(t, k)))
            .cwiseAbs()
            .maxCoeff());
      }
    }
    EXPECT_LE(worst, tolerance);
  }
  EXPECT_NEAR(cf::ComputeEnclosedVolume(*back) / cf::ComputeEnclosedVolume(*mesh), 1.0, 1e-6);
  if (c.KeepsPointData)
  {
    ASSERT_TRUE(back->HasPointData("Thickness"));
    ASSERT_TRUE(back->HasPointData("Region"));
    ASSERT_TRUE(back->HasPointData("Normals"));
    EXPECT_LE((back->GetPointData("Thickness") - mesh->GetPointData("Thickness")).cwiseAbs().maxCoeff(),
              c.Binary ? 0.0 : 1e-9);
    EXPECT_EQ((back->GetPointData("Region") - mesh->GetPointData("Region")).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_TRUE(back->GetPointDataArrays().at("Region").Integral);
    EXPECT_FALSE(back->GetPointDataArrays().at("Thickness").Integral);
  }
  else
  {
    EXPECT_FALSE(back->HasPointData("Thickness"));
  }
}

INSTANTIATE_TEST_SUITE_P(
  AllFormats, MeshRoundTrip,
  ::testing::Values(FormatCase{ ".vtk", true, true, true, true }, FormatCase{ ".vtk", false, true, true, true },
                    FormatCase{ ".vtp", true, true, true, true }, FormatCase{ ".vtp", false, true, true, true },
                    FormatCase{ ".stl", true, false, false, false }, FormatCase{ ".stl", false, false, false, false },
                    FormatCase{ ".ply", true, false, false, true }, FormatCase{ ".ply", false, false, false, true },
                    FormatCase{ ".obj", false, false, false, true }, FormatCase{ ".VTK", true, true, true, true }));

TEST(MeshFileWriter, LegacyVtkIs42ByDefaultAnd51OnRequestBothMarkedLPS)
{
  auto              mesh = MakeMesh();
  const std::string path42 = OutputPath("version42.vtk");
  const std::string path51 = OutputPath("version51.vtk");
  cf::WriteMesh(mesh, path42, false);
  auto writer = cf::MeshFileWriter::New();
  writer->SetInput(mesh);
  writer->SetFileName(path51);
  writer->SetFileVersion(51);
  writer->BinaryOff();
  writer->Update();
  EXPECT_EQ(FirstLines(path42, 2), "# vtk DataFile Version 4.2\nCranioFace output. SPACE=LPS\n");
  EXPECT_EQ(FirstLines(path51, 2), "# vtk DataFile Version 5.1\nCranioFace output. SPACE=LPS\n");
  EXPECT_THROW(writer->SetFileVersion(30), itk::ExceptionObject);
  auto back = cf::ReadMesh(path51);
  EXPECT_LE((back->GetPoints() - mesh->GetPoints()).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(MeshFileWriter, WritesLineMeshesAsLinesInVtkAndVtpAndRefusesOtherFormats)
{
  // A closed polygon through the sphere's first points: a contour model's shape.
  auto              mesh = MakeMesh();
  const auto        n = std::min<cf::TriangleMesh::IndexType>(mesh->GetNumberOfPoints(), 12);
  cf::LineCellArray lines(n, 2);
  for (cf::TriangleMesh::IndexType i = 0; i < n; ++i)
  {
    lines.row(i) << i, (i + 1) % n;
  }
  for (const char * name : { "lines.vtk", "lines.vtp" })
  {
    cf::WriteLineMesh(mesh, lines, OutputPath(name));
    EXPECT_TRUE(fs::exists(OutputPath(name))) << name;
  }
  auto legacy = vtkSmartPointer<vtkPolyDataReader>::New();
  legacy->SetFileName(OutputPath("lines.vtk").c_str());
  legacy->Update();
  EXPECT_EQ(legacy->GetOutput()->GetNumberOfPoints(), mesh->GetNumberOfPoints());
  EXPECT_EQ(legacy->GetOutput()->GetNumberOfLines(), n);
  EXPECT_EQ(legacy->GetOutput()->GetNumberOfPolys(), 0);

  for (const char * name : { "lines.stl", "lines.ply", "lines.obj" })
  {
    EXPECT_THROW(cf::WriteLineMesh(mesh, lines, OutputPath(name)), itk::ExceptionObject) << name;
    EXPECT_FALSE(fs::exists(OutputPath(name))) << name;
  }
  cf::LineCellArray outside = lines;
  outside(0, 1) = mesh->GetNumberOfPoints();
  EXPECT_THROW(cf::WriteLineMesh(mesh, outside, OutputPath("outside.vtk")), itk::ExceptionObject);
  EXPECT_FALSE(fs::exists(OutputPath("outside.vtk")));
}

TEST(MeshFileReader, ReadsVTK9DefaultLayoutBinaryAndAscii)
{
  // What VTK 9 and Slicer write by default (5.1, OFFSETS/CONNECTIVITY): ITK 5.2's reader crashes on it.
  auto mesh = MakeMesh();
  auto pd = cf::TriangleMeshToPolyData(*mesh);
  for (const int type : { VTK_BINARY, VTK_ASCII })
  {
    const std::string path = OutputPath(type == VTK_BINARY ? "vtk9-binary.vtk" : "vtk9-ascii.vtk");
    auto              writer = vtkSmartPointer<vtkPolyDataWriter>::New();
    writer->SetInputData(pd);
    writer->SetFileName(path.c_str());
    writer->SetFileType(type);
    ASSERT_EQ(writer->Write(), 1);
    ASSERT_EQ(FirstLines(path, 1), "# vtk DataFile Version 5.1\n");
    auto reader = cf::MeshFileReader::New();
    reader->SetFileName(path);
    reader->Update();
    auto back = reader->GetOutput();
    EXPECT_FALSE(reader->GetFileHasCoordinateSystem());
    EXPECT_EQ(back->GetNumberOfPoints(), mesh->GetNumberOfPoints());
    EXPECT_LE((back->GetPoints() - mesh->GetPoints()).cwiseAbs().maxCoeff(), type == VTK_BINARY ? 0.0 : 1e-9);
    EXPECT_TRUE((back->GetTriangles().array() == mesh->GetTriangles().array()).all());
    EXPECT_EQ((back->GetPointData("Region") - mesh->GetPointData("Region")).cwiseAbs().maxCoeff(), 0.0);
  }
}

/** Writes `mesh` through VTK directly, marked as Slicer marks a RAS file. */
void
WriteMarkedRAS(const cf::TriangleMesh & mesh, const std::string & path, const std::string & ext)
{
  auto pd = cf::TriangleMeshToPolyData(mesh);
  pd->GetPointData()->SetActiveNormals("Normals"); // as in Slicer's files
  if (ext == ".vtk")
  {
    auto writer = vtkSmartPointer<vtkPolyDataWriter>::New();
    writer->SetInputData(pd);
    writer->SetFileName(path.c_str());
    writer->SetHeader("3D Slicer output. SPACE=RAS");
    ASSERT_EQ(writer->Write(), 1);
  }
  else if (ext == ".vtp")
  {
    auto space = vtkSmartPointer<vtkStringArray>::New();
    space->SetName("SPACE");
    space->InsertNextValue("RAS");
    pd->GetFieldData()->AddArray(space);
    auto writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
    writer->SetInputData(pd);
    writer->SetFileName(path.c_str());
    ASSERT_EQ(writer->Write(), 1);
  }
  else if (ext == ".stl")
  {
    auto writer = vtkSmartPointer<vtkSTLWriter>::New();
    writer->SetInputData(pd);
    writer->SetFileName(path.c_str());
    writer->SetFileTypeToBinary();
    writer->SetHeader("3D Slicer output. SPACE=RAS");
    ASSERT_EQ(writer->Write(), 1);
  }
  else if (ext == ".ply")
  {
    auto writer = vtkSmartPointer<vtkPLYWriter>::New();
    writer->SetInputData(pd);
    writer->SetFileName(path.c_str());
    writer->AddComment("SPACE=RAS");
    ASSERT_EQ(writer->Write(), 1);
  }
  else // .obj, as Slicer's exporter marks it
  {
    std::ofstream out(path);
    out.precision(17);
    out << "# 3D Slicer output. SPACE=RAS\n";
    for (Eigen::Index i = 0; i < mesh.GetNumberOfPoints(); ++i)
    {
      out << "v " << mesh.GetPoints()(i, 0) << ' ' << mesh.GetPoints()(i, 1) << ' ' << mesh.GetPoints()(i, 2) << '\n';
    }
    for (Eigen::Index t = 0; t < mesh.GetNumberOfTriangles(); ++t)
    {
      out << "f " << mesh.GetTriangles()(t, 0) + 1 << ' ' << mesh.GetTriangles()(t, 1) + 1 << ' '
          << mesh.GetTriangles()(t, 2) + 1 << '\n';
    }
  }
}

TEST(MeshFileReader, RASMarkedFilesOfEveryFormatAreConvertedToLPS)
{
  auto mesh = MakeMesh();
  for (const std::string ext : { ".vtk", ".vtp", ".stl", ".ply", ".obj" })
  {
    SCOPED_TRACE(ext);
    const std::string path = OutputPath("ras-marked" + ext);
    WriteMarkedRAS(*mesh, path, ext);
    auto reader = cf::MeshFileReader::New();
    reader->SetFileName(path);
    reader->Update();
    EXPECT_TRUE(reader->GetFileHasCoordinateSystem());
    EXPECT_EQ(reader->GetFileCoordinateSystem(), cf::CoordinateSystem::RAS);
    const auto * back = reader->GetOutput();
    ASSERT_EQ(back->GetNumberOfTriangles(), mesh->GetNumberOfTriangles());
    // Bounds: x and y mirrored, z kept (the sphere's centre is off the origin, so a missed flip shows).
    const auto b = back->GetBounds();
    const auto m = mesh->GetBounds();
    EXPECT_NEAR(b[0], -m[1], 1e-4);
    EXPECT_NEAR(b[1], -m[0], 1e-4);
    EXPECT_NEAR(b[2], -m[3], 1e-4);
    EXPECT_NEAR(b[3], -m[2], 1e-4);
    EXPECT_NEAR(b[4], m[4], 1e-4);
    EXPECT_NEAR(b[5], m[5], 1e-4);
    // A two-axis flip is a rotation: outward triangles stay outward.
    EXPECT_NEAR(cf::ComputeEnclosedVolume(*back) / cf::ComputeEnclosedVolume(*mesh), 1.0, 1e-6);
    if (ext == ".vtk" || ext == ".vtp")
    {
      const auto & n0 = mesh->GetPointData("Normals");
      const auto & n1 = back->GetPointData("Normals");
      EXPECT_NEAR(n1(3, 0), -n0(3, 0), 1e-6);
      EXPECT_NEAR(n1(3, 1), -n0(3, 1), 1e-6);
      EXPECT_NEAR(n1(3, 2), n0(3, 2), 1e-6);
      EXPECT_LE((back->GetPointData("Thickness") - mesh->GetPointData("Thickness")).cwiseAbs().maxCoeff(), 1e-9);
    }
  }
}

TEST(MeshFileReader, UnmarkedFilesFollowTheDefaultCoordinateSystem)
{
  auto              mesh = MakeMesh();
  const std::string path = OutputPath("unmarked.vtp");
  auto              writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
  writer->SetInputData(cf::TriangleMeshToPolyData(*mesh));
  writer->SetFileName(path.c_str());
  ASSERT_EQ(writer->Write(), 1);

  auto reader = cf::MeshFileReader::New();
  reader->SetFileName(path);
  reader->Update();
  EXPECT_FALSE(reader->GetFileHasCoordinateSystem());
  EXPECT_EQ((reader->GetOutput()->GetPoints() - mesh->GetPoints()).cwiseAbs().maxCoeff(), 0.0);

  reader->SetDefaultCoordinateSystem(cf::CoordinateSystem::RAS);
  reader->Update(); // the parameter change re-runs the reader
  EXPECT_EQ(reader->GetFileCoordinateSystem(), cf::CoordinateSystem::RAS);
  EXPECT_NEAR(reader->GetOutput()->GetPoints()(0, 0), -mesh->GetPoints()(0, 0), 1e-12);
  EXPECT_NEAR(reader->GetOutput()->GetPoints()(0, 2), mesh->GetPoints()(0, 2), 1e-12);
}

TEST(MeshFileReader, ReadsAgainOnlyWhenAParameterChanges)
{
  const std::string path = OutputPath("lazy.vtp");
  cf::WriteMesh(MakeMesh(), path);
  auto reader = cf::MeshFileReader::New();
  int  executions = 0;
  auto counter = itk::CStyleCommand::New();
  counter->SetClientData(&executions);
  counter->SetCallback([](itk::Object *, const itk::EventObject &, void * data) { ++*static_cast<int *>(data); });
  reader->AddObserver(itk::StartEvent(), counter);
  reader->SetFileName(path);
  reader->Update();
  reader->Update();
  reader->SetFileName(path); // same value: no Modified()
  reader->Update();
  EXPECT_EQ(executions, 1);
  reader->SetDefaultCoordinateSystem(cf::CoordinateSystem::RAS);
  reader->Update();
  EXPECT_EQ(executions, 2);
}

TEST(MeshFileReader, ReportsProgressAndPrintsItsParameters)
{
  const std::string path = OutputPath("progress.vtp");
  cf::WriteMesh(MakeMesh(), path);
  auto  reader = cf::MeshFileReader::New();
  float last = -1.0f;
  auto  observer = itk::CStyleCommand::New();
  observer->SetClientData(&last);
  observer->SetCallback([](itk::Object * caller, const itk::EventObject &, void * data) {
    *static_cast<float *>(data) = static_cast<itk::ProcessObject *>(caller)->GetProgress();
  });
  reader->AddObserver(itk::ProgressEvent(), observer);
  reader->SetFileName(path);
  reader->Update();
  EXPECT_FLOAT_EQ(last, 1.0f);
  std::ostringstream printed;
  reader->Print(printed);
  EXPECT_NE(printed.str().find("FileName: " + path), std::string::npos);
  EXPECT_NE(printed.str().find("DefaultCoordinateSystem: LPS"), std::string::npos);
}

TEST(MeshFileReader, BadPathsThrowNamingTheFile)
{
  ExpectReadFailureNaming(OutputPath("does-not-exist.vtk"));
  ExpectReadFailureNaming(OutputDir());
  const std::string unknown = OutputPath("mesh.xyz");
  std::ofstream(unknown) << "hello\n";
  ExpectReadFailureNaming(unknown);
  const std::string empty = OutputPath("empty.stl");
  std::ofstream(empty).close();
  ExpectReadFailureNaming(empty);
  // A valid legacy file without any point.
  const std::string noPoints = OutputPath("no-points.vtk");
  std::ofstream(noPoints) << "# vtk DataFile Version 4.2\nempty\nASCII\nDATASET POLYDATA\nPOINTS 0 float\n";
  ExpectReadFailureNaming(noPoints);
  // Points but no triangles.
  const std::string noTriangles = OutputPath("no-triangles.vtk");
  std::ofstream(noTriangles) << "# vtk DataFile Version 4.2\nx\nASCII\nDATASET POLYDATA\nPOINTS 2 float\n0 0 0 1 1 1\n";
  ExpectReadFailureNaming(noTriangles);
  // An unstructured grid is not a surface.
  const std::string grid = OutputPath("grid.vtk");
  std::ofstream(grid) << "# vtk DataFile Version 4.2\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 1 float\n0 0 0\n";
  ExpectReadFailureNaming(grid);
  // Non-finite coordinates.
  auto nanMesh = MakeMesh();
  nanMesh->GetPoints()(2, 1) = std::numeric_limits<double>::quiet_NaN();
  const std::string nan = OutputPath("nan.vtk");
  auto              nanWriter = vtkSmartPointer<vtkPolyDataWriter>::New();
  nanWriter->SetInputData(cf::TriangleMeshToPolyData(*nanMesh));
  nanWriter->SetFileName(nan.c_str());
  nanWriter->SetFileTypeToBinary();
  ASSERT_EQ(nanWriter->Write(), 1);
  ExpectReadFailureNaming(nan);
  // A triangle referring to a point that is not there.
  const std::string badIndex = OutputPath("bad-index.vtk");
  std::ofstream(badIndex) << "# vtk DataFile Version 4.2\nx\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 0 1 0 0 0 1 "
                             "0\nPOLYGONS 1 4\n3 0 1 7\n";
  ExpectReadFailureNaming(badIndex);
}

/** Every readable prefix and every kind of garbage must end in an exception or a valid mesh, never a crash;
 * formats that state their sizes (binary .vtk, .vtp, .ply, binary .stl) must reject truncation. */
TEST(MeshFileReader, TruncatedAndGarbageFilesThrowInsteadOfCrashing)
{
  auto              mesh = MakeMesh();
  static unsigned   run = 0; // --gtest_repeat=N explores N seeds; one run is deterministic
  std::mt19937      random(7 + run++);
  const std::string folder = OutputDir();
  struct Case
  {
    std::string Extension;
    bool        Binary;
    bool        TruncationDetectable;
  };
  const Case cases[] = { { ".vtk", true, true },  { ".vtk", false, true }, { ".vtp", true, true },
                         { ".vtp", false, true }, { ".stl", true, true },  { ".stl", false, false },
                         { ".ply", true, true },  { ".ply", false, true }, { ".obj", false, false } };
  for (const auto & c : cases)
  {
    SCOPED_TRACE(c.Extension + (c.Binary ? " binary" : " ascii"));
    const std::string source = OutputPath(std::string("source") + (c.Binary ? "-bin" : "-ascii") + c.Extension);
    cf::WriteMesh(mesh, source, c.Binary);
    std::ifstream     in(source, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (int step = 1; step < 40; ++step)
    {
      const double      fraction = step / 40.0;
      const std::string path = OutputPath("truncated" + c.Extension);
      std::ofstream(path, std::ios::binary) << bytes.substr(0, static_cast<size_t>(fraction * bytes.size()));
      try
      {
        auto back = cf::ReadMesh(path);
        EXPECT_FALSE(c.TruncationDetectable) << "truncation at " << fraction << " not detected";
        back->Validate(path);
      }
      catch (const itk::ExceptionObject & e)
      {
        EXPECT_NE(std::string(e.GetDescription()).find(path), std::string::npos) << e.GetDescription();
      }
    }
    // Corruption: a valid file with a few bytes overwritten anywhere.
    for (int trial = 0; trial < 30; ++trial)
    {
      std::string corrupt = bytes;
      for (int k = 0; k < 8; ++k)
      {
        corrupt[random() % corrupt.size()] = static_cast<char>(random() & 0xff);
      }
      const std::string path = OutputPath("corrupt" + c.Extension);
      std::ofstream(path, std::ios::binary) << corrupt;
      try
      {
        cf::ReadMesh(path)->Validate(path);
      }
      catch (const itk::ExceptionObject &)
      {}
    }
    // Garbage: random bytes, then the real header followed by random bytes.
    for (int trial = 0; trial < 3; ++trial)
    {
      std::string garbage(2000, '\0');
      for (auto & ch : garbage)
      {
        ch = static_cast<char>(random() & 0xff);
      }
      if (trial > 0)
      {
        garbage = bytes.substr(0, std::min<size_t>(bytes.size() / 3, 300 * trial)) + garbage;
      }
      const std::string path = OutputPath("garbage" + c.Extension);
      std::ofstream(path, std::ios::binary) << garbage;
      try
      {
        auto back = cf::ReadMesh(path);
        back->Validate(path); // only acceptable outcome without exception: a valid mesh
      }
      catch (const itk::ExceptionObject &)
      {}
    }
  }
  const std::string text = OutputPath("text.ply");
  std::ofstream(text) << "this is not a mesh\n";
  ExpectReadFailureNaming(text);
  const std::string text2 = OutputPath("text.vtp");
  std::ofstream(text2) << "<VTKFile type=\"PolyData\"><PolyData><Piece NumberOfPoints=\"3\"";
  ExpectReadFailureNaming(text2);
}

TEST(MeshFileWriter, FailuresThrowNamingThePathAndLeaveNothingBehind)
{
  auto              mesh = MakeMesh();
  const std::string missingFolder = OutputPath("no-such-folder/out.vtk");
  try
  {
    cf::WriteMesh(mesh, missingFolder);
    ADD_FAILURE() << "no exception";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find(missingFolder), std::string::npos);
  }
  EXPECT_THROW(cf::WriteMesh(mesh, OutputPath("out.xyz")), itk::ExceptionObject);

  // A failed write keeps the previous file intact.
  const std::string existing = OutputPath("keep.vtk");
  cf::WriteMesh(mesh, existing);
  const auto sizeBefore = fs::file_size(existing);
  auto       empty = cf::TriangleMesh::New();
  EXPECT_THROW(cf::WriteMesh(empty, existing), itk::ExceptionObject);
  auto nan = MakeMesh();
  nan->GetPoints()(3, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(cf::WriteMesh(nan, existing), itk::ExceptionObject);
  EXPECT_EQ(fs::file_size(existing), sizeBefore);
  EXPECT_EQ(cf::ReadMesh(existing)->GetNumberOfPoints(), mesh->GetNumberOfPoints());
  EXPECT_FALSE(HasTemporaryLeftovers(OutputDir()));

  auto writer = cf::MeshFileWriter::New();
  writer->SetFileName(OutputPath("nothing.vtk"));
  EXPECT_THROW(writer->Update(), itk::ExceptionObject);
  std::ostringstream printed;
  writer->Print(printed);
  EXPECT_NE(printed.str().find("FileVersion: 42"), std::string::npos);
  EXPECT_NE(printed.str().find("Binary: true"), std::string::npos);
}
} // namespace
