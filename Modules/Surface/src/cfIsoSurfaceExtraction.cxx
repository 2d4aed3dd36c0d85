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

#include <cstdint>
#include <cstring>

#ifdef __linux__
#  include <sys/mman.h>
#endif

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

// The output arrays (tens of MB) are written once, right after allocation: their first-touch page faults
// cost more than the copy itself (Documentation/CraniofacialSurfaces.md, "Memory and speed"). Where transparent
// huge pages are opt-in, ask for them: 512 times fewer faults.
void
AdviseHugePages(void * data, size_t bytes)
{
#ifdef __linux__
  constexpr std::uintptr_t huge = 2u << 20;
  const auto               begin = (reinterpret_cast<std::uintptr_t>(data) + huge - 1) & ~(huge - 1);
  const auto               end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(huge - 1);
  if (end > begin)
  {
    madvise(reinterpret_cast<void *>(begin), end - begin, MADV_HUGEPAGE); // a hint: failure changes nothing
  }
#else
  (void)data;
  (void)bytes;
#endif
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
  AdviseHugePages(pts.data(), sizeof(double) * 3 * static_cast<size_t>(n));
  const Eigen::Matrix3d    mt = indexToPhysical.transpose();
  const Eigen::RowVector3d o = firstVoxel.transpose();
  vtkDataArray *           coords = pd->GetPoints()->GetData();
  auto                     mapRows = [&](auto && ijk) {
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
  AdviseHugePages(tri.data(), sizeof(TriangleMesh::IndexType) * 3 * static_cast<size_t>(f));
  // In index space flying edges already orders triangles with normals toward lower values (checked by
  // cfIsoSurfaceMeshFilterGTest); a mirroring index-to-physical map (det < 0) reverses that orientation.
  // Copied in parallel blocks: the page faults of the fresh array then spread over the threads too.
  const bool flip = indexToPhysical.determinant() < 0;
  auto       copyTriangles = [&](const auto * conn) {
    vtkSMPTools::For(0, f, [&](vtkIdType begin, vtkIdType end) {
      TriangleMesh::IndexType * dst = tri.data() + 3 * begin;
      const auto *              src = conn + 3 * begin;
      for (vtkIdType t = begin; t < end; ++t, dst += 3, src += 3)
      {
        dst[0] = src[0];
        dst[1] = src[flip ? 2 : 1];
        dst[2] = src[flip ? 1 : 2];
      }
    });
  };
  if (polys->IsStorage64Bit())
  {
    copyTriangles(polys->GetConnectivityArray64()->GetPointer(0));
  }
  else
  {
    copyTriangles(polys->GetConnectivityArray32()->GetPointer(0));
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
