#include "cfMeshFileWriter.h"

#include "cfMacro.h"
#include "cfStringUtilities.h"
#include "cfTemporaryOutputPath.h"
#include "cfVTKErrorCapture.h"
#include "cfVTKMeshBridge.h"

#include <vtkFieldData.h>
#include <vtkPLYWriter.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataWriter.h>
#include <vtkSTLWriter.h>
#include <vtkStringArray.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <limits>
#include <locale>

namespace cf
{
namespace
{
// Slicer looks for "SPACE=LPS" anywhere in the header (vtkMRMLModelStorageNode::GetCoordinateSystemFromFileHeader).
const char * const SlicerHeader = "CranioFace output. SPACE=LPS";

/** vtkWriter and vtkXMLWriter share Write() but no base class offering it. */
template <typename TWriter>
void
RunWriter(TWriter * writer, const std::string & fileName, MeshFileWriter * owner)
{
  auto capture = vtkSmartPointer<detail::VTKErrorCapture>::New();
  capture->Watch(writer);
  capture->Progress = [owner](double p) { owner->UpdateProgress(static_cast<float>(0.05 + 0.9 * p)); };
  const int ok = writer->Write();
  if (!ok || capture->HasError() || writer->GetErrorCode() != 0)
  {
    cfThrowMacro(fileName << ": cannot write mesh (" << (capture->HasError() ? capture->Errors : "write error") << ")");
  }
}

/** vtkOBJWriter can carry no comment, so no SPACE marking; OBJ is simple enough to write directly. */
void
WriteOBJ(const TriangleMesh & mesh, const std::string & path, const std::string & finalName)
{
  std::ofstream out(path, std::ios::binary);
  if (!out)
  {
    cfThrowMacro(finalName << ": cannot open for writing");
  }
  out.imbue(std::locale::classic());
  out.precision(std::numeric_limits<double>::max_digits10);
  out << "# " << SlicerHeader << '\n';
  const auto & p = mesh.GetPoints();
  for (Eigen::Index i = 0; i < p.rows(); ++i)
  {
    out << "v " << p(i, 0) << ' ' << p(i, 1) << ' ' << p(i, 2) << '\n';
  }
  const auto & t = mesh.GetTriangles();
  for (Eigen::Index i = 0; i < t.rows(); ++i)
  {
    out << "f " << t(i, 0) + 1 << ' ' << t(i, 1) + 1 << ' ' << t(i, 2) + 1 << '\n';
  }
  out.close();
  if (!out)
  {
    cfThrowMacro(finalName << ": write failed (disk full?)");
  }
}
} // namespace

MeshFileWriter::MeshFileWriter()
{
  this->SetNumberOfRequiredInputs(1);
  this->SetNumberOfRequiredOutputs(0);
}

void
MeshFileWriter::SetInput(const TriangleMesh * mesh)
{
  this->ProcessObject::SetNthInput(0, const_cast<TriangleMesh *>(mesh));
}

const TriangleMesh *
MeshFileWriter::GetInput() const
{
  return static_cast<const TriangleMesh *>(this->ProcessObject::GetInput(0));
}

void
MeshFileWriter::SetFileVersion(int version)
{
  if (version != 42 && version != 51)
  {
    cfThrowMacro("mesh writer: legacy .vtk file version " << version << " is not 42 or 51");
  }
  if (version != m_FileVersion)
  {
    m_FileVersion = version;
    this->Modified();
  }
}

bool
MeshFileWriter::CanWriteFile(const std::string & fileName)
{
  const std::string ext = ToLower(std::filesystem::path(fileName).extension().string());
  return ext == ".vtk" || ext == ".vtp" || ext == ".stl" || ext == ".ply" || ext == ".obj";
}

void
MeshFileWriter::Write()
{
  auto * input = const_cast<TriangleMesh *>(this->GetInput());
  if (input == nullptr)
  {
    cfThrowMacro((m_FileName.empty() ? std::string("mesh writer") : m_FileName) << ": no mesh to write");
  }
  input->Update(); // runs the upstream pipeline, if any
  this->InvokeEvent(itk::StartEvent());
  this->UpdateProgress(0.0f);
  this->GenerateData();
  this->UpdateProgress(1.0f);
  this->InvokeEvent(itk::EndEvent());
}

void
MeshFileWriter::SetLines(const LineArrayType & lines)
{
  m_Lines = lines;
  this->Modified();
}

void
MeshFileWriter::GenerateData()
{
  const TriangleMesh * mesh = this->GetInput();
  if (m_FileName.empty())
  {
    cfThrowMacro("mesh writer: no file name given");
  }
  if (mesh == nullptr)
  {
    cfThrowMacro(m_FileName << ": no mesh to write");
  }
  if (!CanWriteFile(m_FileName))
  {
    cfThrowMacro(m_FileName << ": unknown mesh format '"
                            << ToLower(std::filesystem::path(m_FileName).extension().string())
                            << "' (writable: .vtk .vtp .stl .ply .obj)");
  }
  const std::string ext = ToLower(std::filesystem::path(m_FileName).extension().string());
  const bool        lines = m_Lines.rows() > 0;
  if (!lines)
  {
    mesh->Validate("mesh to write to " + m_FileName);
  }
  else
  {
    mesh->ValidatePoints("line mesh to write to " + m_FileName);
    if (ext != ".vtk" && ext != ".vtp")
    {
      cfThrowMacro(m_FileName << ": a line mesh (2-point cells) can be written as .vtk or .vtp only");
    }
    if (m_Lines.minCoeff() < 0 || m_Lines.maxCoeff() >= mesh->GetNumberOfPoints())
    {
      cfThrowMacro(m_FileName << ": a line refers to a point index outside [0, " << mesh->GetNumberOfPoints() << ")");
    }
  }

  TemporaryOutputPath output(m_FileName);
  const std::string & path = output.GetPath();
  if (ext == ".obj")
  {
    WriteOBJ(*mesh, path, m_FileName);
  }
  else
  {
    vtkSmartPointer<vtkPolyData> polyData = lines ? LineMeshToPolyData(*mesh, m_Lines) : TriangleMeshToPolyData(*mesh);
    // Marked as the normals attribute, "Normals" shades the model in Slicer and turns with RAS/LPS changes.
    if (vtkDataArray * normals = polyData->GetPointData()->GetArray("Normals"))
    {
      if (normals->GetNumberOfComponents() == 3)
      {
        polyData->GetPointData()->SetActiveNormals("Normals");
      }
    }
    this->UpdateProgress(0.05f);
    if (ext == ".vtk")
    {
      auto writer = vtkSmartPointer<vtkPolyDataWriter>::New();
      writer->SetInputData(polyData);
      writer->SetFileName(path.c_str());
      writer->SetFileVersion(m_FileVersion);
      writer->SetFileType(m_Binary ? VTK_BINARY : VTK_ASCII);
      writer->SetHeader(SlicerHeader);
      RunWriter(writer.GetPointer(), m_FileName, this);
    }
    else if (ext == ".vtp")
    {
      auto space = vtkSmartPointer<vtkStringArray>::New();
      space->SetName("SPACE");
      space->InsertNextValue("LPS");
      polyData->GetFieldData()->AddArray(space);
      auto writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
      writer->SetInputData(polyData);
      writer->SetFileName(path.c_str());
      if (m_Binary)
      {
        writer->SetDataModeToAppended();
        writer->SetCompressorTypeToZLib();
      }
      else
      {
        writer->SetDataModeToAscii();
      }
      RunWriter(writer.GetPointer(), m_FileName, this);
    }
    else if (ext == ".stl")
    {
      auto writer = vtkSmartPointer<vtkSTLWriter>::New();
      writer->SetInputData(polyData);
      writer->SetFileName(path.c_str());
      writer->SetFileType(m_Binary ? VTK_BINARY : VTK_ASCII);
      writer->SetHeader(SlicerHeader);
      RunWriter(writer.GetPointer(), m_FileName, this);
    }
    else // .ply
    {
      auto writer = vtkSmartPointer<vtkPLYWriter>::New();
      writer->SetInputData(polyData);
      writer->SetFileName(path.c_str());
      writer->SetFileType(m_Binary ? VTK_BINARY : VTK_ASCII);
      writer->AddComment("SPACE=LPS");
      writer->SetColorModeToOff();
      RunWriter(writer.GetPointer(), m_FileName, this);
    }
  }
  output.Commit();
}

void
MeshFileWriter::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << m_FileName << '\n';
  os << indent << "FileVersion: " << m_FileVersion << '\n';
  os << indent << "Binary: " << (m_Binary ? "true" : "false") << '\n';
  os << indent << "Lines: " << m_Lines.rows() << '\n';
}
} // namespace cf
