#ifndef cfTemplateResolutionRemeshFilter_h
#define cfTemplateResolutionRemeshFilter_h

#include "cfTriangleMeshToTriangleMeshFilter.h"

namespace cf
{
/** \class TemplateResolutionRemeshFilter
 * \brief Remeshes a surface (e.g. a full-resolution CT iso-surface) to a template of a given vertex count, with
 * near-isotropic triangles whose vertices lie on the surface.
 *
 * Steps: an optional windowed-sinc smoothing of the input (a CT iso-surface has voxel terraces that would otherwise
 * show at every template vertex; the smoothed input is the *reference surface*); linear subdivision when the input
 * has fewer than twice the wanted vertices; quadric decimation to about TargetNumberOfPoints, retried with slightly
 * different targets until the result is edge-manifold and has no more boundary than the input (fins — triangles
 * hanging off an edge used three times — are dropped first); when every try pinches a thin part (thinner than the
 * template's edges) into a non-manifold edge, the pinched vertices are split so that each sheet has its own and the
 * few holes left where fins were dropped are closed. Then IsotropicIterations rounds of isotropic remeshing (Botsch &
 * Kobbelt 2004): edges longer than 4/3 L split, edges shorter than 4/5 L collapsed onto an end where the topology
 * allows it, flips, two rounds of relaxation; L is the edge length of equilateral triangles covering the surface
 * with the wanted count. Then the exact count (the shortest edges collapsed or the longest split), and
 * RelaxationIterations rounds of (edge flips that raise the smaller minimum angle of the two triangles, tangential
 * smoothing of the vertices towards the centroid of their neighbours, boundary vertices along their boundary,
 * closest-point projection onto the reference surface). A move that would turn a triangle over is undone. The mesh
 * stays manifold and closed where the input is; the vertex count is TargetNumberOfPoints (within
 * VertexCountTolerance when the isotropic rounds are off).
 *
 * The output has no point data (the input's arrays do not map onto new vertices). Errors name the input
 * (SetInputName): an empty mesh, a target below 4 vertices.
 * \ingroup CranioFaceSurface
 */
class TemplateResolutionRemeshFilter : public TriangleMeshToTriangleMeshFilter
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(TemplateResolutionRemeshFilter);

  using Self = TemplateResolutionRemeshFilter;
  using Superclass = TriangleMeshToTriangleMeshFilter;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(TemplateResolutionRemeshFilter, TriangleMeshToTriangleMeshFilter);

  /** Wanted number of vertices (required, ≥ 4). */
  itkSetMacro(TargetNumberOfPoints, TriangleMesh::IndexType);
  itkGetConstMacro(TargetNumberOfPoints, TriangleMesh::IndexType);

  /** Accepted relative deviation from the target; 0.03 by default. */
  itkSetMacro(VertexCountTolerance, double);
  itkGetConstMacro(VertexCountTolerance, double);

  /** Windowed-sinc iterations on the input before remeshing (0 = none: the vertices lie on the input itself). */
  itkSetMacro(SmoothingIterations, unsigned int);
  itkGetConstMacro(SmoothingIterations, unsigned int);

  /** Pass band of that smoothing, in (0, 2); smaller smooths more. */
  itkSetMacro(SmoothingPassBand, double);
  itkGetConstMacro(SmoothingPassBand, double);

  /** Rounds of isotropic remeshing after the decimation (split long edges, collapse short ones, flip, relax,
   * project; the target edge length follows the vertex count); 0 = none (quadric decimation leaves large
   * triangles on flat parts and slivers at creases). */
  itkSetMacro(IsotropicIterations, unsigned int);
  itkGetConstMacro(IsotropicIterations, unsigned int);

  /** Rounds of flips, tangential smoothing and projection after the decimation. */
  itkSetMacro(RelaxationIterations, unsigned int);
  itkGetConstMacro(RelaxationIterations, unsigned int);

  /** The smoothed input that the output's vertices lie on, valid after Update(). */
  const TriangleMesh *
  GetReferenceSurface() const
  {
    return m_ReferenceSurface;
  }

protected:
  TemplateResolutionRemeshFilter() = default;
  ~TemplateResolutionRemeshFilter() override = default;
  void
  GenerateData() override;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  TriangleMesh::IndexType m_TargetNumberOfPoints{ 0 };
  double                  m_VertexCountTolerance{ 0.03 };
  unsigned int            m_SmoothingIterations{ 15 };
  unsigned int            m_IsotropicIterations{ 12 };
  double                  m_SmoothingPassBand{ 0.05 };
  unsigned int            m_RelaxationIterations{ 15 };
  TriangleMesh::Pointer   m_ReferenceSurface;
};
} // namespace cf

#endif
