#ifndef cfPlaneClipMeshFilter_h
#define cfPlaneClipMeshFilter_h

#include "cfTriangleMeshToTriangleMeshFilter.h"

#include "itkPoint.h"
#include "itkVector.h"

namespace cf
{
/** \class PlaneClipMeshFilter
 * \brief Keeps the part of a mesh that lies on the side of a plane its normal points to ("above").
 *
 * Triangles crossing the plane are cut exactly (vtkClipPolyData), so the border of the result lies in the
 * plane. The plane is given by a point and a normal in physical LPS mm; e.g. origin (0, 0, z) and normal
 * (0, 0, 1) keep what is superior to z. Used to keep the face above the neck. An all-zero normal is an error.
 * \ingroup CranioFaceSurface
 */
class PlaneClipMeshFilter : public TriangleMeshToTriangleMeshFilter
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(PlaneClipMeshFilter);

  using Self = PlaneClipMeshFilter;
  using Superclass = TriangleMeshToTriangleMeshFilter;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(PlaneClipMeshFilter, TriangleMeshToTriangleMeshFilter);

  using PointType = itk::Point<double, 3>;
  using VectorType = itk::Vector<double, 3>;

  itkSetMacro(PlaneOrigin, PointType);
  itkGetConstMacro(PlaneOrigin, PointType);
  /** Points toward the part that is kept; need not be unit length. (0, 0, 1) by default. */
  itkSetMacro(PlaneNormal, VectorType);
  itkGetConstMacro(PlaneNormal, VectorType);

protected:
  PlaneClipMeshFilter();
  ~PlaneClipMeshFilter() override = default;
  void
  GenerateData() override;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  PointType  m_PlaneOrigin;
  VectorType m_PlaneNormal;
};
} // namespace cf

#endif
