#ifndef cfTriangleMeshPointLocator_h
#define cfTriangleMeshPointLocator_h

// Debian's ITK 5.2 bundles an unmangled Eigen 3.3.9 (itkeigen) that its transforms include; the system
// Eigen 3.4 modules must come first so that one Eigen version is used throughout.
#include <Eigen/Dense>
#include <Eigen/Sparse>

#include "cfTriangleMesh.h"

#include "itkObject.h"
#include "itkObjectFactory.h"

#include <cstdint>
#include <limits>
#include <vector>

namespace cf
{
/** \class TriangleMeshPointLocator
 * \brief Exact closest point on a triangle mesh (on the triangles, not the vertices), thread-safe.
 *
 * A bounding-volume hierarchy (median split on the longest axis, 4 triangles per leaf) over the triangles,
 * queried nearest-child-first with pruning by box distance. Why our own tree rather than
 * vtkStaticCellLocator: on the same 400k-triangle surface with queries within 3 mm of it, this tree answers
 * several times more queries per second on one thread (figures in
 * Testing/Benchmarks/Registration/cfClosestPointBenchmark.cxx and Modules/Registration/README.md), needs no
 * per-thread vtkGenericCell and returns the barycentric coordinates and the closest feature (face, edge or
 * vertex) the registration needs to spread residuals and to reject pairs on an open boundary.
 *
 * Queries are const and may run concurrently; FindClosestPoints parallelises over queries with ITK's thread
 * pool, each result written to its own slot, so results do not depend on the thread count.
 * \ingroup CranioFaceRegistration
 */
class TriangleMeshPointLocator : public itk::Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(TriangleMeshPointLocator);

  using Self = TriangleMeshPointLocator;
  using Superclass = itk::Object;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(TriangleMeshPointLocator, Object);

  using IndexType = TriangleMesh::IndexType;
  using PointArrayType = TriangleMesh::PointArrayType;
  using TriangleArrayType = TriangleMesh::TriangleArrayType;

  /** The closest point of a query. Barycentric weights refer to the triangle's vertices in order; on an
   * edge or vertex some weights are exactly zero. OnBoundary: the closest feature is an edge used by one
   * triangle or a vertex on such an edge (only when built with boundary detection). */
  struct Result
  {
    double    SquaredDistance{ std::numeric_limits<double>::infinity() };
    double    Point[3]{ 0, 0, 0 };
    double    Barycentric[3]{ 0, 0, 0 };
    IndexType Triangle{ -1 };
    bool      OnBoundary{ false };
    bool
    Found() const
    {
      return Triangle >= 0;
    }
  };

  /** Builds the tree over the mesh's triangles (copies the geometry). `detectBoundary` marks the open-boundary
   * edges and vertices so that results report OnBoundary. Throws when the mesh has no triangle. */
  void
  Build(const PointArrayType & points, const TriangleArrayType & triangles, bool detectBoundary = false);
  void
  Build(const TriangleMesh & mesh, bool detectBoundary = false);

  /** Moves the vertices of the mesh the tree was built on (same triangles) and refits the boxes bottom-up instead of
   * rebuilding: the registration deforms its template at every cost evaluation, and a refit costs a fraction of a
   * build (no sorting). The tree stays exact; only its balance may degrade under large deformations. */
  void
  UpdatePoints(const PointArrayType & points);

  /** Closest point to x among points closer than maximumDistance (infinite: always found for a built tree). */
  void
  FindClosestPoint(const double x[3], Result & result,
                   double maximumDistance = std::numeric_limits<double>::infinity()) const;

  /** All rows of `queries`, in parallel; results[i] belongs to row i. */
  void
  FindClosestPoints(const PointArrayType & queries, std::vector<Result> & results,
                    double maximumDistance = std::numeric_limits<double>::infinity()) const;

  /** Replaces the normals the compatible queries test (one unit row per triangle, in the mesh's order) until the next
   * Build or UpdatePoints, which restore the triangles' own. For a noisy surface (a CT iso-surface, whose facets
   * scatter around the true orientation) smoothed normals keep the compatible subset free of holes. */
  void
  SetOrientationNormals(const PointArrayType & normals);

  /** An angle (radians) per triangle, in the mesh's order, added to every compatible query's angle for that triangle
   * (0 after Build; kept by UpdatePoints): where a surface is sharp (a crease, the rim of a thin plate) its normal is
   * only known within the spread of the faces around it. */
  void
  SetOrientationTolerances(const std::vector<double> & angles);

  /** Closest point to x on the triangles whose normal m makes an angle below maximumAngle (radians) + the triangle's
   * tolerance with `normal` (orientation compatibility: an outer surface never pairs with an inner one). The search
   * is exact over that subset: the box pruning still holds because a box's distance bounds every triangle in it. A
   * zero `normal` (a vertex used by no triangle) or an angle of π or more disables the test for that query. */
  void
  FindClosestCompatiblePoint(const double x[3], const double normal[3], double maximumAngle, Result & result,
                             double maximumDistance = std::numeric_limits<double>::infinity()) const;

  /** All rows of `queries` with the unit normals and angles of the same rows, in parallel; results[i] belongs to
   * row i. */
  void
  FindClosestCompatiblePoints(const PointArrayType & queries, const PointArrayType & normals,
                              const std::vector<double> & maximumAngles, std::vector<Result> & results,
                              double maximumDistance = std::numeric_limits<double>::infinity()) const;

  /** Whether the segment from `a` to `b` meets a triangle (either side; a touch at an end point counts). */
  bool
  IntersectsSegment(const double a[3], const double b[3]) const;

  /** Number of triangles the segment from `a` to `b` meets: its parity says whether `a` is inside a closed mesh when
   * `b` is outside it (a ray through an edge or a vertex can count twice; a direction in no symmetry plane keeps that
   * rare). */
  int
  CountSegmentCrossings(const double a[3], const double b[3]) const;

  /** IntersectsSegment for the rows of `from` and `to`, in parallel; hits[i] belongs to row i. */
  void
  IntersectSegments(const PointArrayType & from, const PointArrayType & to, std::vector<char> & hits) const;

  IndexType
  GetNumberOfTriangles() const
  {
    return static_cast<IndexType>(m_Triangles.size() / 3);
  }
  /** Unit normal of a triangle (right-hand rule), zero for a degenerate one. */
  void
  GetTriangleNormal(IndexType triangle, double normal[3]) const;

  itkGetConstMacro(NumberOfThreads, unsigned int);
  /** 0 = ITK's global default. */
  itkSetMacro(NumberOfThreads, unsigned int);

protected:
  TriangleMeshPointLocator() = default;
  ~TriangleMeshPointLocator() override = default;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  struct Node
  {
    float        Min[3];
    float        Max[3];
    std::int32_t Start; // leaf: first triangle in m_Order; inner: index of the right child (left = this + 1)
    std::int32_t Count; // leaf: number of triangles; inner: 0
  };
  void
  FitNode(std::int32_t index);
  void
  ComputeNormals();
  void
  Search(const double x[3], const double * normal, double maximumAngle, Result & result, double maximumDistance) const;
  std::int32_t
  BuildNode(std::int32_t begin, std::int32_t end, std::vector<float> & centroids, int depth, std::vector<Node> & nodes,
            std::int32_t base, bool parallel);

  std::vector<double>       m_Points;    // 3 per vertex
  std::vector<IndexType>    m_Triangles; // 3 per triangle, in tree order
  std::vector<IndexType>    m_Order;     // tree order -> original triangle id
  std::vector<std::int32_t> m_Slot;      // original triangle id -> tree order
  std::vector<std::uint8_t> m_Boundary;  // per triangle in tree order: bit k = edge (k, k+1) open, bit 3+k = vertex k
  std::vector<float>        m_Normals;   // 3 per triangle in tree order: unit normal tested by compatible queries
  std::vector<float>        m_Tolerance; // 3 per triangle in tree order: angle, cos, sin (empty: no tolerances)
  std::vector<Node>         m_Nodes;
  unsigned int              m_NumberOfThreads{ 0 };
};
} // namespace cf

#endif
