#include "cfTemplateResolutionRemeshFilter.h"

#include "cfDirectedEdgeMap.h"
#include "cfMacro.h"
#include "cfMeshMeasures.h"
#include "cfVTKMeshBridge.h"
#include "cfWindowedSincSmoothMeshFilter.h"

#include "itkMultiThreaderBase.h"

#include <vtkGenericCell.h>
#include <vtkLinearSubdivisionFilter.h>
#include <vtkPolyData.h>
#include <vtkQuadricDecimation.h>
#include <vtkSmartPointer.h>
#include <vtkStaticCellLocator.h>

#include <algorithm>
#include <array>
#include <iterator>
#include <limits>
#include <cmath>
#include <numeric>
#include <unordered_map>
#include <vector>

namespace cf
{
namespace
{
using IndexType = TriangleMesh::IndexType;
using Row = Eigen::RowVector3d;

/** Directed edge a -> b as one key (vertex indices fit in 32 bits at template and CT resolutions). */
inline std::uint64_t
EdgeKey(IndexType a, IndexType b)
{
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint64_t>(b);
}

TriangleMesh::Pointer
QuadricDecimation(vtkPolyData * input, double reduction)
{
  auto q = vtkSmartPointer<vtkQuadricDecimation>::New();
  q->SetInputData(input);
  q->SetTargetReduction(std::clamp(reduction, 0.0, 0.9995));
  q->VolumePreservationOn();
  q->Update();
  return WithoutFinTriangles(WithoutUnusedPoints(*PolyDataToTriangleMesh(q->GetOutput())));
}

/** Where decimation pinched two sheets of a thin part together (an edge or a vertex shared by both), gives each
 * sheet its own copy of the shared vertices: around every vertex, the triangles are grouped by the manifold edges they
 * share, and every group but the first gets a new vertex at the same place. The copies then follow their own sheet
 * in the relaxation. */
TriangleMesh::Pointer
SplitPinchedVertices(const TriangleMesh & mesh)
{
  const auto &                           t = mesh.GetTriangles();
  std::unordered_map<std::uint64_t, int> uses;
  for (IndexType f = 0; f < t.rows(); ++f)
  {
    for (int k = 0; k < 3; ++k)
    {
      const IndexType a = t(f, k), b = t(f, (k + 1) % 3);
      ++uses[EdgeKey(std::min(a, b), std::max(a, b))];
    }
  }
  std::vector<std::vector<IndexType>> around(static_cast<size_t>(mesh.GetNumberOfPoints()));
  for (IndexType f = 0; f < t.rows(); ++f)
  {
    for (int k = 0; k < 3; ++k)
    {
      around[static_cast<size_t>(t(f, k))].push_back(f);
    }
  }
  TriangleMesh::TriangleArrayType triangles = t;
  std::vector<Row>                added;
  for (IndexType v = 0; v < static_cast<IndexType>(around.size()); ++v)
  {
    const auto &     fan = around[static_cast<size_t>(v)];
    std::vector<int> group(fan.size());
    std::iota(group.begin(), group.end(), 0);
    const auto find = [&group](int i) {
      while (group[static_cast<size_t>(i)] != i)
      {
        i = group[static_cast<size_t>(i)] = group[static_cast<size_t>(group[static_cast<size_t>(i)])];
      }
      return i;
    };
    // Two triangles of the fan are neighbours when they share an edge (v, w) that only they use.
    std::unordered_map<IndexType, std::vector<int>> byOther;
    for (size_t i = 0; i < fan.size(); ++i)
    {
      for (int k = 0; k < 3; ++k)
      {
        if (t(fan[i], k) != v)
        {
          byOther[t(fan[i], k)].push_back(static_cast<int>(i));
        }
      }
    }
    for (const auto & [w, list] : byOther)
    {
      if (list.size() == 2 && uses[EdgeKey(std::min(v, w), std::max(v, w))] == 2)
      {
        group[static_cast<size_t>(find(list[0]))] = find(list[1]);
      }
    }
    std::unordered_map<int, IndexType> copyOfGroup;
    for (size_t i = 0; i < fan.size(); ++i)
    {
      const int g = find(static_cast<int>(i));
      if (copyOfGroup.empty())
      {
        copyOfGroup[g] = v;
      }
      if (!copyOfGroup.count(g))
      {
        copyOfGroup[g] = mesh.GetNumberOfPoints() + static_cast<IndexType>(added.size());
        added.push_back(mesh.GetPoints().row(v));
      }
      for (int k = 0; k < 3; ++k)
      {
        if (t(fan[i], k) == v)
        {
          triangles(fan[i], k) = copyOfGroup[g];
        }
      }
    }
  }
  if (added.empty())
  {
    return nullptr;
  }
  TriangleMesh::PointArrayType points(mesh.GetNumberOfPoints() + static_cast<IndexType>(added.size()), 3);
  points.topRows(mesh.GetNumberOfPoints()) = mesh.GetPoints();
  for (size_t i = 0; i < added.size(); ++i)
  {
    points.row(mesh.GetNumberOfPoints() + static_cast<IndexType>(i)) = added[i];
  }
  auto out = TriangleMesh::New();
  out->SetPoints(points);
  out->SetTriangles(triangles);
  return out;
}

/** Closes the small holes (up to 12 edges) that dropping fins can leave in a surface that was closed, with a fan of
 * triangles oriented like their neighbours; returns null when there is none. */
TriangleMesh::Pointer
CloseSmallHoles(const TriangleMesh & mesh)
{
  const auto &                             t = mesh.GetTriangles();
  const DirectedEdgeMap                    edges(t);
  std::unordered_map<IndexType, IndexType> next;
  std::unordered_map<IndexType, int>       outgoing;
  for (IndexType f = 0; f < t.rows(); ++f)
  {
    for (int k = 0; k < 3; ++k)
    {
      const IndexType a = t(f, k), b = t(f, (k + 1) % 3);
      if (!edges.Contains(b, a))
      {
        next[a] = b;
        ++outgoing[a];
      }
    }
  }
  std::vector<Eigen::Matrix<IndexType, 1, 3>> added;
  std::unordered_map<IndexType, bool>         done;
  for (const auto & [start, unused] : next)
  {
    if (done[start] || outgoing[start] != 1)
    {
      continue;
    }
    std::vector<IndexType> loop{ start };
    bool                   simple = true;
    for (IndexType v = next[start]; v != start && simple; v = next.count(v) ? next[v] : start)
    {
      simple = next.count(v) && outgoing[v] == 1 && loop.size() < 12;
      loop.push_back(v);
    }
    for (const IndexType v : loop)
    {
      done[v] = true;
    }
    if (!simple || loop.size() < 3)
    {
      continue;
    }
    // A fan from a vertex none of whose diagonals is an edge already (that would make it non-manifold).
    const size_t n = loop.size();
    for (size_t r = 0; r < n; ++r)
    {
      bool free = true;
      for (size_t i = 2; i + 1 < n && free; ++i)
      {
        const IndexType a = loop[r], b = loop[(r + i) % n];
        free = !edges.Contains(a, b) && !edges.Contains(b, a);
      }
      if (free)
      {
        for (size_t i = 1; i + 1 < n; ++i)
        {
          added.emplace_back(loop[r], loop[(r + i + 1) % n], loop[(r + i) % n]);
        }
        break;
      }
    }
  }
  if (added.empty())
  {
    return nullptr;
  }
  TriangleMesh::TriangleArrayType triangles(t.rows() + static_cast<IndexType>(added.size()), 3);
  triangles.topRows(t.rows()) = t;
  for (size_t i = 0; i < added.size(); ++i)
  {
    triangles.row(t.rows() + static_cast<IndexType>(i)) = added[i];
  }
  auto out = TriangleMesh::New();
  out->SetPoints(mesh.GetPoints());
  out->SetTriangles(triangles);
  return out;
}

double
MinimumAngle(const Row & a, const Row & b, const Row & c)
{
  const auto angle = [](const Row & u, const Row & v) {
    const double nu = u.norm(), nv = v.norm();
    return nu > 0 && nv > 0 ? std::acos(std::clamp(u.dot(v) / (nu * nv), -1.0, 1.0)) : 0.0;
  };
  return std::min({ angle(b - a, c - a), angle(a - b, c - b), angle(a - c, b - c) });
}

Row
UnitNormal(const Row & a, const Row & b, const Row & c)
{
  const Row    n = (b - a).cross(c - a);
  const double l = n.norm();
  return l > 0 ? Row(n / l) : Row(Row::Zero());
}

/** One pass of edge flips: an interior edge is flipped when that raises the smaller minimum angle of its two
 * triangles, the new edge does not exist yet, no vertex drops below valence 4, the two triangles are nearly
 * coplanar (flipping across a crease would change the shape) and both new triangles face the old way; a sliver (under
 * 10°) may leave a vertex of valence 3. */
IndexType
FlipEdges(TriangleMesh & mesh)
{
  auto &                 t = mesh.GetTriangles();
  const auto &           p = mesh.GetPoints();
  DirectedEdgeMap        edges(t);
  std::vector<IndexType> valence(static_cast<size_t>(p.rows()), 0);
  for (IndexType f = 0; f < t.rows(); ++f)
  {
    for (int k = 0; k < 3; ++k)
    {
      ++valence[static_cast<size_t>(t(f, k))];
    }
  }
  const double coplanar = std::cos(35.0 * M_PI / 180.0);
  const double sliver = 10.0 * M_PI / 180.0;
  IndexType    flips = 0;
  for (IndexType f = 0; f < t.rows(); ++f)
  {
    for (int k = 0; k < 3; ++k)
    {
      const IndexType a = t(f, k), b = t(f, (k + 1) % 3), c = t(f, (k + 2) % 3);
      IndexType       g = -1, d = -1;
      if (!edges.FlipCandidate(t, f, k, g, d))
      {
        continue;
      }
      const Row    pa = p.row(a), pb = p.row(b), pc = p.row(c), pd = p.row(d);
      const Row    nf = UnitNormal(pa, pb, pc), ng = UnitNormal(pb, pa, pd);
      const double af = MinimumAngle(pa, pb, pc), ag = MinimumAngle(pb, pa, pd);
      const double before = std::min(af, ag);
      // A sliver's normal is ill-defined (decimation leaves some turned over): it is removed by a flip whatever the
      // crease, judged by its neighbour's normal alone.
      const bool      isSliver = before < sliver;
      const IndexType lowest = isSliver ? 3 : 4;
      if ((!isSliver && nf.dot(ng) < coplanar) || valence[static_cast<size_t>(a)] <= lowest ||
          valence[static_cast<size_t>(b)] <= lowest)
      {
        continue;
      }
      const double after = std::min(MinimumAngle(pc, pa, pd), MinimumAngle(pc, pd, pb));
      const Row    n = isSliver ? (af < ag ? ng : nf) : Row(nf + ng);
      if (after <= before + 1e-3 || UnitNormal(pc, pa, pd).dot(n) <= 0.0 || UnitNormal(pc, pd, pb).dot(n) <= 0.0)
      {
        continue;
      }
      edges.Flip(t, f, k, g, d);
      --valence[static_cast<size_t>(a)];
      --valence[static_cast<size_t>(b)];
      ++valence[static_cast<size_t>(c)];
      ++valence[static_cast<size_t>(d)];
      ++flips;
      break; // f changed: its other edges are looked at in the next pass
    }
  }
  mesh.Modified();
  return flips;
}

/** Closest points on the reference surface, thread-safe queries (one vtkGenericCell per chunk). */
class ReferenceSurface
{
public:
  explicit ReferenceSurface(const TriangleMesh & mesh)
    : m_PolyData(TriangleMeshToPolyData(mesh))
    , m_Normals(ComputeTriangleNormals(mesh))
  {
    m_Locator = vtkSmartPointer<vtkStaticCellLocator>::New();
    m_Locator->SetDataSet(m_PolyData);
    m_Locator->BuildLocator();
  }

  /** Moves each row of `x` to its closest reference point unless that point is farther than `maximumStep` or on a
   * reference triangle facing against `normals` (a thin part's other side); then the row keeps `fallback`. */
  void
  Project(TriangleMesh::PointArrayType & x, const TriangleMesh::PointArrayType & normals,
          const TriangleMesh::PointArrayType & fallback, double maximumStep) const
  {
    const IndexType chunk = 256;
    const IndexType chunks = (x.rows() + chunk - 1) / chunk;
    itk::MultiThreaderBase::New()->ParallelizeArray(
      0,
      static_cast<itk::SizeValueType>(chunks),
      [&](itk::SizeValueType c) {
        auto            cell = vtkSmartPointer<vtkGenericCell>::New();
        const IndexType begin = static_cast<IndexType>(c) * chunk, end = std::min(x.rows(), begin + chunk);
        for (IndexType i = begin; i < end; ++i)
        {
          double    q[3] = { x(i, 0), x(i, 1), x(i, 2) }, closest[3], d2 = 0.0;
          vtkIdType cellId = -1;
          int       subId = 0;
          m_Locator->FindClosestPoint(q, closest, cell, cellId, subId, d2);
          const bool facing =
            cellId >= 0 && (normals.row(i).squaredNorm() == 0.0 || m_Normals.row(cellId).dot(normals.row(i)) > 0.0);
          if (facing && d2 <= maximumStep * maximumStep)
          {
            x.row(i) << closest[0], closest[1], closest[2];
          }
          else
          {
            x.row(i) = fallback.row(i);
          }
        }
      },
      nullptr);
  }

private:
  vtkSmartPointer<vtkPolyData>          m_PolyData;
  TriangleMesh::PointArrayType          m_Normals;
  vtkSmartPointer<vtkStaticCellLocator> m_Locator;
};

double
MeanEdgeLength(const TriangleMesh & mesh)
{
  const auto & t = mesh.GetTriangles();
  const auto & p = mesh.GetPoints();
  double       sum = 0.0;
  for (IndexType f = 0; f < t.rows(); ++f)
  {
    for (int k = 0; k < 3; ++k)
    {
      sum += (p.row(t(f, k)) - p.row(t(f, (k + 1) % 3))).norm();
    }
  }
  return t.rows() ? sum / (3.0 * static_cast<double>(t.rows())) : 0.0;
}

/** Tangential smoothing towards the neighbours' centroid (interior vertices) or along the boundary (boundary
 * vertices, towards the midpoint of their two boundary neighbours), then projection onto the reference. */
void
RelaxVertices(TriangleMesh & mesh, const ReferenceSurface & reference, double step)
{
  const auto &          t = mesh.GetTriangles();
  auto &                p = mesh.GetPoints();
  const IndexType       n = p.rows();
  const DirectedEdgeMap edges(t);
  std::vector<Row>      interiorSum(static_cast<size_t>(n), Row::Zero()), boundarySum(interiorSum);
  std::vector<int>      interiorCount(static_cast<size_t>(n), 0), boundaryCount(interiorCount);
  for (IndexType f = 0; f < t.rows(); ++f)
  {
    for (int k = 0; k < 3; ++k)
    {
      const IndexType a = t(f, k), b = t(f, (k + 1) % 3);
      const bool      open = !edges.Contains(b, a);
      // Each interior edge is seen once per direction; a boundary edge once, so it adds both ends here.
      interiorSum[static_cast<size_t>(a)] += p.row(b);
      ++interiorCount[static_cast<size_t>(a)];
      if (open)
      {
        interiorSum[static_cast<size_t>(b)] += p.row(a);
        ++interiorCount[static_cast<size_t>(b)];
        boundarySum[static_cast<size_t>(a)] += p.row(b);
        boundarySum[static_cast<size_t>(b)] += p.row(a);
        ++boundaryCount[static_cast<size_t>(a)];
        ++boundaryCount[static_cast<size_t>(b)];
      }
    }
  }
  const TriangleMesh::PointArrayType normals = ComputeVertexNormals(mesh);
  const TriangleMesh::PointArrayType before = p;
  TriangleMesh::PointArrayType       moved = p;
  for (IndexType i = 0; i < n; ++i)
  {
    const size_t s = static_cast<size_t>(i);
    if (boundaryCount[s] == 2)
    {
      moved.row(i) += 0.5 * (boundarySum[s] / 2.0 - p.row(i));
    }
    else if (boundaryCount[s] == 0 && interiorCount[s] > 0)
    {
      Row d = interiorSum[s] / interiorCount[s] - p.row(i);
      d -= d.dot(normals.row(i)) * normals.row(i);
      moved.row(i) += 0.5 * d;
    }
  }
  reference.Project(moved, normals, before, step);

  // Undo the moves that turn a triangle over or make it degenerate.
  p = moved;
  RestoreTurnedTriangles(mesh, before, 0.2);
}

/** Undirected edges with the triangles using them. */
std::unordered_map<std::uint64_t, std::vector<IndexType>>
EdgeTriangles(const std::vector<Eigen::Matrix<IndexType, 1, 3>> & t)
{
  std::unordered_map<std::uint64_t, std::vector<IndexType>> edges;
  edges.reserve(3 * t.size());
  for (size_t f = 0; f < t.size(); ++f)
  {
    for (int k = 0; k < 3; ++k)
    {
      const IndexType a = t[f](k), b = t[f]((k + 1) % 3);
      edges[EdgeKey(std::min(a, b), std::max(a, b))].push_back(static_cast<IndexType>(f));
    }
  }
  return edges;
}

/** Splits, at their midpoint, the edges longer than `longest` (longest first; each triangle once per pass). */
size_t
SplitLongEdges(std::vector<Row> & p, std::vector<Eigen::Matrix<IndexType, 1, 3>> & t, double longest,
               size_t limit = std::numeric_limits<size_t>::max())
{
  const auto                                    edges = EdgeTriangles(t);
  std::vector<std::pair<double, std::uint64_t>> order;
  for (const auto & [key, list] : edges)
  {
    const auto   a = static_cast<IndexType>(key >> 32), b = static_cast<IndexType>(key & 0xffffffffu);
    const double l = (p[static_cast<size_t>(a)] - p[static_cast<size_t>(b)]).norm();
    if (l > longest && list.size() <= 2)
    {
      order.emplace_back(l, key);
    }
  }
  std::sort(order.begin(), order.end(), [](const auto & x, const auto & y) {
    return x.first > y.first || (x.first == y.first && x.second < y.second);
  });
  std::vector<char> touched(t.size(), 0);
  size_t            splits = 0;
  for (const auto & [l, key] : order)
  {
    if (splits == limit)
    {
      break;
    }
    const auto & list = edges.at(key);
    if (std::any_of(list.begin(), list.end(), [&](IndexType f) { return touched[static_cast<size_t>(f)] != 0; }))
    {
      continue;
    }
    const auto      u = static_cast<IndexType>(key >> 32), v = static_cast<IndexType>(key & 0xffffffffu);
    const IndexType m = static_cast<IndexType>(p.size());
    p.push_back(0.5 * (p[static_cast<size_t>(u)] + p[static_cast<size_t>(v)]));
    for (const IndexType f : list)
    {
      auto & tri = t[static_cast<size_t>(f)];
      int    k = 0;
      while (!((tri(k) == u || tri(k) == v) && (tri((k + 1) % 3) == u || tri((k + 1) % 3) == v)))
      {
        ++k;
      }
      const IndexType a = tri(k), b = tri((k + 1) % 3), c = tri((k + 2) % 3);
      tri << a, m, c;
      t.emplace_back(m, b, c);
      touched[static_cast<size_t>(f)] = 1;
      touched.push_back(1);
    }
    ++splits;
  }
  return splits;
}

/** Collapses the edges shorter than `shortest` (shortest first) where that keeps the mesh a manifold of the same
 * topology (link condition, no vertex left with fewer than 3 triangles), creates no edge longer than `longest` and
 * turns no triangle by more than 60 degrees. An edge collapses onto one of its ends (its border end when it touches
 * the border, so that border vertices stay on the border). Each vertex takes part in one collapse per pass. */
size_t
CollapseShortEdges(std::vector<Row> & p, std::vector<Eigen::Matrix<IndexType, 1, 3>> & t, double shortest,
                   double longest, size_t limit = std::numeric_limits<size_t>::max())
{
  const auto                          edges = EdgeTriangles(t);
  std::vector<char>                   border(p.size(), 0), manifold(p.size(), 1);
  std::vector<std::vector<IndexType>> around(p.size());
  for (size_t f = 0; f < t.size(); ++f)
  {
    for (int k = 0; k < 3; ++k)
    {
      around[static_cast<size_t>(t[f](k))].push_back(static_cast<IndexType>(f));
    }
  }
  for (const auto & [key, list] : edges)
  {
    const auto a = static_cast<size_t>(key >> 32), b = static_cast<size_t>(key & 0xffffffffu);
    if (list.size() == 1)
    {
      border[a] = border[b] = 1;
    }
    if (list.size() > 2)
    {
      manifold[a] = manifold[b] = 0;
    }
  }
  std::vector<std::pair<double, std::uint64_t>> order;
  for (const auto & [key, list] : edges)
  {
    const auto   a = static_cast<size_t>(key >> 32), b = static_cast<size_t>(key & 0xffffffffu);
    const double l = (p[a] - p[b]).norm();
    if (l < shortest && manifold[a] && manifold[b])
    {
      order.emplace_back(l, key);
    }
  }
  std::sort(order.begin(), order.end());
  std::vector<char> locked(p.size(), 0), removed(t.size(), 0);
  size_t            collapses = 0;
  const auto        ring = [&](IndexType v) {
    std::vector<IndexType> r;
    for (const IndexType f : around[static_cast<size_t>(v)])
    {
      if (!removed[static_cast<size_t>(f)])
      {
        for (int k = 0; k < 3; ++k)
        {
          if (t[static_cast<size_t>(f)](k) != v)
          {
            r.push_back(t[static_cast<size_t>(f)](k));
          }
        }
      }
    }
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
    return r;
  };
  const auto valence = [&](IndexType v) {
    return std::count_if(around[static_cast<size_t>(v)].begin(),
                         around[static_cast<size_t>(v)].end(),
                         [&](IndexType f) { return !removed[static_cast<size_t>(f)]; });
  };
  for (const auto & [l, key] : order)
  {
    if (collapses == limit)
    {
      break;
    }
    IndexType u = static_cast<IndexType>(key >> 32), v = static_cast<IndexType>(key & 0xffffffffu);
    if (locked[static_cast<size_t>(u)] || locked[static_cast<size_t>(v)])
    {
      continue;
    }
    const auto & shared = edges.at(key);
    const bool   borderEdge = shared.size() == 1;
    const bool   bu = border[static_cast<size_t>(u)] != 0, bv = border[static_cast<size_t>(v)] != 0;
    if (bu && bv && !borderEdge)
    {
      continue; // an interior edge between two border vertices: collapsing it would pinch the surface
    }
    if (bu && !bv)
    {
      std::swap(u, v); // u goes, v (on the border) stays
    }
    // Onto an end, which lies on the surface (a midpoint would not, and on a thin part it may not project back).
    const Row target = p[static_cast<size_t>(v)];
    // Link condition: u and v share exactly the vertices opposite the edge.
    const auto             ru = ring(u), rv = ring(v);
    std::vector<IndexType> common;
    std::set_intersection(ru.begin(), ru.end(), rv.begin(), rv.end(), std::back_inserter(common));
    if (common.size() != shared.size())
    {
      continue;
    }
    bool ok = true;
    for (const IndexType f : shared)
    {
      for (int k = 0; k < 3 && ok; ++k)
      {
        const IndexType w = t[static_cast<size_t>(f)](k);
        ok = w == u || w == v || valence(w) > (border[static_cast<size_t>(w)] ? 2 : 3);
      }
    }
    if (!ok || valence(u) + valence(v) - 2 * static_cast<long>(shared.size()) < 3)
    {
      continue;
    }
    // The triangles that move: around u or v, not on the edge.
    for (const IndexType w : { u, v })
    {
      for (const IndexType f : around[static_cast<size_t>(w)])
      {
        const auto & tri = t[static_cast<size_t>(f)];
        if (!ok || removed[static_cast<size_t>(f)] || std::find(shared.begin(), shared.end(), f) != shared.end())
        {
          continue;
        }
        std::array<Row, 3> before, after;
        for (int k = 0; k < 3; ++k)
        {
          before[static_cast<size_t>(k)] = p[static_cast<size_t>(tri(k))];
          after[static_cast<size_t>(k)] = tri(k) == u || tri(k) == v ? target : before[static_cast<size_t>(k)];
        }
        const Row nb = (before[1] - before[0]).cross(before[2] - before[0]);
        const Row na = (after[1] - after[0]).cross(after[2] - after[0]);
        // A degenerate triangle (decimation and projection leave some) has no direction to keep.
        const double scale = (before[1] - before[0]).squaredNorm() + (before[2] - before[0]).squaredNorm();
        ok = nb.norm() <= 1e-9 * scale || (na.norm() > 0.0 && na.normalized().dot(nb.normalized()) > 0.5);
        for (int k = 0; k < 3 && ok; ++k)
        {
          ok = (after[static_cast<size_t>(k)] - after[static_cast<size_t>((k + 1) % 3)]).norm() < longest;
        }
      }
    }
    if (!ok)
    {
      continue;
    }
    for (const IndexType f : shared)
    {
      removed[static_cast<size_t>(f)] = 1;
    }
    for (const IndexType f : around[static_cast<size_t>(u)])
    {
      if (!removed[static_cast<size_t>(f)])
      {
        auto & tri = t[static_cast<size_t>(f)];
        for (int k = 0; k < 3; ++k)
        {
          tri(k) = tri(k) == u ? v : tri(k);
        }
        around[static_cast<size_t>(v)].push_back(f);
      }
    }
    p[static_cast<size_t>(v)] = target;
    for (const IndexType w : ru)
    {
      locked[static_cast<size_t>(w)] = 1;
    }
    for (const IndexType w : rv)
    {
      locked[static_cast<size_t>(w)] = 1;
    }
    locked[static_cast<size_t>(u)] = locked[static_cast<size_t>(v)] = 1;
    ++collapses;
  }
  std::vector<Eigen::Matrix<IndexType, 1, 3>> kept;
  kept.reserve(t.size());
  for (size_t f = 0; f < t.size(); ++f)
  {
    if (!removed[f])
    {
      kept.push_back(t[f]);
    }
  }
  t.swap(kept);
  return collapses;
}

TriangleMesh::Pointer
ToMesh(const std::vector<Row> & p, const std::vector<Eigen::Matrix<IndexType, 1, 3>> & t)
{
  TriangleMesh::PointArrayType    points(static_cast<IndexType>(p.size()), 3);
  TriangleMesh::TriangleArrayType triangles(static_cast<IndexType>(t.size()), 3);
  for (size_t i = 0; i < p.size(); ++i)
  {
    points.row(static_cast<IndexType>(i)) = p[i];
  }
  for (size_t f = 0; f < t.size(); ++f)
  {
    triangles.row(static_cast<IndexType>(f)) = t[f];
  }
  auto out = TriangleMesh::New();
  out->SetPoints(points);
  out->SetTriangles(triangles);
  return WithoutUnusedPoints(*out);
}

/** Isotropic remeshing (Botsch & Kobbelt 2004): split the edges longer than 4/3 L, collapse those shorter than
 * 4/5 L, flip towards better angles, relax tangentially and project onto the reference; L follows the vertex
 * count towards the target. */
TriangleMesh::Pointer
IsotropicRemesh(const TriangleMesh & mesh, const ReferenceSurface & reference, IndexType targetPoints,
                unsigned int iterations)
{
  TriangleMesh::Pointer out = TriangleMesh::New();
  out->DeepCopy(&mesh);
  // A triangulated surface has about twice as many triangles as vertices, each √3/4 L² for edge length L.
  const double edge = std::sqrt(2.0 * ComputeSurfaceArea(mesh) / (std::sqrt(3.0) * static_cast<double>(targetPoints)));
  std::vector<Row>                            p;
  std::vector<Eigen::Matrix<IndexType, 1, 3>> t;
  const auto                                  unpack = [&]() {
    p.resize(static_cast<size_t>(out->GetNumberOfPoints()));
    t.resize(static_cast<size_t>(out->GetNumberOfTriangles()));
    for (size_t i = 0; i < p.size(); ++i)
    {
      p[i] = out->GetPoints().row(static_cast<IndexType>(i));
    }
    for (size_t f = 0; f < t.size(); ++f)
    {
      t[f] = out->GetTriangles().row(static_cast<IndexType>(f));
    }
  };
  const auto pack = [&]() {
    out = ToMesh(p, t);
    // Split midpoints lie on chords and collapsed vertices between their ends: back onto the reference.
    TriangleMesh::PointArrayType onSurface = out->GetPoints();
    reference.Project(onSurface, ComputeVertexNormals(*out), out->GetPoints(), edge);
    out->GetPoints() = onSurface;
  };
  for (unsigned int it = 0; it < iterations; ++it)
  {
    unpack();
    SplitLongEdges(p, t, 4.0 / 3.0 * edge);
    CollapseShortEdges(p, t, 0.8 * edge, 4.0 / 3.0 * edge);
    pack();
    FlipEdges(*out);
    RelaxVertices(*out, reference, 0.5 * edge);
    RelaxVertices(*out, reference, 0.5 * edge);
  }
  // The exact count: the shortest edges collapsed, or the longest split, a few at a time.
  for (int round = 0; round < 50 && out->GetNumberOfPoints() != targetPoints; ++round)
  {
    unpack();
    const IndexType excess = out->GetNumberOfPoints() - targetPoints;
    const size_t    done =
      excess > 0
           ? CollapseShortEdges(p, t, std::numeric_limits<double>::infinity(), 1.6 * edge, static_cast<size_t>(excess))
           : SplitLongEdges(p, t, 0.0, static_cast<size_t>(-excess));
    pack();
    FlipEdges(*out);
    RelaxVertices(*out, reference, 0.5 * edge);
    if (done == 0)
    {
      break;
    }
  }
  return out;
}
} // namespace

void
TemplateResolutionRemeshFilter::GenerateData()
{
  const TriangleMesh * input = this->GetValidatedInput();
  if (m_TargetNumberOfPoints < 4)
  {
    cfThrowMacro(this->GetInputName() << ": target vertex count " << m_TargetNumberOfPoints
                                      << " (a surface needs at least 4 vertices)");
  }
  if (!(m_VertexCountTolerance > 0.0 && m_VertexCountTolerance < 1.0))
  {
    cfThrowMacro("vertex count tolerance " << m_VertexCountTolerance << ": must lie in (0, 1)");
  }
  // Geometry only: the input's point arrays do not map onto the new vertices.
  TriangleMesh::Pointer reference = TriangleMesh::New();
  {
    const auto used = WithoutUnusedPoints(*input);
    reference->SetPoints(used->GetPoints());
    reference->SetTriangles(used->GetTriangles());
  }
  if (m_SmoothingIterations > 0)
  {
    auto smooth = WindowedSincSmoothMeshFilter::New();
    smooth->SetInput(reference);
    smooth->SetInputName(this->GetInputName());
    smooth->SetNumberOfIterations(m_SmoothingIterations);
    smooth->SetPassBand(m_SmoothingPassBand);
    smooth->Update();
    reference = smooth->GetOutput();
    reference->DisconnectPipeline();
  }
  m_ReferenceSurface = reference;
  this->UpdateProgress(0.1f);

  auto source = TriangleMeshToPolyData(*reference);
  while (source->GetNumberOfPoints() < 2 * m_TargetNumberOfPoints)
  {
    auto subdivide = vtkSmartPointer<vtkLinearSubdivisionFilter>::New();
    subdivide->SetInputData(source);
    subdivide->SetNumberOfSubdivisions(1);
    subdivide->Update();
    source = subdivide->GetOutput();
  }

  // Quadric decimation can pinch thin parts into non-manifold edges or miss the count; another collapse order (a
  // slightly different target) often avoids both.
  const auto   inputTopology = ComputeEdgeTopology(*reference);
  const double target = static_cast<double>(m_TargetNumberOfPoints);
  const auto   acceptable = [&](const TriangleMesh & m, bool * manifold) {
    const auto topology = ComputeEdgeTopology(m);
    *manifold = topology.NonManifoldEdges == 0 && topology.InconsistentEdges == 0 &&
                topology.BoundaryEdges <= inputTopology.BoundaryEdges;
    // The isotropic remeshing sets the final count: the decimation only has to come near it.
    const double tolerance = m_IsotropicIterations > 0 ? std::max(0.5, m_VertexCountTolerance) : m_VertexCountTolerance;
    return std::abs(static_cast<double>(m.GetNumberOfPoints()) / target - 1.0) < tolerance;
  };
  double                reduction = 1.0 - target / static_cast<double>(source->GetNumberOfPoints());
  TriangleMesh::Pointer best;
  bool                  bestIsManifold = false;
  for (int attempt = 0; attempt < 6 && !bestIsManifold; ++attempt)
  {
    auto       out = QuadricDecimation(source, reduction);
    bool       manifold = false;
    const bool counted = acceptable(*out, &manifold);
    if (counted && (manifold || !best))
    {
      best = out;
      bestIsManifold = manifold;
    }
    const double ratio = static_cast<double>(out->GetNumberOfPoints()) / target;
    reduction = counted ? reduction + 0.0007 * (attempt + 1) : 1.0 - (1.0 - reduction) / ratio;
    this->UpdateProgress(0.1f + 0.04f * static_cast<float>(attempt + 1));
  }
  // Still pinched (thin bone at a coarse resolution): the sheets are given their own vertices.
  if (best && !bestIsManifold)
  {
    if (auto split = SplitPinchedVertices(*best))
    {
      best = split;
    }
    if (inputTopology.BoundaryEdges == 0)
    {
      if (auto closed = CloseSmallHoles(*best))
      {
        best = closed;
      }
    }
  }
  if (!best)
  {
    cfThrowMacro(this->GetInputName() << ": could not decimate to " << m_TargetNumberOfPoints << " vertices (within "
                                      << 100.0 * m_VertexCountTolerance << " %)");
  }
  this->UpdateProgress(0.5f);

  const ReferenceSurface surface(*reference);
  const double           edge = MeanEdgeLength(*best);
  // Quadric decimation places vertices off the surface (at the quadric's minimum): start from the surface.
  TriangleMesh::PointArrayType onSurface = best->GetPoints();
  surface.Project(onSurface, ComputeVertexNormals(*best), best->GetPoints(), edge);
  best->GetPoints() = onSurface;
  if (m_IsotropicIterations > 0)
  {
    best = IsotropicRemesh(*best, surface, m_TargetNumberOfPoints, m_IsotropicIterations);
    this->UpdateProgress(0.75f);
    if (std::abs(static_cast<double>(best->GetNumberOfPoints()) / target - 1.0) >= m_VertexCountTolerance)
    {
      cfThrowMacro(this->GetInputName() << ": remeshed to " << best->GetNumberOfPoints() << " vertices, not "
                                        << m_TargetNumberOfPoints << " (within " << 100.0 * m_VertexCountTolerance
                                        << " %)");
    }
  }
  for (unsigned int it = 0; it < m_RelaxationIterations; ++it)
  {
    FlipEdges(*best);
    RelaxVertices(*best, surface, 0.5 * edge);
    this->UpdateProgress(0.5f + 0.5f * static_cast<float>(it + 1) / static_cast<float>(m_RelaxationIterations));
  }
  FlipEdges(*best);
  this->GetOutput()->Graft(best);
  this->UpdateProgress(1.0f);
}

void
TemplateResolutionRemeshFilter::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "TargetNumberOfPoints: " << m_TargetNumberOfPoints << '\n';
  os << indent << "VertexCountTolerance: " << m_VertexCountTolerance << '\n';
  os << indent << "SmoothingIterations: " << m_SmoothingIterations << '\n';
  os << indent << "SmoothingPassBand: " << m_SmoothingPassBand << '\n';
  os << indent << "IsotropicIterations: " << m_IsotropicIterations << '\n';
  os << indent << "RelaxationIterations: " << m_RelaxationIterations << '\n';
}
} // namespace cf
