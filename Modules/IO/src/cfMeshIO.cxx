#include "cfMeshIO.h"

#include "cfMeshFileReader.h"
#include "cfMeshFileWriter.h"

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

void
WriteMesh(const TriangleMesh * mesh, const std::string & path, bool binary)
{
  auto writer = MeshFileWriter::New();
  writer->SetInput(mesh);
  writer->SetFileName(path);
  writer->SetBinary(binary);
  writer->Write();
}
} // namespace cf
