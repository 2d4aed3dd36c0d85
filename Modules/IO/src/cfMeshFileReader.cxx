#include "cfMeshFileReader.h"

#include "cfMacro.h"
#include "cfMeshFileChecks.h"
#include "cfMeshMeasures.h"
#include "cfResourceLimits.h"
#include "cfStringUtilities.h"
#include "cfVTKErrorCapture.h"
#include "cfVTKMeshBridge.h"

#include <vtkCellArray.h>
#include <vtkFieldData.h>
#include <vtkOBJReader.h>
#include <vtkPLYReader.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataReader.h>
#include <vtkSTLReader.h>
#include <vtkStringArray.h>
#include <vtkTransform.h>
#include <vtkTransformPolyDataFilter.h>
#include <vtkXMLPolyDataReader.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <new>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <vector>

namespace cf
{
namespace
{
/** -1: no marking; 0: LPS; 1: RAS. Same test as Slicer's vtkMRMLModelStorageNode. */
int
CoordinateSystemFromText(const char * text)
{
  if (text == nullptr)
  {
    return -1;
  }
  const std::string s(text);
  if (s.find("SPACE=RAS") != std::string::npos)
  {
    return 1;
  }
  if (s.find("SPACE=LPS") != std::string::npos)
  {
    return 0;
  }
  return -1;
}

/** Runs a VTK reader with its errors captured; throws naming the file when it reports one. */
void
RunReader(vtkAlgorithm * reader, const std::string & fileName, MeshFileReader * owner)
{
  auto capture = vtkSmartPointer<detail::VTKErrorCapture>::New();
  capture->Watch(reader);
  capture->Progress = [owner](double p) { owner->UpdateProgress(static_cast<float>(0.8 * p)); };
  detail::VTKOutputCapture output;
  try
  {
    reader->Update();
  }
  catch (const std::bad_alloc &)
  {
    cfThrowMacro(fileName << ": cannot read mesh (out of memory while VTK built it"
                          << (output.Errors.empty() ? std::string() : ": " + output.Errors) << ")");
  }
  if (capture->HasError() || !output.Errors.empty() || reader->GetErrorCode() != 0)
  {
    // An internal object's error (zlib, an allocation) comes first and is the cause of the reader's own.
    const std::string cause = !output.Errors.empty() ? output.Errors
                              : capture->HasError()  ? capture->Errors
                                                     : std::string("read error");
    cfThrowMacro(fileName << ": cannot read mesh (" << cause << ")");
  }
}

/** Memory per point and per cell while a file is read: VTK's points (double) and cells (an offset and up to
 * four 64-bit ids), then the TriangleMesh copy of both. */
constexpr std::uint64_t BytesPerPoint = 2 * 3 * sizeof(double);
constexpr std::uint64_t BytesPerCell = (1 + 4) * sizeof(std::int64_t) + 3 * sizeof(std::int64_t);

/** Removes triangles with a repeated vertex (marching cubes makes them) and repeats of a triangle (any order
 * of its corners); points stay, so point indices and point data are unchanged. Returns the warning, "" when
 * nothing was removed. */
std::string
RemoveDegenerateTriangles(TriangleMesh & mesh)
{
  using Index = TriangleMesh::IndexType;
  const auto &                      triangles = mesh.GetTriangles();
  const Eigen::Index                total = triangles.rows();
  std::vector<std::array<Index, 3>> sorted(static_cast<std::size_t>(total));
  std::vector<bool>                 keep(static_cast<std::size_t>(total), true);
  std::vector<Index>                first(static_cast<std::size_t>(mesh.GetNumberOfPoints()) + 1, 0);
  Eigen::Index                      degenerate = 0;
  for (Eigen::Index t = 0; t < total; ++t)
  {
    auto & corners = sorted[static_cast<std::size_t>(t)];
    corners = { triangles(t, 0), triangles(t, 1), triangles(t, 2) };
    std::sort(corners.begin(), corners.end());
    if (corners[0] == corners[1] || corners[1] == corners[2])
    {
      keep[static_cast<std::size_t>(t)] = false;
      ++degenerate;
      continue;
    }
    ++first[static_cast<std::size_t>(corners[0]) + 1];
  }
  // Repeats share their smallest corner: bucket the triangles by it (in file order, a counting sort, linear
  // time) and compare within each bucket; the first in the file is kept.
  for (std::size_t p = 1; p < first.size(); ++p)
  {
    first[p] += first[p - 1];
  }
  std::vector<Index> bucketed(static_cast<std::size_t>(first.back()));
  std::vector<Index> fill(first.begin(), first.end() - 1);
  for (Eigen::Index t = 0; t < total; ++t)
  {
    if (keep[static_cast<std::size_t>(t)])
    {
      bucketed[static_cast<std::size_t>(fill[static_cast<std::size_t>(sorted[static_cast<std::size_t>(t)][0])]++)] = t;
    }
  }
  Eigen::Index duplicate = 0;
  const auto   rest = [&](Index t) {
    const auto & c = sorted[static_cast<std::size_t>(t)];
    return std::make_tuple(c[1], c[2], t);
  };
  for (std::size_t p = 0; p + 1 < first.size(); ++p)
  {
    const auto begin = bucketed.begin() + first[p];
    const auto end = bucketed.begin() + first[p + 1];
    // A vertex of a fan can start thousands of triangles: sort its bucket rather than compare all pairs.
    std::sort(begin, end, [&](Index a, Index b) { return rest(a) < rest(b); });
    for (auto it = begin; it != end && it + 1 != end; ++it)
    {
      const auto & a = sorted[static_cast<std::size_t>(*it)];
      const auto & b = sorted[static_cast<std::size_t>(*(it + 1))];
      if (a[1] == b[1] && a[2] == b[2])
      {
        keep[static_cast<std::size_t>(*(it + 1))] = false; // sorted by file order within a run: the first stays
        ++duplicate;
      }
    }
  }
  if (degenerate == 0 && duplicate == 0)
  {
    return "";
  }
  TriangleMesh::TriangleArrayType kept(total - degenerate - duplicate, 3);
  Eigen::Index                    n = 0;
  for (Eigen::Index t = 0; t < total; ++t)
  {
    if (keep[static_cast<std::size_t>(t)])
    {
      kept.row(n++) = triangles.row(t);
    }
  }
  mesh.SetTriangles(std::move(kept));
  std::ostringstream warning;
  warning << "removed";
  if (degenerate > 0)
  {
    warning << " " << degenerate << " degenerate triangle(s) (a repeated vertex)";
  }
  if (duplicate > 0)
  {
    warning << (degenerate > 0 ? " and" : "") << " " << duplicate << " duplicate triangle(s)";
  }
  warning << " of " << total << "; points are unchanged";
  return warning.str();
}
} // namespace

bool
MeshFileReader::CanReadFile(const std::string & fileName)
{
  const std::string ext = ToLower(std::filesystem::path(fileName).extension().string());
  return ext == ".vtk" || ext == ".vtp" || ext == ".stl" || ext == ".ply" || ext == ".obj";
}

void
MeshFileReader::GenerateData()
{
  const std::string & fileName = m_FileName;
  if (fileName.empty())
  {
    cfThrowMacro("mesh reader: no file name given");
  }
  std::error_code ec;
  if (!std::filesystem::exists(fileName, ec))
  {
    cfThrowMacro(fileName << ": file does not exist");
  }
  if (std::filesystem::is_directory(fileName, ec))
  {
    cfThrowMacro(fileName << ": is a folder, not a mesh file");
  }
  if (!CanReadFile(fileName))
  {
    cfThrowMacro(fileName << ": unknown mesh format '" << ToLower(std::filesystem::path(fileName).extension().string())
                          << "' (readable: .vtk .vtp .stl .ply .obj)");
  }
  if (!std::ifstream(fileName, std::ios::binary).good())
  {
    cfThrowMacro(fileName << ": cannot open file");
  }
  if (std::filesystem::file_size(fileName, ec) == 0)
  {
    cfThrowMacro(fileName << ": file is empty");
  }
  this->UpdateProgress(0.0f);

  const std::string ext = ToLower(std::filesystem::path(fileName).extension().string());
  m_Warnings.clear();
  try
  {
    const std::uint64_t fileSize = std::filesystem::file_size(fileName, ec);
    ResourceLimits::CheckAllocation(fileSize,
                                    "'" + fileName + "': reading a file of " + ResourceLimits::FormatBytes(fileSize));
    // One read into a buffer of the file's size: the checks cost a fraction of VTK's own parsing.
    std::string   bytes(static_cast<std::size_t>(fileSize), '\0');
    std::ifstream in(fileName, std::ios::binary);
    if (!in.read(&bytes[0], static_cast<std::streamsize>(bytes.size())))
    {
      cfThrowMacro(fileName << ": cannot read file");
    }
    detail::MeshFileCounts counts;
    const std::string      problem = ext == ".vtk"   ? detail::CheckLegacyVTKFile(bytes, &counts)
                                     : ext == ".ply" ? detail::CheckPLYFile(bytes, &counts)
                                     : ext == ".stl" ? detail::CheckSTLFile(bytes, &counts)
                                     : ext == ".vtp" ? detail::CheckVTPFile(bytes, &counts)
                                                     : detail::CheckOBJFile(bytes, &counts);
    if (!problem.empty())
    {
      cfThrowMacro(fileName << ": malformed or truncated " << ext.substr(1) << " file (" << problem << ")");
    }
    // What VTK and the conversion will hold at once, the file's bytes included (freed only after the read).
    ResourceLimits::CheckAllocation(fileSize + ResourceLimits::SaturatingBytes({ counts.Points }, BytesPerPoint) +
                                      ResourceLimits::SaturatingBytes({ counts.Cells }, BytesPerCell),
                                    "'" + fileName + "': a mesh of " + std::to_string(counts.Points) + " points and " +
                                      std::to_string(counts.Cells) + " cells");
  }
  catch (const std::length_error & e)
  {
    cfThrowMacro(e.what());
  }
  catch (const std::bad_alloc &)
  {
    cfThrowMacro(fileName << ": out of memory reading the file");
  }
  vtkSmartPointer<vtkPolyData> polyData;
  int                          marking = -1;
  if (ext == ".vtk")
  {
    auto reader = vtkSmartPointer<vtkPolyDataReader>::New();
    reader->SetFileName(fileName.c_str());
    {
      // IsFilePolyData() opens the file and reads its header, reporting errors of its own.
      auto capture = vtkSmartPointer<detail::VTKErrorCapture>::New();
      capture->Watch(reader);
      detail::VTKOutputCapture output;
      if (!reader->IsFilePolyData())
      {
        cfThrowMacro(fileName << ": not a VTK legacy file of polygonal data"
                              << (capture->HasError() ? " (" + capture->Errors + ")" : std::string()));
      }
      reader->RemoveAllObservers();
    }
    reader->ReadAllScalarsOn();
    reader->ReadAllVectorsOn();
    reader->ReadAllNormalsOn();
    reader->ReadAllTensorsOn();
    reader->ReadAllColorScalarsOn();
    reader->ReadAllTCoordsOn();
    reader->ReadAllFieldsOn();
    RunReader(reader, fileName, this);
    polyData = reader->GetOutput();
    marking = CoordinateSystemFromText(reader->GetHeader());
  }
  else if (ext == ".vtp")
  {
    auto reader = vtkSmartPointer<vtkXMLPolyDataReader>::New();
    reader->SetFileName(fileName.c_str());
    // The XML parser and the array readers are internal objects with error reports of their own.
    auto internalErrors = vtkSmartPointer<detail::VTKErrorCapture>::New();
    reader->SetParserErrorObserver(internalErrors);
    reader->SetReaderErrorObserver(internalErrors);
    RunReader(reader, fileName, this);
    if (internalErrors->HasError())
    {
      cfThrowMacro(fileName << ": cannot read mesh (" << internalErrors->Errors << ")");
    }
    polyData = reader->GetOutput();
    if (polyData != nullptr && polyData->GetFieldData() != nullptr)
    {
      auto * space = vtkStringArray::SafeDownCast(polyData->GetFieldData()->GetAbstractArray("SPACE"));
      if (space != nullptr && space->GetNumberOfValues() > 0)
      {
        const std::string value = space->GetValue(0);
        marking = value.find("RAS") != std::string::npos ? 1 : (value.find("LPS") != std::string::npos ? 0 : -1);
      }
    }
  }
  else if (ext == ".stl")
  {
    auto reader = vtkSmartPointer<vtkSTLReader>::New();
    reader->SetFileName(fileName.c_str());
    RunReader(reader, fileName, this);
    polyData = reader->GetOutput();
    marking = CoordinateSystemFromText(reader->GetHeader());
  }
  else if (ext == ".ply")
  {
    // vtkPLYReader::CanReadFile checks the magic line; the reader itself reports little on a foreign file.
    if (!vtkPLYReader::CanReadFile(fileName.c_str()))
    {
      cfThrowMacro(fileName << ": not a PLY file");
    }
    auto reader = vtkSmartPointer<vtkPLYReader>::New();
    reader->SetFileName(fileName.c_str());
    RunReader(reader, fileName, this);
    polyData = reader->GetOutput();
    if (vtkStringArray * comments = reader->GetComments())
    {
      for (vtkIdType i = 0; i < comments->GetNumberOfValues() && marking < 0; ++i)
      {
        marking = CoordinateSystemFromText(comments->GetValue(i).c_str());
      }
    }
  }
  else // .obj
  {
    auto reader = vtkSmartPointer<vtkOBJReader>::New();
    reader->SetFileName(fileName.c_str());
    RunReader(reader, fileName, this);
    polyData = reader->GetOutput();
    marking = CoordinateSystemFromText(reader->GetComment());
  }

  if (polyData == nullptr || polyData->GetNumberOfPoints() == 0)
  {
    cfThrowMacro(fileName << ": no points in the file (empty, truncated or not a " << ext << " mesh)");
  }
  m_FileHasCoordinateSystem = marking >= 0;
  m_FileCoordinateSystem =
    marking < 0 ? m_DefaultCoordinateSystem : (marking == 1 ? CoordinateSystem::RAS : CoordinateSystem::LPS);

  if (m_FileCoordinateSystem == CoordinateSystem::RAS)
  {
    // vtkTransformPolyDataFilter also turns normal and vector arrays, which a plain negation of the points
    // would leave pointing the wrong way.
    auto rasToLps = vtkSmartPointer<vtkTransform>::New();
    rasToLps->Scale(-1.0, -1.0, 1.0);
    auto transform = vtkSmartPointer<vtkTransformPolyDataFilter>::New();
    transform->SetTransform(rasToLps);
    transform->SetInputData(polyData);
    transform->Update();
    polyData = transform->GetOutput();
  }
  this->UpdateProgress(0.85f);

  m_NumberOfNonTriangleCells = polyData->GetNumberOfStrips();
  if (vtkCellArray * polys = polyData->GetPolys())
  {
    for (vtkIdType c = 0; c < polys->GetNumberOfCells(); ++c)
    {
      m_NumberOfNonTriangleCells += polys->GetCellSize(c) != 3;
    }
  }
  TriangleMesh::Pointer mesh;
  try
  {
    mesh = PolyDataToTriangleMesh(polyData, true);
  }
  catch (const itk::ExceptionObject & e)
  {
    cfThrowMacro(fileName << ": " << e.GetDescription());
  }
  catch (const std::bad_alloc &)
  {
    cfThrowMacro(fileName << ": out of memory converting the mesh");
  }
  mesh->Validate(fileName);
  this->CheckAndRepair(*mesh);
  // Move the arrays into the output: no copy (the converted mesh is dropped here).
  TriangleMesh * output = this->GetOutput();
  output->Initialize();
  output->SetPoints(std::move(mesh->GetPoints()));
  output->SetTriangles(std::move(mesh->GetTriangles()));
  for (const auto & array : mesh->GetPointDataArrays())
  {
    output->SetPointData(array.first, array.second.Values, array.second.Integral);
  }
  this->UpdateProgress(1.0f);
}

void
MeshFileReader::CheckAndRepair(TriangleMesh & mesh)
{
  const auto & points = mesh.GetPoints();
  for (Eigen::Index p = 0; p < points.rows(); ++p)
  {
    if (points.row(p).cwiseAbs().maxCoeff() > MaximumCoordinateMagnitude)
    {
      cfThrowMacro(m_FileName << ": point " << p << " (" << points(p, 0) << ", " << points(p, 1) << ", " << points(p, 2)
                              << ") lies beyond +-" << MaximumCoordinateMagnitude << " mm: damaged coordinates");
    }
  }
  const Eigen::Index triangles = mesh.GetNumberOfTriangles();
  const std::string  repaired = RemoveDegenerateTriangles(mesh);
  if (mesh.GetNumberOfTriangles() == 0)
  {
    cfThrowMacro(m_FileName << ": all " << triangles << " triangles are degenerate (a repeated vertex) or repeats");
  }
  if (!repaired.empty())
  {
    this->Warn(m_FileName + ": " + repaired);
  }
  const Eigen::RowVector3d extent = points.colwise().maxCoeff() - points.colwise().minCoeff();
  if (extent.maxCoeff() == 0.0)
  {
    cfThrowMacro(m_FileName << ": all " << points.rows() << " points are at the same position");
  }
  if (ComputeSurfaceArea(mesh) == 0.0)
  {
    cfThrowMacro(m_FileName << ": the mesh has zero area (every triangle has collinear corners)");
  }
  if (extent.maxCoeff() > m_MaximumPlausibleExtent)
  {
    std::ostringstream warning;
    warning << m_FileName << ": the mesh is " << extent.maxCoeff() << " mm across, larger than any head ("
            << m_MaximumPlausibleExtent << " mm): are its units millimetres?";
    this->Warn(warning.str());
  }
}

void
MeshFileReader::Warn(const std::string & warning)
{
  m_Warnings.push_back(warning);
  itkWarningMacro(<< warning);
}

void
MeshFileReader::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << m_FileName << '\n';
  os << indent << "DefaultCoordinateSystem: " << m_DefaultCoordinateSystem << '\n';
  os << indent << "FileCoordinateSystem: " << m_FileCoordinateSystem << '\n';
  os << indent << "FileHasCoordinateSystem: " << (m_FileHasCoordinateSystem ? "true" : "false") << '\n';
  os << indent << "NumberOfNonTriangleCells: " << m_NumberOfNonTriangleCells << '\n';
  os << indent << "MaximumPlausibleExtent: " << m_MaximumPlausibleExtent << '\n';
  os << indent << "Warnings: " << m_Warnings.size() << '\n';
}
} // namespace cf
