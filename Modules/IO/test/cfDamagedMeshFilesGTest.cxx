// Damaged and unusual mesh and landmark files: each crash found by fuzzing, as the same mutation of a small valid
// file; every declared count checked against the bytes present; numbers that are not numbers; the memory limit.
// Every failure must be one exception with one line naming the file, and nothing printed on stderr.
#include "cfLandmarkIO.h"
#include "cfMeshFileReader.h"
#include "cfMeshIO.h"
#include "cfResourceLimits.h"
#include "cfSyntheticMeshes.h"
#include "cfVTKMeshBridge.h"

#include <gtest/gtest.h>

#include <vtkPolyData.h>
#include <vtkXMLPolyDataWriter.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <unistd.h>

#include "cfIOTestFolder.h"

namespace fs = std::filesystem;

namespace
{
std::string
Path(const std::string & name)
{
  return (cf::iotest::TestFolder("Damaged") / name).string();
}

std::string
Slurp(const std::string & path)
{
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void
Spit(const std::string & path, const std::string & bytes)
{
  std::ofstream(path, std::ios::binary) << bytes;
}

/** What the call printed on stderr, captured at the file descriptor (VTK and HDF5 write there directly). */
std::string
StderrOf(const std::function<void()> & call)
{
  std::fflush(stderr);
  const std::string capture = Path("stderr.txt");
  FILE *            file = std::fopen(capture.c_str(), "w");
  const int         saved = dup(2);
  dup2(fileno(file), 2);
  try
  {
    call();
  }
  catch (...)
  {
    std::fflush(stderr);
    dup2(saved, 2);
    close(saved);
    std::fclose(file);
    throw;
  }
  std::fflush(stderr);
  dup2(saved, 2);
  close(saved);
  std::fclose(file);
  return Slurp(capture);
}

/** Reading `path` throws one line naming it and mentioning each of `mentions`; nothing reaches stderr. */
void
ExpectCleanError(const std::string & path, const std::vector<std::string> & mentions,
                 const std::function<void()> & read = {})
{
  SCOPED_TRACE(path);
  std::string message;
  const auto  printed = StderrOf([&] {
    try
    {
      read ? read() : static_cast<void>(cf::ReadMesh(path));
    }
    catch (const itk::ExceptionObject & e)
    {
      message = e.GetDescription();
    }
  });
  ASSERT_FALSE(message.empty()) << "no error";
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_EQ(message.find_first_of("\n\r"), std::string::npos) << "not one line: " << message;
  for (const auto & m : mentions)
  {
    EXPECT_NE(message.find(m), std::string::npos) << "'" << m << "' not in: " << message;
  }
  EXPECT_EQ(printed, "") << "printed on stderr";
}

/** A small closed sphere, 50 mm across. */
cf::TriangleMesh::Pointer
Sphere(int resolution = 8)
{
  return cf::test::Sphere(25.0, resolution);
}

std::string
Replace(std::string bytes, const std::string & from, const std::string & to)
{
  const auto at = bytes.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? bytes : bytes.replace(at, from.size(), to);
}

std::string
Base64(const std::string & bytes)
{
  static const char table[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string       text;
  for (std::size_t i = 0; i < bytes.size(); i += 3)
  {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    v |= i + 1 < bytes.size() ? static_cast<unsigned char>(bytes[i + 1]) << 8 : 0;
    v |= i + 2 < bytes.size() ? static_cast<unsigned char>(bytes[i + 2]) : 0;
    text += table[(v >> 18) & 63];
    text += table[(v >> 12) & 63];
    text += i + 1 < bytes.size() ? table[(v >> 6) & 63] : '=';
    text += i + 2 < bytes.size() ? table[v & 63] : '=';
  }
  return text;
}
} // namespace

// The crashes found by fuzzing, each the same mutation of a small file.
TEST(DamagedMeshFiles, NulOrControlByteInAnASCIIPLYRowIsAnError)
{
  const std::string source = Path("sphere.ply");
  cf::WriteMesh(Sphere(), source, false);
  const std::string bytes = Slurp(source);
  const std::size_t row = bytes.find('\n', bytes.find("end_header")) + 3; // inside the first vertex row
  for (const char c : { '\0', '\v', '\f', '\x01' })
  {
    std::string damaged = bytes;
    damaged[row] = c;
    const std::string path = Path("control.ply");
    Spit(path, damaged);
    ExpectCleanError(path, { "element 'vertex' row 0", "control byte \\x" });
  }
  // In the header too (vtkPLY splits header lines the same way).
  const std::string path = Path("header.ply");
  Spit(path, Replace(bytes, "element vertex", std::string("element\0vertex", 14)));
  ExpectCleanError(path, { "control byte \\x00", "header" });
  // A word that is no number, a row longer than vtkPLY's line buffer, a blank row.
  Spit(path, Replace(bytes, "end_header\n", "end_header\nx1 2 3\n"));
  ExpectCleanError(path, { "'x1' is not a number" });
  Spit(path, Replace(bytes, "end_header\n", "end_header\n" + std::string(5000, ' ') + "\n"));
  ExpectCleanError(path, { "longer than 4096" });
  Spit(path, Replace(bytes, "end_header\n", "end_header\n\n"));
  ExpectCleanError(path, { "row 0: blank" });
}

TEST(DamagedMeshFiles, VTPPieceCountsMustBePlainIntegers)
{
  const std::string source = Path("sphere.vtp");
  cf::WriteMesh(Sphere(), source, false); // ASCII
  const std::string bytes = Slurp(source);
  const std::string points = "NumberOfPoints=\"" + std::to_string(Sphere()->GetNumberOfPoints()) + "\"";
  const std::string path = Path("piece.vtp");
  for (const std::string bad : { "-1", "-1e308", "1e9", "3.5", "99999999999999999999", "" })
  {
    Spit(path, Replace(bytes, points, "NumberOfPoints=\"" + bad + "\""));
    ExpectCleanError(path, { "NumberOfPoints" });
  }
  const std::string polys = "NumberOfPolys=\"" + std::to_string(Sphere()->GetNumberOfTriangles()) + "\"";
  Spit(path, Replace(bytes, polys, "NumberOfPolys=\"-1\""));
  ExpectCleanError(path, { "NumberOfPolys" });
  // A count larger than the data holds: VTK would allocate it before finding out.
  Spit(path, Replace(bytes, points, "NumberOfPoints=\"900000000\""));
  ExpectCleanError(path, { "declares 2700000000 values" });
}

TEST(DamagedMeshFiles, VTPComponentCountsAreBounded)
{
  const std::string source = Path("sphere.vtp");
  cf::WriteMesh(Sphere(), source, false);
  const std::string bytes = Slurp(source);
  const std::string path = Path("components.vtp");
  for (const std::string bad : { "4294967295", "0", "-3", "5000", "1e3" })
  {
    Spit(path, Replace(bytes, "NumberOfComponents=\"3\"", "NumberOfComponents=\"" + bad + "\""));
    ExpectCleanError(path, { "NumberOfComponents" });
  }
}

// The size checks must pass every layout VTK (and so 3D Slicer) writes.
TEST(DamagedMeshFiles, VTPSizeChecksAcceptEveryValidLayout)
{
  const auto mesh = Sphere(12);
  for (const int mode : { vtkXMLWriter::Binary, vtkXMLWriter::Appended, vtkXMLWriter::Ascii })
  {
    for (const bool compressed : { false, true })
    {
      for (const bool uint64 : { false, true })
      {
        for (const bool base64 : { false, true })
        {
          SCOPED_TRACE(std::to_string(mode) + (compressed ? " zlib" : "") + (uint64 ? " UInt64" : " UInt32") +
                       (base64 ? " base64" : " raw"));
          auto writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
          writer->SetInputData(cf::TriangleMeshToPolyData(*mesh));
          const std::string path = Path("layout.vtp");
          writer->SetFileName(path.c_str());
          writer->SetDataMode(mode);
          compressed ? writer->SetCompressorTypeToZLib() : writer->SetCompressorTypeToNone();
          uint64 ? writer->SetHeaderTypeToUInt64() : writer->SetHeaderTypeToUInt32();
          writer->SetEncodeAppendedData(base64);
          writer->SetBlockSize(256); // several compressed blocks per array
          ASSERT_EQ(writer->Write(), 1);
          cf::TriangleMesh::Pointer back;
          ASSERT_NO_THROW(back = cf::ReadMesh(path));
          EXPECT_EQ(back->GetNumberOfTriangles(), mesh->GetNumberOfTriangles());
          EXPECT_LT((back->GetPoints() - mesh->GetPoints()).cwiseAbs().maxCoeff(), 1e-5);
        }
      }
    }
  }
}

// The 17 GB case: a compressed appended array whose header declares billions of blocks; also the other header
// words, in base64 and raw appended data.
TEST(DamagedMeshFiles, VTPBinaryHeadersAreCheckedAgainstTheBytesPresent)
{
  auto mesh = Sphere();
  for (const bool base64 : { true, false })
  {
    SCOPED_TRACE(base64 ? "base64" : "raw");
    auto writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
    writer->SetInputData(cf::TriangleMeshToPolyData(*mesh));
    const std::string source = Path("compressed.vtp");
    writer->SetFileName(source.c_str());
    writer->SetDataModeToAppended();
    writer->SetCompressorTypeToZLib();
    writer->SetEncodeAppendedData(base64);
    writer->Write();
    const std::string bytes = Slurp(source);
    ASSERT_NO_THROW(cf::ReadMesh(source));
    const std::size_t offsetsTag = bytes.rfind("Name=\"offsets\"");
    const std::size_t offsetAt = bytes.find("offset=\"", offsetsTag) + 8;
    const std::size_t data = bytes.find('_', bytes.find("<AppendedData")) + 1 +
                             std::stoul(bytes.substr(offsetAt, bytes.find('"', offsetAt) - offsetAt));
    const std::string path = Path("header.vtp");
    // Header words (UInt32): blocks, block size, last block size, compressed size of block 0.
    // Header words (UInt32): blocks, block size, last block size, compressed size of block 0.
    const std::pair<int, std::string> mutations[] = { { 0, "compressed blocks" },
                                                      { 2, "more than compression allows" },
                                                      { 3, "more than compression allows" } };
    for (const auto & mutation : mutations)
    {
      std::string       damaged = bytes;
      const std::string huge("\xf0\xff\xff\xff", 4);
      if (base64)
      {
        // The header is its own base64 run (a one-block header: 16 bytes, 24 characters); rebuilt with the word
        // replaced.
        std::string words = std::string("\x01\0\0\0", 4) + std::string("\x00\x80\0\0", 4) +
                            std::string("\x10\0\0\0", 4) + std::string("\x08\0\0\0", 4);
        words.replace(4 * static_cast<std::size_t>(mutation.first), 4, huge);
        damaged.replace(data, 24, Base64(words));
      }
      else
      {
        damaged.replace(data + 4 * static_cast<std::size_t>(mutation.first), 4, huge);
      }
      Spit(path, damaged);
      ExpectCleanError(path, { "array 'offsets'", mutation.second });
    }
  }
}

// Damage inside compressed data: zlib's error (reported by VTK's compressor, which no observer of the reader
// sees) becomes the message; nothing is printed.
TEST(DamagedMeshFiles, VTPCorruptCompressedDataIsOneLineAndSilent)
{
  auto writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
  writer->SetInputData(cf::TriangleMeshToPolyData(*Sphere()));
  const std::string source = Path("compressed.vtp");
  writer->SetFileName(source.c_str());
  writer->SetDataModeToAppended();
  writer->SetCompressorTypeToZLib();
  writer->EncodeAppendedDataOff();
  writer->Write();
  std::string       bytes = Slurp(source);
  const std::size_t points = bytes.find('_', bytes.find("<AppendedData")) + 1; // the first array, at offset 0
  bytes.replace(points + 16, 40, std::string(40, '\x55'));                     // after its one-block header
  const std::string path = Path("corrupt.vtp");
  Spit(path, bytes);
  ExpectCleanError(path, { "cannot read mesh (", "Zlib" });
}

TEST(DamagedMeshFiles, CrashingFilesFromTheSharedDataFolder)
{
  const fs::path folder = fs::path(CRANIOFACE_SOURCE_DIR) / ".." / "shared" / "data" / "damaged-files";
  if (!fs::exists(folder / "ply-nul-in-vertex-row.ply"))
  {
    GTEST_SKIP() << folder << " is absent: the minimised cases above cover the same damage";
  }
  const std::pair<const char *, const char *> cases[] = {
    { "ply-nul-in-vertex-row.ply", "control byte \\x00" },
    { "vtp-negative-number-of-points.vtp", "bad NumberOfPoints '-1e308'" },
    { "vtp-huge-number-of-components.vtp", "bad NumberOfComponents '4294967295'" },
    { "vtp-17-GB-array.vtp", "compressed blocks" },
  };
  for (const auto & c : cases)
  {
    ExpectCleanError((folder / c.first).string(), { c.second });
  }
}

// Declared counts in the other formats.
TEST(DamagedMeshFiles, DeclaredCountsBeyondTheFileAreErrors)
{
  const auto        mesh = Sphere();
  const std::string path = Path("counts");
  cf::WriteMesh(mesh, path + ".vtk", false);
  std::string bytes = Slurp(path + ".vtk");
  Spit(path + ".vtk", Replace(bytes, "POINTS " + std::to_string(mesh->GetNumberOfPoints()), "POINTS 4000000000"));
  ExpectCleanError(path + ".vtk", { "POINTS" });
  Spit(path + ".vtk", Replace(bytes, "POLYGONS " + std::to_string(mesh->GetNumberOfTriangles()), "POLYGONS 999999999"));
  ExpectCleanError(path + ".vtk", { "polygons" });
  // A binary legacy file whose keyword is damaged: the keyword's bytes are quoted, not echoed.
  cf::WriteMesh(mesh, path + ".vtk", true);
  Spit(path + ".vtk", Replace(Slurp(path + ".vtk"), "POLYGONS", std::string("POL\nG\x01NS", 9)));
  ExpectCleanError(path + ".vtk", { "unrecognized keyword" });

  cf::WriteMesh(mesh, path + ".ply", true);
  Spit(path + ".ply",
       Replace(Slurp(path + ".ply"),
               "element face " + std::to_string(mesh->GetNumberOfTriangles()),
               "element face 999999999999"));
  ExpectCleanError(path + ".ply", { "element 'face' count exceeds the file size" });

  cf::WriteMesh(mesh, path + ".stl", true);
  bytes = Slurp(path + ".stl");
  bytes.replace(80, 4, std::string("\x80\xf0\xfa\x02", 4)); // 50 M triangles
  Spit(path + ".stl", bytes);
  ExpectCleanError(path + ".stl", { "50000000 triangles", "truncated" });

  Spit(path + ".obj", "v 1 2 3\nv 1 2 \x01\x7f\nv 0 0 1\nf 1 2 3\n");
  ExpectCleanError(path + ".obj", { "line 2", "\\x01\\x7f", "is not a number" });
}

// Numbers that are not numbers.
TEST(UnusualMeshes, NonFiniteAndHugeCoordinatesAreErrorsNamingThePoint)
{
  auto mesh = Sphere();
  auto points = mesh->GetPoints();
  points(5, 1) = 12345.5; // a marker to replace in the ASCII file (the writer refuses non-finite values)
  mesh->SetPoints(points);
  const std::string path = Path("bad.vtk");
  cf::WriteMesh(mesh, path, false);
  const std::string bytes = Slurp(path);
  for (const char * bad : { "nan", "inf", "-inf", "2e6", "1e308" })
  {
    Spit(path, Replace(bytes, "12345.5", bad));
    ExpectCleanError(path, { "point 5" });
  }
}

TEST(UnusualMeshes, DegenerateAndDuplicateTrianglesAreRemovedWithOneWarning)
{
  auto       mesh = Sphere();
  const auto before = mesh->GetNumberOfTriangles();
  auto       triangles = mesh->GetTriangles();
  triangles.conservativeResize(before + 3, 3);
  triangles.row(before) << 0, 0, 1;                                               // marching cubes makes these
  triangles.row(before + 1) << 4, 7, 4;                                           //
  triangles.row(before + 2) << triangles(2, 1), triangles(2, 2), triangles(2, 0); // triangle 2 again
  mesh->SetTriangles(triangles);
  for (const char * ext : { ".vtk", ".vtp", ".ply" })
  {
    const std::string path = Path(std::string("degenerate") + ext);
    cf::WriteMesh(mesh, path);
    auto reader = cf::MeshFileReader::New();
    reader->SetFileName(path);
    reader->GlobalWarningDisplayOff();
    reader->Update();
    EXPECT_EQ(reader->GetOutput()->GetNumberOfTriangles(), before) << ext;
    EXPECT_EQ(reader->GetOutput()->GetNumberOfPoints(), mesh->GetNumberOfPoints()) << "points must stay";
    ASSERT_EQ(reader->GetWarnings().size(), 1u) << ext;
    const std::string & warning = reader->GetWarnings()[0];
    EXPECT_NE(warning.find(path), std::string::npos) << warning;
    EXPECT_NE(warning.find("2 degenerate"), std::string::npos) << warning;
    EXPECT_NE(warning.find("1 duplicate"), std::string::npos) << warning;
    EXPECT_EQ(warning.find('\n'), std::string::npos) << warning;
  }
  // A valid mesh reads without a warning.
  const std::string path = Path("valid.vtk");
  cf::WriteMesh(Sphere(), path);
  auto reader = cf::MeshFileReader::New();
  reader->SetFileName(path);
  reader->Update();
  EXPECT_TRUE(reader->GetWarnings().empty());
}

TEST(UnusualMeshes, MeshesWithoutAreaAreErrors)
{
  auto                             mesh = cf::TriangleMesh::New();
  cf::TriangleMesh::PointArrayType points(4, 3);
  points << 10, 20, 30, 10, 20, 30, 10, 20, 30, 10, 20, 30;
  cf::TriangleMesh::TriangleArrayType triangles(2, 3);
  triangles << 0, 1, 2, 1, 2, 3;
  mesh->SetPoints(points);
  mesh->SetTriangles(triangles);
  const std::string path = Path("flat.vtk");
  cf::WriteMesh(mesh, path);
  ExpectCleanError(path, { "all 4 points are at the same position" });
  points << 0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3; // collinear
  mesh->SetPoints(points);
  cf::WriteMesh(mesh, path);
  ExpectCleanError(path, { "zero area" });
  triangles << 0, 0, 1, 2, 2, 3; // every triangle degenerate
  mesh->SetTriangles(triangles);
  cf::WriteMesh(mesh, path);
  ExpectCleanError(path, { "all 2 triangles are degenerate" });
}

TEST(UnusualMeshes, AMeshLargerThanAnyHeadIsReadWithAWarning)
{
  auto mesh = Sphere();
  auto points = mesh->GetPoints();
  points *= 400.0; // 20 m across: micrometres taken for millimetres
  mesh->SetPoints(points);
  const std::string path = Path("huge.vtk");
  cf::WriteMesh(mesh, path);
  auto reader = cf::MeshFileReader::New();
  reader->SetFileName(path);
  reader->GlobalWarningDisplayOff();
  reader->Update();
  ASSERT_EQ(reader->GetWarnings().size(), 1u);
  EXPECT_NE(reader->GetWarnings()[0].find("larger than any head"), std::string::npos) << reader->GetWarnings()[0];
}

TEST(UnusualMeshes, AMeshBeyondTheMemoryLimitIsRefusedBeforeItIsBuilt)
{
  const std::string path = Path("sphere.vtk");
  cf::WriteMesh(Sphere(40), path);
  ::setenv(cf::ResourceLimits::MemoryLimitVariable, "200K", 1); // above the file's size, below what the mesh needs
  ExpectCleanError(path, { "points and", "memory limit", cf::ResourceLimits::MemoryLimitVariable });
  ::unsetenv(cf::ResourceLimits::MemoryLimitVariable);
  EXPECT_NO_THROW(cf::ReadMesh(path));
}

// Landmarks.
TEST(UnusualLandmarks, HugeAndNonNumericCoordinatesAreOneLineErrors)
{
  const std::string fcsv = Path("bad.fcsv");
  Spit(fcsv, "# CoordinateSystem = LPS\n1,1,2,3,0,0,0,1,1,1,0,A,,\n2,1,2e7,3,0,0,0,1,1,1,0,B,,\n");
  ExpectCleanError(fcsv, { "landmark 2 ('B')", "beyond" }, [&] { cf::ReadLandmarks(fcsv); });
  Spit(fcsv, "# CoordinateSystem = LPS\n1,1,2\x01\n,3,0,0,0,1,1,1,0,A,,\n");
  ExpectCleanError(fcsv, {}, [&] { cf::ReadLandmarks(fcsv); });
  Spit(fcsv, "# CoordinateSystem = LPS\n1,1,2\x01,3,0,0,0,1,1,1,0,A,,\n");
  ExpectCleanError(fcsv, { "\\x01", "is not a number" }, [&] { cf::ReadLandmarks(fcsv); });
  const std::string json = Path("bad.mrk.json");
  Spit(json,
       R"({"markups":[{"type":"Fiducial","coordinateSystem":"LPS","controlPoints":[)"
       R"({"label":"A","position":[1,2,3]},{"label":"B","position":[1,-3e6,3]}]}]})");
  ExpectCleanError(json, { "landmark 2 ('B')", "beyond" }, [&] { cf::ReadLandmarks(json); });
  Spit(json, "{\"markups\":[{\"type\":\"Fiducial\",\"coordinateSystem\":\"L\nP\x02S\"}]}");
  ExpectCleanError(json, {}, [&] { cf::ReadLandmarks(json); });
}
