#ifndef cfWindowedSincSmoothMeshFilter_h
#define cfWindowedSincSmoothMeshFilter_h

#include "cfTriangleMeshToTriangleMeshFilter.h"

namespace cf
{
/** \class WindowedSincSmoothMeshFilter
 * \brief Light smoothing that does not shrink the surface: VTK's windowed-sinc (Taubin-like) filter.
 *
 * Unlike Laplacian smoothing, a windowed-sinc low-pass keeps the enclosed volume (the tests check < 0.5%
 * change on a noisy sphere), which matters because soft-tissue depths are measured between surfaces.
 * Topology and vertex order are unchanged. Coordinates are normalised while filtering so the pass band does
 * not depend on the object's size. NumberOfIterations = 0 copies the input.
 * \ingroup CranioFaceSurface
 */
class WindowedSincSmoothMeshFilter : public TriangleMeshToTriangleMeshFilter
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(WindowedSincSmoothMeshFilter);

  using Self = WindowedSincSmoothMeshFilter;
  using Superclass = TriangleMeshToTriangleMeshFilter;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(WindowedSincSmoothMeshFilter, TriangleMeshToTriangleMeshFilter);

  /** Order of the filter (VTK's iterations); 15 by default, 0 disables smoothing. */
  itkSetMacro(NumberOfIterations, unsigned int);
  itkGetConstMacro(NumberOfIterations, unsigned int);

  /** Pass band in (0, 2); smaller smooths more. 0.1 by default. */
  itkSetMacro(PassBand, double);
  itkGetConstMacro(PassBand, double);

  /** Whether boundary vertices move too (off by default, so cut edges stay where they were cut). */
  itkSetMacro(BoundarySmoothing, bool);
  itkGetConstMacro(BoundarySmoothing, bool);
  itkBooleanMacro(BoundarySmoothing);

protected:
  WindowedSincSmoothMeshFilter() = default;
  ~WindowedSincSmoothMeshFilter() override = default;
  void
  GenerateData() override;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  unsigned int m_NumberOfIterations{ 15 };
  double       m_PassBand{ 0.1 };
  bool         m_BoundarySmoothing{ false };
};
} // namespace cf

#endif
