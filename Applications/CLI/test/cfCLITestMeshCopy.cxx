// A small real CLI used only by the tests of CranioFaceCLI (not installed): reads a mesh (or makes an
// icosahedron when no input is given), scales it about its centroid, writes it, and returns counts. Every
// feature of the library a CLI uses appears once: positional and flagged paths, constraints, an
// enumeration, repeated points, a directory output, ITK progress, a manual stage, return parameters, and a
// failure after writing (the output must then not appear).
#include "cfCLIModule.h"
#include "cfMacro.h"
#include "cfMeshFileReader.h"
#include "cfMeshFileWriter.h"

#include <chrono>
#include <filesystem>
#include <cmath>
#include <thread>
#include <fstream>

namespace
{
cf::TriangleMesh::Pointer
Icosahedron()
{
  const double                     t = (1.0 + std::sqrt(5.0)) / 2.0;
  auto                             mesh = cf::TriangleMesh::New();
  cf::TriangleMesh::PointArrayType p(12, 3);
  p << -1, t, 0, 1, t, 0, -1, -t, 0, 1, -t, 0, 0, -1, t, 0, 1, t, 0, -1, -t, 0, 1, -t, t, 0, -1, t, 0, 1, -t, 0, -1, -t,
    0, 1;
  cf::TriangleMesh::TriangleArrayType f(20, 3);
  f << 0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3, 9, 4, 3, 4,
    2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1;
  mesh->SetPoints(p);
  mesh->SetTriangles(f);
  return mesh;
}
} // namespace

int
main(int argc, char * argv[])
{
  cf::cli::ModuleDescription m("cfCLITestMeshCopy");
  m.Title("CLI Test: Mesh Copy")
    .Category("CranioFace.Testing")
    .Description("Copies a mesh, scaled about its centroid. A test fixture of the CranioFace CLI library; "
                 "text with <, & and \"quotes\" checks the XML escaping.")
    .Version("0.1.0")
    .Contributor("CranioFace developers")
    .License("BSD-3-Clause")
    .DocumentationURL("https://example.org/cranioface/cli");
  m.Group("Input/Output", "Meshes");
  m.AddGeometry("inputMesh", "Input mesh")
    .LongFlag("inputMesh")
    .Description("Mesh to copy; an icosahedron when not given")
    .FileExtensions(".vtk,.vtp,.stl,.ply,.obj");
  m.AddGeometry("outputMesh", "Output mesh").Index(0).Output().FileExtensions(".vtk,.vtp,.stl,.ply,.obj");
  m.AddDirectory("reportFolder", "Report folder").LongFlag("reportFolder").Output();
  m.Group("Parameters", "How to copy", true);
  m.AddDouble("scale", "Scale").Flag("s").LongFlag("scale").Default(1.0).Constraints(0.001, 1000, 0.1);
  m.AddStringEnumeration("mode", "Mode", { "copy", "centre" }).LongFlag("mode");
  m.AddPoint("seed", "Seed").LongFlag("seed").Multiple();
  m.AddBoolean("failAfterWriting", "Fail after writing").LongFlag("failAfterWriting");
  m.AddDouble("holdSeconds", "Hold after writing (s)").LongFlag("holdSeconds").Default(0.0).Constraints(0, 60, 1);
  m.AddBoolean("unfinishedWrite", "Leave an unfinished write").LongFlag("unfinishedWrite");
  m.AddReturnInteger("vertexCount", "Vertices");
  m.AddReturnInteger("triangleCount", "Triangles");
  m.AddReturnInteger("seedCount", "Seeds");
  m.AddReturnDouble("meshDiagonal", "Bounding box diagonal (mm)");

  return cf::cli::Run(argc, argv, m, [](cf::cli::Context & ctx) {
    cf::TriangleMesh::Pointer mesh;
    if (ctx.IsSet("inputMesh"))
    {
      auto reader = cf::MeshFileReader::New();
      reader->SetFileName(ctx.GetString("inputMesh"));
      ctx.Observe(reader, "Read mesh", "Reading " + ctx.GetString("inputMesh"));
      reader->Update();
      mesh = reader->GetOutput();
    }
    else
    {
      mesh = Icosahedron();
    }

    const double             scale = ctx.GetDouble("scale");
    auto &                   points = mesh->GetPoints();
    const Eigen::RowVector3d centroid = points.colwise().mean();
    ctx.StartStage("Scale", "Scaling about the centroid");
    const auto n = points.rows();
    for (Eigen::Index i = 0; i < n; ++i)
    {
      points.row(i) = (points.row(i) - centroid) * scale + (ctx.GetString("mode") == "centre" ? 0 : 1) * centroid;
      ctx.Progress(static_cast<double>(i + 1) / static_cast<double>(n));
    }
    ctx.EndStage();
    mesh->Modified();

    auto writer = cf::MeshFileWriter::New();
    writer->SetInput(mesh);
    writer->SetFileName(ctx.OutputPath("outputMesh"));
    ctx.Observe(writer, "Write mesh");
    writer->Write();

    if (ctx.IsSet("reportFolder"))
    {
      std::ofstream report(ctx.OutputPath("reportFolder") + "/report.txt");
      report << "vertices " << mesh->GetNumberOfPoints() << "\n";
    }
    if (ctx.GetBoolean("unfinishedWrite"))
    {
      // What a writer killed mid-write leaves beside our output: its own hidden folder and a companion file.
      const std::string folder = ctx.OutputPath("outputMesh") + ".unfinished";
      std::filesystem::create_directories(folder + "/.out.vtk.tmp-0-0");
      std::ofstream(folder + "/.out.vtk.tmp-0-0/out.vtk") << "# vtk DataFile Version";
      std::ofstream(folder + "/out.raw") << "0";
    }
    if (ctx.GetDouble("holdSeconds") > 0) // lets a test cancel the run while a temporary output exists
    {
      std::this_thread::sleep_for(std::chrono::duration<double>(ctx.GetDouble("holdSeconds")));
    }
    if (ctx.GetBoolean("failAfterWriting"))
    {
      cfThrowMacro("--failAfterWriting: failing after writing, as asked");
    }

    const auto b = mesh->GetBounds();
    ctx.SetReturn("vertexCount", mesh->GetNumberOfPoints());
    ctx.SetReturn("triangleCount", mesh->GetNumberOfTriangles());
    ctx.SetReturn("seedCount", ctx.GetPoints("seed").size());
    ctx.SetReturn(
      "meshDiagonal",
      std::sqrt((b[1] - b[0]) * (b[1] - b[0]) + (b[3] - b[2]) * (b[3] - b[2]) + (b[5] - b[4]) * (b[5] - b[4])));
    return 0;
  });
}
