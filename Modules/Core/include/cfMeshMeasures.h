#ifndef cfMeshMeasures_h
#define cfMeshMeasures_h

#include "cfTriangleMesh.h"

#include <vector>

namespace cf
{
/** Edge counts of a triangle mesh: a closed 2-manifold has no boundary and no non-manifold edges.
 * \ingroup CranioFaceCore */
struct EdgeTopology
{
  std::int64_t NumberOfEdges{ 0 };
  std::int64_t BoundaryEdges{ 0 };     ///< edges used by exactly one triangle
  std::int64_t NonManifoldEdges{ 0 };  ///< edges used by three or more triangles
  std::int64_t InconsistentEdges{ 0 }; ///< interior edges traversed in the same direction by both triangles
  bool
  IsClosedManifold() const
  {
    return NumberOfEdges > 0 && BoundaryEdges == 0 && NonManifoldEdges == 0;
  }
};

/** Counts boundary, non-manifold and orientation-inconsistent edges. */
EdgeTopology
ComputeEdgeTopology(const TriangleMesh & mesh);

/** Signed enclosed volume (divergence theorem) in mm³; positive when triangles are oriented with outward
 * normals (counter-clockwise seen from outside). Meaningful for closed meshes. */
double
ComputeEnclosedVolume(const TriangleMesh & mesh);

/** Total triangle area in mm². */
double
ComputeSurfaceArea(const TriangleMesh & mesh);

/** Unit normals per triangle (F×3), from the right-hand rule on (p0, p1, p2). */
TriangleMesh::PointArrayType
ComputeTriangleNormals(const TriangleMesh & mesh);

/** Area-weighted unit normals per vertex (N×3); zero for vertices used by no triangle. */
TriangleMesh::PointArrayType
ComputeVertexNormals(const TriangleMesh & mesh);

/** The guard of a move that must not turn a triangle over: puts back, from `before` (the same mesh's points before
 * the move), the vertices of every triangle whose normal now makes a cosine below `minimumCosine` with its normal
 * before the move, or that became degenerate, in rounds until none is left (putting one back can turn another; at
 * most 4 rounds). Triangles degenerate before the move are not judged. Returns whether anything was put back. */
bool
RestoreTurnedTriangles(TriangleMesh & mesh, const TriangleMesh::PointArrayType & before, double minimumCosine);

/** Number of points that coincide (within `tolerance` mm) with an earlier point. */
std::int64_t
CountDuplicatePoints(const TriangleMesh & mesh, double tolerance = 1e-9);

/** The points and triangles of `b` after those of `a` (b's triangles re-indexed), in one mesh; no point data. */
TriangleMesh::Pointer
AppendMeshes(const TriangleMesh & a, const TriangleMesh & b);

/** Keeps only the listed triangles and the points they use, re-indexed in their original order; point data
 * follows. The building block of connectivity and cropping filters. */
TriangleMesh::Pointer
ExtractTriangles(const TriangleMesh & mesh, const std::vector<TriangleMesh::IndexType> & triangleIds);

/** The mesh without the points no triangle uses (the others keep their order; point data follows). */
TriangleMesh::Pointer
WithoutUnusedPoints(const TriangleMesh & mesh);

/** The mesh without its "fins", the triangles quadric decimation can leave hanging off an edge of the surface
 * (that edge then has three triangles; the fin's other two edges are boundary edges): a fin's normal means nothing
 * and it makes the edge non-manifold. Returns `mesh` itself when it has none. */
TriangleMesh::Pointer
WithoutFinTriangles(const TriangleMesh::Pointer & mesh);

/** The triangles of each connected piece (triangles sharing a point are connected), pieces in the order of their
 * first triangle, triangles in mesh order. */
std::vector<std::vector<TriangleMesh::IndexType>>
ConnectedPieces(const TriangleMesh & mesh);

/** `count` (at most all) of the `candidates` (row ids into `points`) spread evenly: the first candidate, then each
 * time the candidate farthest from those taken. Deterministic; the control points of a spline over a surface. */
std::vector<TriangleMesh::IndexType>
FarthestPointSamples(const Eigen::Ref<const TriangleMesh::PointArrayType> & points,
                     const std::vector<TriangleMesh::IndexType> & candidates, size_t count);

/** Mean distance between the corresponding vertices of two meshes (the correspondence error of a fit against a known
 * truth, or how far a mesh moved); throws when the vertex counts differ or are 0. */
double
MeanVertexDistance(const TriangleMesh & a, const TriangleMesh & b);
} // namespace cf

#endif
