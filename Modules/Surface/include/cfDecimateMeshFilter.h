#ifndef cfDecimateMeshFilter_h
#define cfDecimateMeshFilter_h

#include "cfTriangleMeshToTriangleMeshFilter.h"

namespace cf
{
/** \class DecimateMeshFilter
 * \brief Reduces a triangle mesh to about TargetNumberOfPoints vertices (quadric error decimation).
 *
 * Runs vtkQuadricDecimation with volume preservation. VTK targets a triangle fraction; the filter converts
 * the vertex target into that fraction and, when the first pass misses by more than 2%, runs one corrected
 * pass from the input, so the result is usually within 2% of the target. A target of 0, or one at or
 * above the input's vertex count, copies the input. Used for the generic templates (skull ≈3.5k,
 * mandible ≈1.1k, face ≈5.8k vertices).
 * \ingroup CranioFaceSurface
 */
class DecimateMeshFilter : public TriangleMeshToTriangleMeshFilter
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(DecimateMeshFilter);

  using Self = DecimateMeshFilter;
  using Superclass = TriangleMeshToTriangleMeshFilter;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(DecimateMeshFilter, TriangleMeshToTriangleMeshFilter);

  /** Wanted number of vertices; 0 (default) disables decimation. */
  itkSetMacro(TargetNumberOfPoints, TriangleMesh::IndexType);
  itkGetConstMacro(TargetNumberOfPoints, TriangleMesh::IndexType);

protected:
  DecimateMeshFilter() = default;
  ~DecimateMeshFilter() override = default;
  void
  GenerateData() override;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  TriangleMesh::IndexType m_TargetNumberOfPoints{ 0 };
};
} // namespace cf

#endif
