#include "cfMeshIO.h"

#include "cfMeshFileReader.h"
#include "cfMeshFileWriter.h"
#include "cfMacro.h"

namespace cf
{
TriangleMesh::Pointer
ReadMesh(const std::string & path)
{
  auto reader = MeshFileReader::New();
  reader->SetFileName(path);
  reader->Update();
  TriangleMesh::Pointer mesh = reader->GetOutput();
  mesh->DisconnectPipeline();
  return mesh;
}

TriangleMesh::Pointer
ReadTemplateMesh(const std::string & path)
{
  auto reader = MeshFileReader::New();
  reader->SetFileName(path);
  reader->Update();
  if (reader->GetNumberOfNonTriangleCells() > 0)
  {
    cfThrowMacro(path << ": " << reader->GetNumberOfNonTriangleCells()
                      << " cells are not triangles; a template must be a triangle mesh (triangulate it once, e.g. "
                         "with vtkTriangleFilter, and use that file for every subject)");
  }
  TriangleMesh::Pointer mesh = reader->GetOutput();
  mesh->DisconnectPipeline();
  return mesh;
}

void
WriteMesh(const TriangleMesh * mesh, const std::string & path, bool binary)
{
  auto writer = MeshFileWriter::New();
  writer->SetInput(mesh);
  writer->SetFileName(path);
  writer->SetBinary(binary);
  writer->Write();
}

void
WriteLineMesh(const TriangleMesh * points, const LineCellArray & lines, const std::string & path)
{
  if (lines.rows() == 0)
  {
    cfThrowMacro(path << ": a line mesh without lines");
  }
  auto writer = MeshFileWriter::New();
  writer->SetInput(points);
  writer->SetLines(lines);
  writer->SetFileName(path);
  writer->Write();
}
} // namespace cf
