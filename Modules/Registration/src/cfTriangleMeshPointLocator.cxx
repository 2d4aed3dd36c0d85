#include "cfTriangleMeshPointLocator.h"

#include "cfMacro.h"

#include "itkMultiThreaderBase.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace cf
{
namespace
{
constexpr std::int32_t LeafSize = 4;
constexpr double       Pi = 3.14159265358979323846;

// Float bounds rounded outward so that box distances never exceed the true distance.
inline float
FloatDown(double v)
{
  float f = static_cast<float>(v);
  return (static_cast<double>(f) > v) ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
}
inline float
FloatUp(double v)
{
  float f = static_cast<float>(v);
  return (static_cast<double>(f) < v) ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
}

/** Closest point on triangle (a, b, c) to p with barycentric weights (Ericson, Real-Time Collision
 * Detection, 5.1.5): the Voronoi-region tests give exact zeros on edges and vertices. */
inline void
ClosestPointOnTriangle(const double * p, const double * t, double * q, double * bary)
{
  const double * a = t;
  const double * b = t + 3;
  const double * c = t + 6;
  double         ab[3], ac[3], ap[3];
  for (int i = 0; i < 3; ++i)
  {
    ab[i] = b[i] - a[i];
    ac[i] = c[i] - a[i];
    ap[i] = p[i] - a[i];
  }
  auto         dot = [](const double * u, const double * v) { return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]; };
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0)
  {
    bary[0] = 1;
    bary[1] = bary[2] = 0;
  }
  else
  {
    double bp[3];
    for (int i = 0; i < 3; ++i)
    {
      bp[i] = p[i] - b[i];
    }
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0.0 && d4 <= d3)
    {
      bary[1] = 1;
      bary[0] = bary[2] = 0;
    }
    else
    {
      const double vc = d1 * d4 - d3 * d2;
      if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0)
      {
        const double v = d1 / (d1 - d3);
        bary[0] = 1 - v;
        bary[1] = v;
        bary[2] = 0;
      }
      else
      {
        double cp[3];
        for (int i = 0; i < 3; ++i)
        {
          cp[i] = p[i] - c[i];
        }
        const double d5 = dot(ab, cp), d6 = dot(ac, cp);
        if (d6 >= 0.0 && d5 <= d6)
        {
          bary[2] = 1;
          bary[0] = bary[1] = 0;
        }
        else
        {
          const double vb = d5 * d2 - d1 * d6;
          if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0)
          {
            const double w = d2 / (d2 - d6);
            bary[0] = 1 - w;
            bary[1] = 0;
            bary[2] = w;
          }
          else
          {
            const double va = d3 * d6 - d5 * d4;
            if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
            {
              const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
              bary[0] = 0;
              bary[1] = 1 - w;
              bary[2] = w;
            }
            else
            {
              const double denom = va + vb + vc;
              if (!(denom > 0.0))
              {
                // Degenerate (zero-area) triangle: fall back to its vertex a.
                bary[0] = 1;
                bary[1] = bary[2] = 0;
              }
              else
              {
                const double v = vb / denom, w = vc / denom;
                bary[0] = 1 - v - w;
                bary[1] = v;
                bary[2] = w;
              }
            }
          }
        }
      }
    }
  }
  for (int i = 0; i < 3; ++i)
  {
    q[i] = bary[0] * a[i] + bary[1] * b[i] + bary[2] * c[i];
  }
}

inline double
BoxDistance2(const float * mn, const float * mx, const double * p)
{
  double d2 = 0.0;
  for (int i = 0; i < 3; ++i)
  {
    const double lo = mn[i] - p[i], hi = p[i] - mx[i];
    const double d = lo > 0 ? lo : (hi > 0 ? hi : 0.0);
    d2 += d * d;
  }
  return d2;
}
} // namespace

void
TriangleMeshPointLocator::Build(const TriangleMesh & mesh, bool detectBoundary)
{
  this->Build(mesh.GetPoints(), mesh.GetTriangles(), detectBoundary);
}

void
TriangleMeshPointLocator::Build(const PointArrayType & points, const TriangleArrayType & triangles, bool detectBoundary)
{
  const auto nt = static_cast<std::int32_t>(triangles.rows());
  if (nt == 0)
  {
    cfThrowMacro("closest-point locator: the mesh has no triangle");
  }
  if (triangles.minCoeff() < 0 || triangles.maxCoeff() >= points.rows())
  {
    cfThrowMacro("closest-point locator: a triangle refers to a point outside [0, " << points.rows() << ")");
  }
  m_Order.resize(static_cast<size_t>(nt));
  std::iota(m_Order.begin(), m_Order.end(), IndexType{ 0 });
  std::vector<float> centroids(3 * static_cast<size_t>(nt));
  for (std::int32_t f = 0; f < nt; ++f)
  {
    for (int a = 0; a < 3; ++a)
    {
      centroids[3 * f + a] = static_cast<float>(
        (points(triangles(f, 0), a) + points(triangles(f, 1), a) + points(triangles(f, 2), a)) / 3.0);
    }
  }
  m_Nodes.clear();
  m_Nodes.reserve(2 * static_cast<size_t>(nt) / LeafSize + 2);
  // BuildNode needs the per-triangle coordinates in the original order while it permutes m_Order.
  m_Points.resize(9 * static_cast<size_t>(nt));
  for (std::int32_t f = 0; f < nt; ++f)
  {
    for (int k = 0; k < 3; ++k)
    {
      for (int a = 0; a < 3; ++a)
      {
        m_Points[9 * f + 3 * k + a] = points(triangles(f, k), a);
      }
    }
  }
  // Half of the tree each on two threads above 20k triangles (a whole-head subject's build is worth splitting).
  this->BuildNode(0, nt, centroids, 0, m_Nodes, 0, nt > 20000);

  // Re-lay triangle coordinates and indices in tree order for cache-friendly leaves.
  std::vector<double> ordered(m_Points.size());
  m_Triangles.resize(3 * static_cast<size_t>(nt));
  for (std::int32_t r = 0; r < nt; ++r)
  {
    const auto f = m_Order[r];
    std::copy(m_Points.begin() + 9 * f, m_Points.begin() + 9 * f + 9, ordered.begin() + 9 * r);
    for (int k = 0; k < 3; ++k)
    {
      m_Triangles[3 * r + k] = triangles(f, k);
    }
  }
  m_Points.swap(ordered);
  this->ComputeNormals();
  m_Tolerance.clear();
  m_Slot.resize(static_cast<size_t>(nt));
  for (std::int32_t r = 0; r < nt; ++r)
  {
    m_Slot[static_cast<size_t>(m_Order[r])] = r;
  }

  m_Boundary.assign(static_cast<size_t>(nt), 0);
  if (detectBoundary)
  {
    // Edges bucketed by their smaller vertex (counting sort), then matched within each bucket (a handful of
    // entries): linear time, where sorting all 3F edges was a visible share of a face fit (README.md, "Measured").
    const auto                nv = static_cast<size_t>(points.rows());
    std::vector<std::int64_t> start(nv + 1, 0);
    for (std::int32_t r = 0; r < nt; ++r)
    {
      for (int k = 0; k < 3; ++k)
      {
        const IndexType u = m_Triangles[3 * r + k], v = m_Triangles[3 * r + (k + 1) % 3];
        ++start[static_cast<size_t>(std::min(u, v)) + 1];
      }
    }
    for (size_t i = 0; i < nv; ++i)
    {
      start[i + 1] += start[i];
    }
    struct Edge
    {
      IndexType    b;    // larger vertex
      std::int32_t slot; // 3 * tree-order triangle + edge number
    };
    std::vector<Edge>         edges(3 * static_cast<size_t>(nt));
    std::vector<std::int64_t> fill(start.begin(), start.end() - 1);
    for (std::int32_t r = 0; r < nt; ++r)
    {
      for (int k = 0; k < 3; ++k)
      {
        const IndexType u = m_Triangles[3 * r + k], v = m_Triangles[3 * r + (k + 1) % 3];
        edges[static_cast<size_t>(fill[static_cast<size_t>(std::min(u, v))]++)] = { std::max(u, v), 3 * r + k };
      }
    }
    std::vector<std::uint8_t> boundaryVertex(nv, 0);
    for (size_t a = 0; a < nv; ++a)
    {
      const auto first = edges.begin() + start[a], last = edges.begin() + start[a + 1];
      std::sort(first, last, [](const Edge & x, const Edge & y) { return x.b != y.b ? x.b < y.b : x.slot < y.slot; });
      for (auto i = first; i != last;)
      {
        auto j = i;
        while (j != last && j->b == i->b)
        {
          ++j;
        }
        if (j - i == 1)
        {
          m_Boundary[static_cast<size_t>(i->slot / 3)] |= static_cast<std::uint8_t>(1u << (i->slot % 3));
          boundaryVertex[a] = 1;
          boundaryVertex[static_cast<size_t>(i->b)] = 1;
        }
        i = j;
      }
    }
    for (std::int32_t r = 0; r < nt; ++r)
    {
      for (int k = 0; k < 3; ++k)
      {
        if (boundaryVertex[static_cast<size_t>(m_Triangles[3 * r + k])])
        {
          m_Boundary[r] |= static_cast<std::uint8_t>(1u << (3 + k));
        }
      }
    }
  }
  this->Modified();
}

void
TriangleMeshPointLocator::FitNode(std::int32_t index)
{
  Node & node = m_Nodes[static_cast<size_t>(index)];
  if (node.Count > 0)
  {
    double mn[3] = { std::numeric_limits<double>::infinity(),
                     std::numeric_limits<double>::infinity(),
                     std::numeric_limits<double>::infinity() };
    double mx[3] = { -mn[0], -mn[1], -mn[2] };
    for (std::int32_t r = node.Start; r < node.Start + node.Count; ++r)
    {
      for (int k = 0; k < 9; ++k)
      {
        const double v = m_Points[9 * static_cast<size_t>(r) + k];
        mn[k % 3] = std::min(mn[k % 3], v);
        mx[k % 3] = std::max(mx[k % 3], v);
      }
    }
    for (int a = 0; a < 3; ++a)
    {
      node.Min[a] = FloatDown(mn[a]);
      node.Max[a] = FloatUp(mx[a]);
    }
    return;
  }
  const Node & l = m_Nodes[static_cast<size_t>(index) + 1];
  const Node & r = m_Nodes[static_cast<size_t>(node.Start)];
  for (int a = 0; a < 3; ++a)
  {
    node.Min[a] = std::min(l.Min[a], r.Min[a]);
    node.Max[a] = std::max(l.Max[a], r.Max[a]);
  }
}

void
TriangleMeshPointLocator::ComputeNormals()
{
  const size_t nt = m_Points.size() / 9;
  m_Normals.resize(3 * nt);
  for (size_t r = 0; r < nt; ++r)
  {
    const double * t = m_Points.data() + 9 * r;
    const double   e1[3] = { t[3] - t[0], t[4] - t[1], t[5] - t[2] };
    const double   e2[3] = { t[6] - t[0], t[7] - t[1], t[8] - t[2] };
    const double n[3] = { e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0] };
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int a = 0; a < 3; ++a)
    {
      m_Normals[3 * r + a] = len > 0 ? static_cast<float>(n[a] / len) : 0.0f;
    }
  }
}

void
TriangleMeshPointLocator::SetOrientationNormals(const PointArrayType & normals)
{
  if (normals.rows() != this->GetNumberOfTriangles())
  {
    cfThrowMacro("closest-point locator: " << normals.rows() << " orientation normals for "
                                           << this->GetNumberOfTriangles() << " triangles");
  }
  for (Eigen::Index f = 0; f < normals.rows(); ++f)
  {
    const size_t r = static_cast<size_t>(m_Slot[static_cast<size_t>(f)]);
    for (int a = 0; a < 3; ++a)
    {
      m_Normals[3 * r + a] = static_cast<float>(normals(f, a));
    }
  }
}

void
TriangleMeshPointLocator::SetOrientationTolerances(const std::vector<double> & angles)
{
  if (static_cast<IndexType>(angles.size()) != this->GetNumberOfTriangles())
  {
    cfThrowMacro("closest-point locator: " << angles.size() << " orientation tolerances for "
                                           << this->GetNumberOfTriangles() << " triangles");
  }
  m_Tolerance.resize(3 * angles.size());
  for (size_t f = 0; f < angles.size(); ++f)
  {
    const size_t r = static_cast<size_t>(m_Slot[f]);
    const double a = std::max(0.0, angles[f]);
    m_Tolerance[3 * r] = static_cast<float>(a);
    m_Tolerance[3 * r + 1] = static_cast<float>(std::cos(a));
    m_Tolerance[3 * r + 2] = static_cast<float>(std::sin(a));
  }
}

void
TriangleMeshPointLocator::UpdatePoints(const PointArrayType & points)
{
  if (m_Nodes.empty())
  {
    cfThrowMacro("closest-point locator: UpdatePoints before Build");
  }
  const auto nt = static_cast<std::int64_t>(m_Triangles.size() / 3);
  for (std::int64_t r = 0; r < nt; ++r)
  {
    for (int k = 0; k < 3; ++k)
    {
      const auto v = m_Triangles[3 * r + k];
      if (v >= points.rows())
      {
        cfThrowMacro("closest-point locator: UpdatePoints with fewer points than the mesh uses");
      }
      for (int a = 0; a < 3; ++a)
      {
        m_Points[9 * r + 3 * k + a] = points(v, a);
      }
    }
  }
  this->ComputeNormals();
  // Children always follow their parent in m_Nodes, so a reverse sweep fits children first.
  for (auto i = static_cast<std::int32_t>(m_Nodes.size()) - 1; i >= 0; --i)
  {
    this->FitNode(i);
  }
  this->Modified();
}

std::int32_t
TriangleMeshPointLocator::BuildNode(std::int32_t begin, std::int32_t end, std::vector<float> & centroids, int depth,
                                    std::vector<Node> & nodes, std::int32_t base, bool parallel)
{
  const auto index = static_cast<std::int32_t>(nodes.size());
  nodes.push_back(Node{});
  double mn[3] = { std::numeric_limits<double>::infinity(),
                   std::numeric_limits<double>::infinity(),
                   std::numeric_limits<double>::infinity() };
  double mx[3] = { -mn[0], -mn[1], -mn[2] };
  float  cmn[3] = { std::numeric_limits<float>::infinity(),
                    std::numeric_limits<float>::infinity(),
                    std::numeric_limits<float>::infinity() };
  float  cmx[3] = { -cmn[0], -cmn[1], -cmn[2] };
  for (std::int32_t r = begin; r < end; ++r)
  {
    const auto f = m_Order[r];
    for (int k = 0; k < 3; ++k)
    {
      for (int a = 0; a < 3; ++a)
      {
        const double v = m_Points[9 * f + 3 * k + a];
        mn[a] = std::min(mn[a], v);
        mx[a] = std::max(mx[a], v);
      }
    }
    for (int a = 0; a < 3; ++a)
    {
      cmn[a] = std::min(cmn[a], centroids[3 * f + a]);
      cmx[a] = std::max(cmx[a], centroids[3 * f + a]);
    }
  }
  for (int a = 0; a < 3; ++a)
  {
    nodes[index].Min[a] = FloatDown(mn[a]);
    nodes[index].Max[a] = FloatUp(mx[a]);
  }
  const std::int32_t count = end - begin;
  int                axis = 0;
  for (int a = 1; a < 3; ++a)
  {
    if (cmx[a] - cmn[a] > cmx[axis] - cmn[axis])
    {
      axis = a;
    }
  }
  if (count <= LeafSize || depth > 60 || !(cmx[axis] > cmn[axis]))
  {
    nodes[index].Start = begin;
    nodes[index].Count = count;
    return index;
  }
  const std::int32_t mid = begin + count / 2;
  std::nth_element(m_Order.begin() + begin,
                   m_Order.begin() + mid,
                   m_Order.begin() + end,
                   [&centroids, axis](IndexType u, IndexType v) {
                     const float cu = centroids[3 * u + axis], cv = centroids[3 * v + axis];
                     return cu != cv ? cu < cv : u < v; // ties by id: a deterministic tree
                   });
  if (!parallel)
  {
    this->BuildNode(begin, mid, centroids, depth + 1, nodes, base, false);
    const std::int32_t right = this->BuildNode(mid, end, centroids, depth + 1, nodes, base, false);
    nodes[index].Start = right;
    nodes[index].Count = 0;
    return index;
  }
  // The two halves are built at once into their own arrays, then laid out as the serial recursion would (left
  // subtree right after its parent, then the right subtree): the tree, hence every query, is the serial one. The
  // build was the largest serial step of a fit onto a 180k-vertex subject.
  std::vector<Node> halves[2];
  auto              threader = itk::MultiThreaderBase::New();
  if (m_NumberOfThreads > 0)
  {
    threader->SetMaximumNumberOfThreads(m_NumberOfThreads);
    threader->SetNumberOfWorkUnits(m_NumberOfThreads);
  }
  threader->ParallelizeArray(
    0,
    2,
    [&](itk::SizeValueType h) {
      halves[h].reserve(static_cast<size_t>(2 * (h == 0 ? mid - begin : end - mid) / LeafSize + 2));
      if (h == 0)
        this->BuildNode(begin, mid, centroids, depth + 1, halves[0], 0, false);
      else
        this->BuildNode(mid, end, centroids, depth + 1, halves[1], 0, false);
    },
    nullptr);
  const auto leftBase = static_cast<std::int32_t>(nodes.size());
  const auto rightBase = leftBase + static_cast<std::int32_t>(halves[0].size());
  for (int h = 0; h < 2; ++h)
  {
    const std::int32_t offset = base + (h == 0 ? leftBase : rightBase);
    for (Node n : halves[h])
    {
      if (n.Count == 0)
      {
        n.Start += offset; // inner node: index of its right child
      }
      nodes.push_back(n);
    }
  }
  nodes[index].Start = base + rightBase;
  nodes[index].Count = 0;
  return index;
}

void
TriangleMeshPointLocator::FindClosestPoint(const double x[3], Result & result, double maximumDistance) const
{
  this->Search(x, nullptr, Pi, result, maximumDistance);
}

void
TriangleMeshPointLocator::FindClosestCompatiblePoint(const double x[3], const double normal[3], double maximumAngle,
                                                     Result & result, double maximumDistance) const
{
  const bool none = (normal[0] == 0.0 && normal[1] == 0.0 && normal[2] == 0.0) || !(maximumAngle < Pi);
  this->Search(x, none ? nullptr : normal, maximumAngle, result, maximumDistance);
}

void
TriangleMeshPointLocator::Search(const double x[3], const double * normal, double maximumAngle, Result & result,
                                 double maximumDistance) const
{
  result = Result{};
  if (m_Nodes.empty())
  {
    return;
  }
  double best =
    std::isfinite(maximumDistance) ? maximumDistance * maximumDistance : std::numeric_limits<double>::infinity();
  std::int32_t bestSlot = -1;
  double       bestPoint[3] = { 0, 0, 0 }, bestBary[3] = { 0, 0, 0 };
  const double queryCos = normal ? std::cos(maximumAngle) : 0.0, querySin = normal ? std::sin(maximumAngle) : 0.0;

  struct Entry
  {
    std::int32_t node;
    double       d2;
  };
  Entry stack[128];
  int   top = 0;
  stack[top++] = { 0, BoxDistance2(m_Nodes[0].Min, m_Nodes[0].Max, x) };
  while (top > 0)
  {
    const Entry e = stack[--top];
    if (e.d2 >= best)
    {
      continue;
    }
    const Node & node = m_Nodes[e.node];
    if (node.Count > 0)
    {
      for (std::int32_t r = node.Start; r < node.Start + node.Count; ++r)
      {
        if (normal)
        {
          // angle(m, normal) < maximumAngle + tolerance  <=>  dot > cos(maximumAngle + tolerance) below π.
          const float * m = m_Normals.data() + 3 * static_cast<size_t>(r);
          if (m[0] == 0.0f && m[1] == 0.0f && m[2] == 0.0f)
          {
            // A degenerate triangle has no orientation, and would otherwise pass every test (dot 0). Its edges are
            // its neighbours' edges, so the closest point is still found on them.
            continue;
          }
          const double dot = m[0] * normal[0] + m[1] * normal[1] + m[2] * normal[2];
          double       bound = queryCos;
          if (!m_Tolerance.empty())
          {
            const float * t = m_Tolerance.data() + 3 * static_cast<size_t>(r);
            bound = (maximumAngle + t[0] >= Pi) ? -2.0 : queryCos * t[1] - querySin * t[2];
          }
          if (!(dot > bound))
          {
            continue;
          }
        }
        double q[3], b[3];
        ClosestPointOnTriangle(x, m_Points.data() + 9 * r, q, b);
        const double d2 = (q[0] - x[0]) * (q[0] - x[0]) + (q[1] - x[1]) * (q[1] - x[1]) + (q[2] - x[2]) * (q[2] - x[2]);
        if (d2 < best)
        {
          best = d2;
          bestSlot = r;
          std::copy(q, q + 3, bestPoint);
          std::copy(b, b + 3, bestBary);
        }
      }
      continue;
    }
    const std::int32_t left = e.node + 1, right = node.Start;
    const double       dl = BoxDistance2(m_Nodes[left].Min, m_Nodes[left].Max, x);
    const double       dr = BoxDistance2(m_Nodes[right].Min, m_Nodes[right].Max, x);
    // Push the farther child first so that the nearer one is explored first and tightens `best`.
    if (dl <= dr)
    {
      if (dr < best)
        stack[top++] = { right, dr };
      if (dl < best)
        stack[top++] = { left, dl };
    }
    else
    {
      if (dl < best)
        stack[top++] = { left, dl };
      if (dr < best)
        stack[top++] = { right, dr };
    }
  }
  if (bestSlot < 0)
  {
    return;
  }
  result.SquaredDistance = best;
  std::copy(bestPoint, bestPoint + 3, result.Point);
  std::copy(bestBary, bestBary + 3, result.Barycentric);
  result.Triangle = m_Order[bestSlot];
  const std::uint8_t flags = m_Boundary[bestSlot];
  if (flags)
  {
    int zeros = 0, zeroAt = -1, oneAt = -1;
    for (int k = 0; k < 3; ++k)
    {
      if (bestBary[k] == 0.0)
      {
        ++zeros;
        zeroAt = k;
      }
      else
      {
        oneAt = k;
      }
    }
    if (zeros == 2)
    {
      result.OnBoundary = (flags >> (3 + oneAt)) & 1u;
    }
    else if (zeros == 1)
    {
      result.OnBoundary = (flags >> ((zeroAt + 1) % 3)) & 1u; // the edge opposite vertex zeroAt
    }
  }
}

namespace
{
/** Calls row(i) for i in [0, n), in chunks of 256 rows over ITK's threads (`threads` 0: ITK's default). */
template <typename Row>
void
ForEachRow(unsigned int threads, Eigen::Index n, Row && row)
{
  auto threader = itk::MultiThreaderBase::New();
  if (threads > 0)
  {
    threader->SetMaximumNumberOfThreads(threads);
    threader->SetNumberOfWorkUnits(threads);
  }
  constexpr Eigen::Index chunk = 256;
  threader->ParallelizeArray(
    0,
    static_cast<itk::SizeValueType>((n + chunk - 1) / chunk),
    [&](itk::SizeValueType c) {
      const Eigen::Index end = std::min<Eigen::Index>(n, (static_cast<Eigen::Index>(c) + 1) * chunk);
      for (Eigen::Index i = static_cast<Eigen::Index>(c) * chunk; i < end; ++i)
      {
        row(i);
      }
    },
    nullptr);
}
} // namespace

namespace
{
// Slab test of the segment a + t (b - a), t in [0, 1], against a box.
bool
SegmentMeetsBox(const float * lo, const float * hi, const double a[3], const double d[3])
{
  double t0 = 0.0, t1 = 1.0;
  for (int k = 0; k < 3; ++k)
  {
    if (std::abs(d[k]) < 1e-300)
    {
      if (a[k] < lo[k] || a[k] > hi[k])
      {
        return false;
      }
      continue;
    }
    double u = (lo[k] - a[k]) / d[k], v = (hi[k] - a[k]) / d[k];
    if (u > v)
    {
      std::swap(u, v);
    }
    t0 = std::max(t0, u);
    t1 = std::min(t1, v);
    if (t0 > t1)
    {
      return false;
    }
  }
  return true;
}

// Moller-Trumbore, both sides, t in [0, 1].
bool
SegmentMeetsTriangle(const double * p, const double a[3], const double d[3])
{
  const double e1[3] = { p[3] - p[0], p[4] - p[1], p[5] - p[2] }, e2[3] = { p[6] - p[0], p[7] - p[1], p[8] - p[2] };
  const double h[3] = { d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2], d[0] * e2[1] - d[1] * e2[0] };
  const double det = e1[0] * h[0] + e1[1] * h[1] + e1[2] * h[2];
  if (std::abs(det) < 1e-14)
  {
    return false; // parallel (or degenerate): a grazing segment is not a crossing
  }
  const double inv = 1.0 / det, s[3] = { a[0] - p[0], a[1] - p[1], a[2] - p[2] };
  const double u = inv * (s[0] * h[0] + s[1] * h[1] + s[2] * h[2]);
  if (u < 0.0 || u > 1.0)
  {
    return false;
  }
  const double q[3] = { s[1] * e1[2] - s[2] * e1[1], s[2] * e1[0] - s[0] * e1[2], s[0] * e1[1] - s[1] * e1[0] };
  const double v = inv * (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]);
  if (v < 0.0 || u + v > 1.0)
  {
    return false;
  }
  const double t = inv * (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]);
  return t >= 0.0 && t <= 1.0;
}
} // namespace

namespace
{
/** Visits the triangles (tree slots) the segment a + t d, t in [0, 1], meets until `visit` returns false. */
template <typename Node, typename Visit>
void
ForEachSegmentHit(const std::vector<Node> & nodes, const std::vector<double> & points, const double a[3],
                  const double d[3], Visit && visit)
{
  if (nodes.empty())
  {
    return;
  }
  std::int32_t stack[128];
  int          top = 0;
  stack[top++] = 0;
  while (top > 0)
  {
    const std::int32_t index = stack[--top];
    const Node &       node = nodes[static_cast<size_t>(index)];
    if (!SegmentMeetsBox(node.Min, node.Max, a, d))
    {
      continue;
    }
    if (node.Count > 0)
    {
      for (std::int32_t r = node.Start; r < node.Start + node.Count; ++r)
      {
        if (SegmentMeetsTriangle(points.data() + 9 * static_cast<size_t>(r), a, d) && !visit(r))
        {
          return;
        }
      }
      continue;
    }
    stack[top++] = node.Start;
    stack[top++] = index + 1;
  }
}
} // namespace

bool
TriangleMeshPointLocator::IntersectsSegment(const double a[3], const double b[3]) const
{
  const double d[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
  bool         hit = false;
  ForEachSegmentHit(m_Nodes, m_Points, a, d, [&hit](std::int32_t) {
    hit = true;
    return false;
  });
  return hit;
}

int
TriangleMeshPointLocator::CountSegmentCrossings(const double a[3], const double b[3]) const
{
  const double d[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
  int          count = 0;
  ForEachSegmentHit(m_Nodes, m_Points, a, d, [&count](std::int32_t) {
    ++count;
    return true;
  });
  return count;
}

void
TriangleMeshPointLocator::IntersectSegments(const PointArrayType & from, const PointArrayType & to,
                                            std::vector<char> & hits) const
{
  hits.assign(static_cast<size_t>(from.rows()), 0);
  ForEachRow(m_NumberOfThreads, from.rows(), [&](Eigen::Index i) {
    const double a[3] = { from(i, 0), from(i, 1), from(i, 2) }, b[3] = { to(i, 0), to(i, 1), to(i, 2) };
    hits[static_cast<size_t>(i)] = this->IntersectsSegment(a, b);
  });
}

void
TriangleMeshPointLocator::FindClosestPoints(const PointArrayType & queries, std::vector<Result> & results,
                                            double maximumDistance) const
{
  results.resize(static_cast<size_t>(queries.rows()));
  ForEachRow(m_NumberOfThreads, queries.rows(), [&](Eigen::Index i) {
    const double x[3] = { queries(i, 0), queries(i, 1), queries(i, 2) };
    this->FindClosestPoint(x, results[static_cast<size_t>(i)], maximumDistance);
  });
}

void
TriangleMeshPointLocator::FindClosestCompatiblePoints(const PointArrayType & queries, const PointArrayType & normals,
                                                      const std::vector<double> & maximumAngles,
                                                      std::vector<Result> & results, double maximumDistance) const
{
  if (normals.rows() != queries.rows() || static_cast<Eigen::Index>(maximumAngles.size()) != queries.rows())
  {
    cfThrowMacro("closest-point locator: " << normals.rows() << " normals and " << maximumAngles.size()
                                           << " angles for " << queries.rows() << " queries");
  }
  results.resize(static_cast<size_t>(queries.rows()));
  ForEachRow(m_NumberOfThreads, queries.rows(), [&](Eigen::Index i) {
    const double x[3] = { queries(i, 0), queries(i, 1), queries(i, 2) };
    const double m[3] = { normals(i, 0), normals(i, 1), normals(i, 2) };
    this->FindClosestCompatiblePoint(
      x, m, maximumAngles[static_cast<size_t>(i)], results[static_cast<size_t>(i)], maximumDistance);
  });
}

void
TriangleMeshPointLocator::GetTriangleNormal(IndexType triangle, double normal[3]) const
{
  const double * t = m_Points.data() + 9 * m_Slot[static_cast<size_t>(triangle)];
  const double   e1[3] = { t[3] - t[0], t[4] - t[1], t[5] - t[2] };
  const double   e2[3] = { t[6] - t[0], t[7] - t[1], t[8] - t[2] };
  double         n[3] = { e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0] };
  const double   len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  for (int a = 0; a < 3; ++a)
  {
    normal[a] = len > 0 ? n[a] / len : 0.0;
  }
}

void
TriangleMeshPointLocator::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "NumberOfTriangles: " << this->GetNumberOfTriangles() << '\n';
  os << indent << "NumberOfNodes: " << m_Nodes.size() << '\n';
  os << indent << "NumberOfThreads: " << m_NumberOfThreads << '\n';
}
} // namespace cf
