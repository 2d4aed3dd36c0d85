#include "cfDirectedEdgeMap.h"

namespace cf
{
DirectedEdgeMap::DirectedEdgeMap(const TriangleArrayType & triangles)
{
  m_Holder.reserve(static_cast<size_t>(3 * triangles.rows()));
  for (IndexType f = 0; f < triangles.rows(); ++f)
  {
    this->Insert(triangles, f);
  }
}

bool
DirectedEdgeMap::FlipCandidate(const TriangleArrayType & t, IndexType f, int k, IndexType & g, IndexType & d) const
{
  const IndexType a = t(f, k), b = t(f, (k + 1) % 3), c = t(f, (k + 2) % 3);
  g = this->Holder(b, a);
  if (g < 0 || g == f)
  {
    return false;
  }
  d = -1;
  for (int j = 0; j < 3; ++j)
  {
    if (t(g, j) != a && t(g, j) != b)
    {
      d = t(g, j);
    }
  }
  return d >= 0 && d != c && !this->Contains(c, d) && !this->Contains(d, c);
}

void
DirectedEdgeMap::Flip(TriangleArrayType & t, IndexType f, int k, IndexType g, IndexType d)
{
  const IndexType a = t(f, k), b = t(f, (k + 1) % 3), c = t(f, (k + 2) % 3);
  this->Erase(t, f);
  this->Erase(t, g);
  t.row(f) << c, a, d;
  t.row(g) << c, d, b;
  this->Insert(t, f);
  this->Insert(t, g);
}

void
DirectedEdgeMap::Erase(const TriangleArrayType & t, IndexType f)
{
  for (int j = 0; j < 3; ++j)
  {
    m_Holder.erase(Key(t(f, j), t(f, (j + 1) % 3)));
  }
}

void
DirectedEdgeMap::Insert(const TriangleArrayType & t, IndexType f)
{
  for (int j = 0; j < 3; ++j)
  {
    m_Holder[Key(t(f, j), t(f, (j + 1) % 3))] = f;
  }
}
} // namespace cf
