#include "cfVTKMeshBridge.h"

#include "cfMacro.h"

#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkIntArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkTriangleFilter.h>

#include <cstring>
#include <type_traits>

namespace cf
{
static_assert(sizeof(vtkIdType) == sizeof(TriangleMesh::IndexType),
              "TriangleMesh indices are laid out like VTK's 64-bit connectivity array");

vtkSmartPointer<vtkPolyData>
TriangleMeshToPolyData(const TriangleMesh & mesh)
{
  const auto n = static_cast<vtkIdType>(mesh.GetNumberOfPoints());
  const auto f = static_cast<vtkIdType>(mesh.GetNumberOfTriangles());

  auto coords = vtkSmartPointer<vtkDoubleArray>::New();
  coords->SetNumberOfComponents(3);
  coords->SetNumberOfTuples(n);
  if (n > 0) // memcpy from an empty matrix's null data is undefined, even of 0 bytes
  {
    std::memcpy(coords->GetPointer(0), mesh.GetPoints().data(), sizeof(double) * 3 * static_cast<size_t>(n));
  }
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetData(coords);

  auto offsets = vtkSmartPointer<vtkIdTypeArray>::New();
  offsets->SetNumberOfValues(f + 1);
  for (vtkIdType i = 0; i <= f; ++i)
  {
    offsets->SetValue(i, 3 * i);
  }
  auto connectivity = vtkSmartPointer<vtkIdTypeArray>::New();
  connectivity->SetNumberOfValues(3 * f);
  if (f > 0) // none in a line mesh: memcpy from null data is undefined, as above
  {
    std::memcpy(
      connectivity->GetPointer(0), mesh.GetTriangles().data(), sizeof(vtkIdType) * 3 * static_cast<size_t>(f));
  }
  auto polys = vtkSmartPointer<vtkCellArray>::New();
  polys->SetData(offsets, connectivity);

  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(points);
  pd->SetPolys(polys);
  for (const auto & kv : mesh.GetPointDataArrays())
  {
    const auto &                  values = kv.second.Values;
    vtkSmartPointer<vtkDataArray> array;
    if (kv.second.Integral)
    {
      array = vtkSmartPointer<vtkIntArray>::New();
    }
    else
    {
      array = vtkSmartPointer<vtkDoubleArray>::New();
    }
    array->SetName(kv.first.c_str());
    array->SetNumberOfComponents(static_cast<int>(values.cols()));
    array->SetNumberOfTuples(n);
    for (vtkIdType i = 0; i < n; ++i)
    {
      for (int c = 0; c < values.cols(); ++c)
      {
        array->SetComponent(i, c, values(i, c));
      }
    }
    pd->GetPointData()->AddArray(array);
  }
  return pd;
}

vtkSmartPointer<vtkPolyData>
LineMeshToPolyData(const TriangleMesh & points, const LineCellArray & lines)
{
  if (lines.rows() > 0 && (lines.minCoeff() < 0 || lines.maxCoeff() >= points.GetNumberOfPoints()))
  {
    cfThrowMacro("line mesh: a line refers to a point index outside [0, " << points.GetNumberOfPoints() << ")");
  }
  vtkSmartPointer<vtkPolyData> pd = TriangleMeshToPolyData(points);
  auto                         cells = vtkSmartPointer<vtkCellArray>::New();
  for (Eigen::Index i = 0; i < lines.rows(); ++i)
  {
    const vtkIdType ids[2] = { lines(i, 0), lines(i, 1) };
    cells->InsertNextCell(2, ids);
  }
  pd->SetPolys(vtkSmartPointer<vtkCellArray>::New());
  pd->SetLines(cells);
  return pd;
}

TriangleMesh::Pointer
PolyDataToTriangleMesh(vtkPolyData * input, bool triangulate)
{
  if (input == nullptr)
  {
    cfThrowMacro("no polygonal data to convert");
  }
  vtkSmartPointer<vtkPolyData> pd = input;
  const bool                   onlyTriangles = input->GetNumberOfStrips() == 0 &&
                             (input->GetPolys()->GetNumberOfCells() == 0 || input->GetPolys()->IsHomogeneous() == 3);
  if (!onlyTriangles)
  {
    if (!triangulate)
    {
      cfThrowMacro("the mesh has polygons that are not triangles (or triangle strips)");
    }
    auto tf = vtkSmartPointer<vtkTriangleFilter>::New();
    tf->SetInputData(input);
    tf->PassVertsOff();
    tf->PassLinesOff();
    tf->Update();
    pd = tf->GetOutput();
  }

  auto                         mesh = TriangleMesh::New();
  const vtkIdType              n = pd->GetNumberOfPoints();
  TriangleMesh::PointArrayType pts(n, 3);
  if (n > 0)
  {
    vtkDataArray * coords = pd->GetPoints()->GetData();
    if (auto * d = vtkDoubleArray::SafeDownCast(coords))
    {
      std::memcpy(pts.data(), d->GetPointer(0), sizeof(double) * 3 * static_cast<size_t>(n));
    }
    else if (auto * fl = vtkFloatArray::SafeDownCast(coords))
    {
      pts = Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>>(fl->GetPointer(0), n, 3)
              .cast<double>();
    }
    else
    {
      for (vtkIdType i = 0; i < n; ++i)
      {
        double x[3];
        coords->GetTuple(i, x);
        pts.row(i) << x[0], x[1], x[2];
      }
    }
  }
  vtkCellArray *                  polys = pd->GetPolys();
  const vtkIdType                 f = polys->GetNumberOfCells();
  TriangleMesh::TriangleArrayType tri(f, 3);
  if (f > 0)
  {
    // Only triangles remain, so the connectivity array is exactly F×3 (a, b, c per row).
    if (polys->IsStorage64Bit())
    {
      std::memcpy(
        tri.data(), polys->GetConnectivityArray64()->GetPointer(0), sizeof(vtkIdType) * 3 * static_cast<size_t>(f));
    }
    else
    {
      auto * conn = polys->GetConnectivityArray32();
      for (vtkIdType i = 0; i < 3 * f; ++i)
      {
        tri.data()[i] = conn->GetValue(i);
      }
    }
  }
  mesh->SetPoints(std::move(pts));
  mesh->SetTriangles(std::move(tri));

  vtkPointData * pointData = pd->GetPointData();
  for (int a = 0; a < pointData->GetNumberOfArrays(); ++a)
  {
    vtkDataArray * array = pointData->GetArray(a); // nullptr for non-numeric arrays
    if (array == nullptr || array->GetName() == nullptr || array->GetNumberOfTuples() != n)
    {
      continue;
    }
    const int                   nc = array->GetNumberOfComponents();
    TriangleMesh::DataArrayType values(n, nc);
    for (vtkIdType i = 0; i < n; ++i)
    {
      for (int c = 0; c < nc; ++c)
      {
        values(i, c) = array->GetComponent(i, c);
      }
    }
    const int  t = array->GetDataType();
    const bool integral = t != VTK_FLOAT && t != VTK_DOUBLE;
    mesh->SetPointData(array->GetName(), std::move(values), integral);
  }
  return mesh;
}
} // namespace cf
