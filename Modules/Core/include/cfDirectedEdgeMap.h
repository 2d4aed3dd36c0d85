#ifndef cfDirectedEdgeMap_h
#define cfDirectedEdgeMap_h

#include "cfTriangleMesh.h"

#include <unordered_map>

namespace cf
{
/** \class DirectedEdgeMap
 * \brief Which triangle holds each directed edge of a triangle mesh, kept up to date through edge flips: what the
 * clean-ups that flip edges (the phantom's sliver removal, the template remesher) and the neighbour look-ups beside
 * them share.
 *
 * Triangle (a, b, c) holds the directed edges a -> b, b -> c and c -> a; on a consistently oriented surface the
 * triangle across a -> b is the holder of b -> a, and an edge is open where that holder is missing. Where several
 * triangles hold the same directed edge (an inconsistent or non-manifold mesh), the last one counts. Vertex indices
 * must fit in 32 bits.
 * \ingroup CranioFaceCore */
class DirectedEdgeMap
{
public:
  using IndexType = TriangleMesh::IndexType;
  using TriangleArrayType = TriangleMesh::TriangleArrayType;

  explicit DirectedEdgeMap(const TriangleArrayType & triangles);

  /** The triangle holding a -> b, or -1. */
  IndexType
  Holder(IndexType a, IndexType b) const
  {
    const auto it = m_Holder.find(Key(a, b));
    return it == m_Holder.end() ? -1 : it->second;
  }
  bool
  Contains(IndexType a, IndexType b) const
  {
    return m_Holder.count(Key(a, b)) != 0;
  }

  /** Whether edge k of triangle f (a = t(f, k) -> b = t(f, k + 1), c the third vertex) can be flipped: the triangle
   * g across it exists and is not f, and its vertex d off the edge is neither c nor joined to c already (the flip
   * would make that edge twice). Sets g and d when it can. */
  bool
  FlipCandidate(const TriangleArrayType & t, IndexType f, int k, IndexType & g, IndexType & d) const;

  /** Flips edge k of triangle f (a -> b, third vertex c) with the triangle g across it (third vertex d): f becomes
   * (c, a, d) and g (c, d, b), and the map follows. */
  void
  Flip(TriangleArrayType & t, IndexType f, int k, IndexType g, IndexType d);

private:
  static std::uint64_t
  Key(IndexType a, IndexType b)
  {
    return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint64_t>(b);
  }
  void
  Erase(const TriangleArrayType & t, IndexType f);
  void
  Insert(const TriangleArrayType & t, IndexType f);

  std::unordered_map<std::uint64_t, IndexType> m_Holder;
};
} // namespace cf

#endif
