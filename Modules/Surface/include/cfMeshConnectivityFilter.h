#ifndef cfMeshConnectivityFilter_h
#define cfMeshConnectivityFilter_h

#include "cfTriangleMeshToTriangleMeshFilter.h"

namespace cf
{
/** \class MeshConnectivityFilter
 * \brief Keeps the largest connected component of a triangle mesh, or every component of at least
 * MinimumNumberOfTriangles triangles.
 *
 * Components are sets of triangles linked through shared vertices. Used to drop debris, the CT table or the
 * head-rest from a surface. The output keeps the input's point and triangle order (re-indexed), so the
 * result does not depend on the thread count. GetNumberOfComponents() reports how many components the
 * input had.
 * \ingroup CranioFaceSurface
 */
class MeshConnectivityFilter : public TriangleMeshToTriangleMeshFilter
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(MeshConnectivityFilter);

  using Self = MeshConnectivityFilter;
  using Superclass = TriangleMeshToTriangleMeshFilter;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(MeshConnectivityFilter, TriangleMeshToTriangleMeshFilter);

  enum class ModeType
  {
    LargestComponent,
    ComponentsAboveSize
  };

  /** LargestComponent (default) or ComponentsAboveSize. */
  itkSetEnumMacro(Mode, ModeType);
  itkGetEnumMacro(Mode, ModeType);

  /** In ComponentsAboveSize mode, the smallest component kept, in triangles. */
  itkSetMacro(MinimumNumberOfTriangles, TriangleMesh::IndexType);
  itkGetConstMacro(MinimumNumberOfTriangles, TriangleMesh::IndexType);

  /** Number of connected components of the last input. */
  itkGetConstMacro(NumberOfComponents, TriangleMesh::IndexType);

protected:
  MeshConnectivityFilter() = default;
  ~MeshConnectivityFilter() override = default;
  void
  GenerateData() override;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  ModeType                m_Mode{ ModeType::LargestComponent };
  TriangleMesh::IndexType m_MinimumNumberOfTriangles{ 1000 };
  TriangleMesh::IndexType m_NumberOfComponents{ 0 };
};
} // namespace cf

#endif
