#include "cfIsoSurfaceExtraction.h"

#include "cfMacro.h"

#include <Eigen/LU>

#include <vtkCallbackCommand.h>
#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkIdTypeArray.h>
#include <vtkImageData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSMPTools.h>
#include <vtkSmartPointer.h>

#include <cstring>

namespace cf
{
namespace
{
void
ForwardProgress(vtkObject * caller, unsigned long, void * clientData, void *)
{
  const auto * f = static_cast<const std::function<void(double)> *>(clientData);
  (*f)(0.9 * static_cast<vtkAlgorithm *>(caller)->GetProgress());
}
} // namespace

void
ExtractIsoSurface(vtkImageData * indexSpaceImage, double isoValue, const Eigen::Matrix3d & indexToPhysical,
                  const Eigen::Vector3d & firstVoxel, TriangleMesh & mesh, const std::function<void(double)> & progress)
{
  if (indexSpaceImage == nullptr)
  {
    cfThrowMacro("no image to contour");
  }
  auto fe = vtkSmartPointer<vtkFlyingEdges3D>::New();
  fe->SetInputData(indexSpaceImage);
  fe->SetNumberOfContours(1);
  fe->SetValue(0, isoValue);
  fe->ComputeNormalsOff();
  fe->ComputeGradientsOff();
  fe->ComputeScalarsOff();
  fe->InterpolateAttributesOff();
  auto observer = vtkSmartPointer<vtkCallbackCommand>::New();
  if (progress)
  {
    observer->SetCallback(ForwardProgress);
    observer->SetClientData(const_cast<std::function<void(double)> *>(&progress));
    fe->AddObserver(vtkCommand::ProgressEvent, observer);
  }
  fe->Update();
  vtkPolyData * pd = fe->GetOutput();

  mesh.Initialize();
  const vtkIdType n = pd->GetNumberOfPoints();
  vtkCellArray *  polys = pd->GetPolys();
  const vtkIdType f = polys != nullptr ? polys->GetNumberOfCells() : 0;
  if (n == 0 || f == 0)
  {
    if (progress)
    {
      progress(1.0);
    }
    return; // no surface at this value: an empty mesh, for the caller to judge
  }

  // Index space -> physical space in one affine map over the contiguous point array.
  TriangleMesh::PointArrayType pts(n, 3);
  const Eigen::Matrix3d        mt = indexToPhysical.transpose();
  const Eigen::RowVector3d     o = firstVoxel.transpose();
  vtkDataArray *               coords = pd->GetPoints()->GetData();
  auto                         mapRows = [&](auto && ijk) {
    vtkSMPTools::For(0, n, [&](vtkIdType begin, vtkIdType end) {
      pts.middleRows(begin, end - begin) =
        (ijk.middleRows(begin, end - begin).template cast<double>() * mt).rowwise() + o;
    });
  };
  if (auto * fl = vtkFloatArray::SafeDownCast(coords))
  {
    mapRows(Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>>(fl->GetPointer(0), n, 3));
  }
  else if (auto * d = vtkDoubleArray::SafeDownCast(coords))
  {
    mapRows(Eigen::Map<const TriangleMesh::PointArrayType>(d->GetPointer(0), n, 3));
  }
  else
  {
    cfThrowMacro("flying edges returned points of an unexpected type " << coords->GetDataTypeAsString());
  }

  // Flying edges emits only triangles, so its connectivity array is exactly F×3.
  TriangleMesh::TriangleArrayType tri(f, 3);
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
  // In index space flying edges already orders triangles with normals toward lower values (checked by
  // cfIsoSurfaceMeshFilterGTest); a mirroring index-to-physical map (det < 0) reverses that orientation.
  const bool flip = indexToPhysical.determinant() < 0;
  if (flip)
  {
    tri.col(1).swap(tri.col(2));
  }
  fe = nullptr; // free VTK's copy before the caller goes on
  mesh.SetPoints(std::move(pts));
  mesh.SetTriangles(std::move(tri));
  mesh.Modified();
  if (progress)
  {
    progress(1.0);
  }
}
} // namespace cf
