#include "cfMeshMeasures.h"

#include "cfMacro.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>

namespace cf
{
EdgeTopology
ComputeEdgeTopology(const TriangleMesh & mesh)
{
  // Each directed half-edge as (min, max, direction); sorting groups the uses of an undirected edge.
  struct HalfEdge
  {
    std::int64_t a, b;
    int          forward;
    bool
    operator<(const HalfEdge & o) const
    {
      return a != o.a ? a < o.a : b < o.b;
    }
  };
  const auto &          tri = mesh.GetTriangles();
  std::vector<HalfEdge> edges;
  edges.reserve(static_cast<size_t>(tri.rows()) * 3);
  for (Eigen::Index f = 0; f < tri.rows(); ++f)
  {
    for (int k = 0; k < 3; ++k)
    {
      const auto u = tri(f, k), v = tri(f, (k + 1) % 3);
      edges.push_back(u < v ? HalfEdge{ u, v, 1 } : HalfEdge{ v, u, 0 });
    }
  }
  std::sort(edges.begin(), edges.end());
  EdgeTopology t;
  for (size_t i = 0; i < edges.size();)
  {
    size_t j = i;
    int    forward = 0;
    while (j < edges.size() && edges[j].a == edges[i].a && edges[j].b == edges[i].b)
    {
      forward += edges[j].forward;
      ++j;
    }
    const size_t uses = j - i;
    ++t.NumberOfEdges;
    if (uses == 1)
    {
      ++t.BoundaryEdges;
    }
    else if (uses == 2)
    {
      t.InconsistentEdges += (forward != 1);
    }
    else
    {
      ++t.NonManifoldEdges;
    }
    i = j;
  }
  return t;
}

double
ComputeEnclosedVolume(const TriangleMesh & mesh)
{
  const auto & p = mesh.GetPoints();
  const auto & tri = mesh.GetTriangles();
  // Relative to the centroid: the sum is translation-invariant for closed meshes but better conditioned.
  const Eigen::RowVector3d c = p.rows() ? Eigen::RowVector3d(p.colwise().mean()) : Eigen::RowVector3d::Zero();
  double                   v = 0.0;
  for (Eigen::Index f = 0; f < tri.rows(); ++f)
  {
    const Eigen::Vector3d a = (p.row(tri(f, 0)) - c).transpose();
    const Eigen::Vector3d b = (p.row(tri(f, 1)) - c).transpose();
    const Eigen::Vector3d d = (p.row(tri(f, 2)) - c).transpose();
    v += a.dot(b.cross(d));
  }
  return v / 6.0;
}

double
ComputeSurfaceArea(const TriangleMesh & mesh)
{
  const auto & p = mesh.GetPoints();
  const auto & tri = mesh.GetTriangles();
  double       area = 0.0;
  for (Eigen::Index f = 0; f < tri.rows(); ++f)
  {
    const Eigen::Vector3d e1 = (p.row(tri(f, 1)) - p.row(tri(f, 0))).transpose();
    const Eigen::Vector3d e2 = (p.row(tri(f, 2)) - p.row(tri(f, 0))).transpose();
    area += 0.5 * e1.cross(e2).norm();
  }
  return area;
}

TriangleMesh::PointArrayType
ComputeTriangleNormals(const TriangleMesh & mesh)
{
  const auto &                 p = mesh.GetPoints();
  const auto &                 tri = mesh.GetTriangles();
  TriangleMesh::PointArrayType n(tri.rows(), 3);
  for (Eigen::Index f = 0; f < tri.rows(); ++f)
  {
    const Eigen::Vector3d e1 = (p.row(tri(f, 1)) - p.row(tri(f, 0))).transpose();
    const Eigen::Vector3d e2 = (p.row(tri(f, 2)) - p.row(tri(f, 0))).transpose();
    n.row(f) = e1.cross(e2).normalized().transpose();
  }
  return n;
}

bool
RestoreTurnedTriangles(TriangleMesh & mesh, const TriangleMesh::PointArrayType & before, double minimumCosine)
{
  auto &       p = mesh.GetPoints();
  const auto & tri = mesh.GetTriangles();
  const auto   cross = [&tri](const TriangleMesh::PointArrayType & x, Eigen::Index f) {
    return Eigen::RowVector3d((x.row(tri(f, 1)) - x.row(tri(f, 0))).cross(x.row(tri(f, 2)) - x.row(tri(f, 0))));
  };
  TriangleMesh::PointArrayType old(tri.rows(), 3);
  for (Eigen::Index f = 0; f < tri.rows(); ++f)
  {
    const Eigen::RowVector3d n = cross(before, f);
    old.row(f) = n.norm() > 0.0 ? Eigen::RowVector3d(n.normalized()) : Eigen::RowVector3d::Zero();
  }
  bool any = false;
  for (int round = 0; round < 4; ++round)
  {
    bool undone = false;
    for (Eigen::Index f = 0; f < tri.rows(); ++f)
    {
      if (old.row(f).squaredNorm() == 0.0)
      {
        continue;
      }
      const Eigen::RowVector3d n = cross(p, f);
      const double             c = n.norm() > 0.0 ? n.normalized().dot(old.row(f)) : -1.0;
      if (c < minimumCosine)
      {
        for (int k = 0; k < 3; ++k)
        {
          undone = undone || p.row(tri(f, k)) != before.row(tri(f, k));
          p.row(tri(f, k)) = before.row(tri(f, k));
        }
      }
    }
    any = any || undone;
    if (!undone)
    {
      break;
    }
  }
  mesh.Modified();
  return any;
}

TriangleMesh::PointArrayType
ComputeVertexNormals(const TriangleMesh & mesh)
{
  const auto &                 p = mesh.GetPoints();
  const auto &                 tri = mesh.GetTriangles();
  TriangleMesh::PointArrayType n = TriangleMesh::PointArrayType::Zero(p.rows(), 3);
  for (Eigen::Index f = 0; f < tri.rows(); ++f)
  {
    const Eigen::RowVector3d e1 = p.row(tri(f, 1)) - p.row(tri(f, 0));
    const Eigen::RowVector3d e2 = p.row(tri(f, 2)) - p.row(tri(f, 0));
    const Eigen::RowVector3d w = e1.cross(e2); // length = twice the area: area weighting
    for (int k = 0; k < 3; ++k)
    {
      n.row(tri(f, k)) += w;
    }
  }
  for (Eigen::Index i = 0; i < n.rows(); ++i)
  {
    const double len = n.row(i).norm();
    if (len > 0)
    {
      n.row(i) /= len;
    }
  }
  return n;
}

std::int64_t
CountDuplicatePoints(const TriangleMesh & mesh, double tolerance)
{
  const auto &              p = mesh.GetPoints();
  std::vector<Eigen::Index> order(static_cast<size_t>(p.rows()));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&p](Eigen::Index a, Eigen::Index b) { return p(a, 0) < p(b, 0); });
  std::int64_t dup = 0;
  for (size_t i = 0; i < order.size(); ++i)
  {
    for (size_t j = i + 1; j < order.size() && p(order[j], 0) - p(order[i], 0) <= tolerance; ++j)
    {
      if ((p.row(order[j]) - p.row(order[i])).cwiseAbs().maxCoeff() <= tolerance)
      {
        ++dup;
        break;
      }
    }
  }
  return dup;
}

TriangleMesh::Pointer
AppendMeshes(const TriangleMesh & a, const TriangleMesh & b)
{
  TriangleMesh::PointArrayType    p(a.GetNumberOfPoints() + b.GetNumberOfPoints(), 3);
  TriangleMesh::TriangleArrayType t(a.GetNumberOfTriangles() + b.GetNumberOfTriangles(), 3);
  p << a.GetPoints(), b.GetPoints();
  t << a.GetTriangles(), (b.GetTriangles().array() + a.GetNumberOfPoints()).matrix();
  auto out = TriangleMesh::New();
  out->SetPoints(p);
  out->SetTriangles(t);
  return out;
}

TriangleMesh::Pointer
ExtractTriangles(const TriangleMesh & mesh, const std::vector<TriangleMesh::IndexType> & triangleIds)
{
  using IndexType = TriangleMesh::IndexType;
  const auto &           tri = mesh.GetTriangles();
  std::vector<IndexType> newIndex(static_cast<size_t>(mesh.GetNumberOfPoints()), -1);
  for (IndexType f : triangleIds)
  {
    for (int k = 0; k < 3; ++k)
    {
      newIndex[static_cast<size_t>(tri(f, k))] = 0;
    }
  }
  std::vector<IndexType> kept;
  for (size_t i = 0; i < newIndex.size(); ++i)
  {
    if (newIndex[i] == 0)
    {
      newIndex[i] = static_cast<IndexType>(kept.size());
      kept.push_back(static_cast<IndexType>(i));
    }
  }
  auto                         out = TriangleMesh::New();
  TriangleMesh::PointArrayType pts(static_cast<Eigen::Index>(kept.size()), 3);
  for (size_t i = 0; i < kept.size(); ++i)
  {
    pts.row(static_cast<Eigen::Index>(i)) = mesh.GetPoints().row(kept[i]);
  }
  TriangleMesh::TriangleArrayType newTri(static_cast<Eigen::Index>(triangleIds.size()), 3);
  for (size_t f = 0; f < triangleIds.size(); ++f)
  {
    for (int k = 0; k < 3; ++k)
    {
      newTri(static_cast<Eigen::Index>(f), k) = newIndex[static_cast<size_t>(tri(triangleIds[f], k))];
    }
  }
  out->SetPoints(std::move(pts));
  out->SetTriangles(std::move(newTri));
  for (const auto & kv : mesh.GetPointDataArrays())
  {
    TriangleMesh::DataArrayType values(static_cast<Eigen::Index>(kept.size()), kv.second.Values.cols());
    for (size_t i = 0; i < kept.size(); ++i)
    {
      values.row(static_cast<Eigen::Index>(i)) = kv.second.Values.row(kept[i]);
    }
    out->SetPointData(kv.first, std::move(values), kv.second.Integral);
  }
  return out;
}
TriangleMesh::Pointer
WithoutUnusedPoints(const TriangleMesh & mesh)
{
  std::vector<TriangleMesh::IndexType> all(static_cast<size_t>(mesh.GetNumberOfTriangles()));
  std::iota(all.begin(), all.end(), 0);
  return ExtractTriangles(mesh, all);
}

TriangleMesh::Pointer
WithoutFinTriangles(const TriangleMesh::Pointer & mesh)
{
  using IndexType = TriangleMesh::IndexType;
  const auto & t = mesh->GetTriangles();
  // An undirected edge as one key (vertex indices fit in 32 bits at any resolution this project meshes).
  const auto edge = [&t](IndexType f, int k) {
    const IndexType a = t(f, k), b = t(f, (k + 1) % 3);
    return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint64_t>(std::max(a, b));
  };
  std::unordered_map<std::uint64_t, int> uses;
  for (IndexType f = 0; f < t.rows(); ++f)
  {
    for (int k = 0; k < 3; ++k)
    {
      ++uses[edge(f, k)];
    }
  }
  std::vector<IndexType> keep;
  keep.reserve(static_cast<size_t>(t.rows()));
  for (IndexType f = 0; f < t.rows(); ++f)
  {
    int open = 0, over = 0;
    for (int k = 0; k < 3; ++k)
    {
      const int u = uses[edge(f, k)];
      open += u == 1;
      over += u > 2;
    }
    if (!(open == 2 && over == 1))
    {
      keep.push_back(f);
    }
  }
  return static_cast<IndexType>(keep.size()) == t.rows() ? mesh : ExtractTriangles(*mesh, keep);
}

std::vector<std::vector<TriangleMesh::IndexType>>
ConnectedPieces(const TriangleMesh & mesh)
{
  using IndexType = TriangleMesh::IndexType;
  // Union-find over the points, joined along each triangle.
  std::vector<IndexType> parent(static_cast<size_t>(mesh.GetNumberOfPoints()));
  for (size_t i = 0; i < parent.size(); ++i)
  {
    parent[i] = static_cast<IndexType>(i);
  }
  auto root = [&parent](IndexType i) {
    while (parent[static_cast<size_t>(i)] != i)
    {
      parent[static_cast<size_t>(i)] = parent[static_cast<size_t>(parent[static_cast<size_t>(i)])];
      i = parent[static_cast<size_t>(i)];
    }
    return i;
  };
  const auto & t = mesh.GetTriangles();
  for (IndexType f = 0; f < t.rows(); ++f)
  {
    for (int k = 1; k < 3; ++k)
    {
      const IndexType a = root(t(f, 0)), b = root(t(f, k));
      if (a != b)
      {
        parent[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
      }
    }
  }
  std::vector<IndexType>              pieceOfRoot(parent.size(), -1);
  std::vector<std::vector<IndexType>> pieces;
  for (IndexType f = 0; f < t.rows(); ++f)
  {
    auto & q = pieceOfRoot[static_cast<size_t>(root(t(f, 0)))];
    if (q < 0)
    {
      q = static_cast<IndexType>(pieces.size());
      pieces.emplace_back();
    }
    pieces[static_cast<size_t>(q)].push_back(f);
  }
  return pieces;
}

std::vector<TriangleMesh::IndexType>
FarthestPointSamples(const Eigen::Ref<const TriangleMesh::PointArrayType> & points,
                     const std::vector<TriangleMesh::IndexType> & candidates, size_t count)
{
  const size_t                         n = std::min(count, candidates.size());
  std::vector<double>                  distance(candidates.size(), std::numeric_limits<double>::infinity());
  std::vector<TriangleMesh::IndexType> taken;
  taken.reserve(n);
  size_t next = 0;
  while (taken.size() < n)
  {
    taken.push_back(candidates[next]);
    const Eigen::RowVector3d c = points.row(candidates[next]);
    size_t                   far = 0;
    for (size_t i = 0; i < candidates.size(); ++i)
    {
      distance[i] = std::min(distance[i], (points.row(candidates[i]) - c).norm());
      if (distance[i] > distance[far])
      {
        far = i;
      }
    }
    next = far;
  }
  return taken;
}

double
MeanVertexDistance(const TriangleMesh & a, const TriangleMesh & b)
{
  if (a.GetNumberOfPoints() != b.GetNumberOfPoints() || a.GetNumberOfPoints() == 0)
  {
    cfThrowMacro("MeanVertexDistance: meshes of " << a.GetNumberOfPoints() << " and " << b.GetNumberOfPoints()
                                                  << " vertices do not correspond");
  }
  return (a.GetPoints() - b.GetPoints()).rowwise().norm().mean();
}
} // namespace cf
