#include "cfMeshToMeshRegistrationFilter.h"
#include "cfTemplatePoseSearch.h"

#include "cfMacro.h"
#include "cfMeshMeasures.h"
#include "cfSparseLevenbergMarquardtOptimizer.h"
#include "cfTriangleMeshPointLocator.h"

#include "itkMultiThreaderBase.h"
#include "itkVersor.h"

#include <Eigen/Dense>
#include <Eigen/SVD>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

namespace cf
{
namespace
{
using PointArrayType = TriangleMesh::PointArrayType;
using LocatorType = TriangleMeshPointLocator;
using ResultType = LocatorType::Result;
using SparseMatrixType = SparseLevenbergMarquardtOptimizer::SparseMatrixType;
using VectorType = SparseLevenbergMarquardtOptimizer::VectorType;
using Triplet = Eigen::Triplet<double>;

/** Runs f(begin, end) over [0, n) in chunks on ITK's pool; every index is handled by exactly one call, so results
 * written per index do not depend on the thread count. */
template <typename F>
void
ParallelFor(Eigen::Index n, unsigned int threads, F && f)
{
  if (n <= 0)
  {
    return;
  }
  auto threader = itk::MultiThreaderBase::New();
  if (threads > 0)
  {
    threader->SetMaximumNumberOfThreads(threads);
    threader->SetNumberOfWorkUnits(threads);
  }
  const Eigen::Index chunk = 128;
  threader->ParallelizeArray(
    0,
    static_cast<itk::SizeValueType>((n + chunk - 1) / chunk),
    [&](itk::SizeValueType c) {
      const Eigen::Index begin = static_cast<Eigen::Index>(c) * chunk;
      f(begin, std::min(n, begin + chunk));
    },
    nullptr);
}

double
Quantile(std::vector<double> v, double q)
{
  if (v.empty())
  {
    return 0.0;
  }
  const size_t k = static_cast<size_t>(std::floor(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

/** Weighted similarity (Umeyama) from src to dst: dst ≈ s·R·src + t. */
void
WeightedSimilarity(const std::vector<Eigen::Vector3d> & src, const std::vector<Eigen::Vector3d> & dst,
                   const std::vector<double> & w, bool scale, Eigen::Matrix3d & A, Eigen::Vector3d & t)
{
  double          W = 0;
  Eigen::Vector3d mx = Eigen::Vector3d::Zero(), my = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < src.size(); ++i)
  {
    W += w[i];
    mx += w[i] * src[i];
    my += w[i] * dst[i];
  }
  mx /= W;
  my /= W;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  double          varX = 0;
  for (size_t i = 0; i < src.size(); ++i)
  {
    C += w[i] * (dst[i] - my) * (src[i] - mx).transpose();
    varX += w[i] * (src[i] - mx).squaredNorm();
  }
  C /= W;
  varX /= W;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d                   d(1, 1, (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1);
  const Eigen::Matrix3d             R = svd.matrixU() * d.asDiagonal() * svd.matrixV().transpose();
  const double                      s = scale && varX > 0 ? svd.singularValues().dot(d) / varX : 1.0;
  A = s * R;
  t = my - A * mx;
}

/** At most `count` indices spread evenly over [0, n). */
std::vector<Eigen::Index>
StridedSubset(Eigen::Index n, Eigen::Index count)
{
  const Eigen::Index        m = std::min(n, count);
  std::vector<Eigen::Index> ids(static_cast<size_t>(m));
  for (Eigen::Index k = 0; k < m; ++k)
  {
    ids[static_cast<size_t>(k)] = k * n / m;
  }
  return ids;
}

/** Area-weighted unit vertex normals of points P with triangles `tri`, and how far each normal can be trusted: the
 * largest angle between a vertex's normal and the normals of its faces (π for a vertex whose faces all have zero area),
 * and per triangle the largest of its vertices'. A smooth surface has a few degrees; a crease or the rim of a plate
 * of zero thickness (the phantom's cranium template has such walls, with coincident vertices) tens to 180. Serial: a
 * few thousand triangles per call, and the sums stay in a fixed order. */
void
NormalCones(const PointArrayType & P, const TriangleMesh::TriangleArrayType & tri, PointArrayType & n,
            std::vector<double> & vertexSpread, std::vector<double> & triangleSpread,
            const std::vector<char> * twoSided = nullptr)
{
  constexpr double Pi = 3.14159265358979323846;
  n.setZero(P.rows(), 3);
  PointArrayType faces(tri.rows(), 3);
  for (Eigen::Index f = 0; f < tri.rows(); ++f)
  {
    const Eigen::RowVector3d w = (P.row(tri(f, 1)) - P.row(tri(f, 0))).cross(P.row(tri(f, 2)) - P.row(tri(f, 0)));
    for (int k = 0; k < 3; ++k)
    {
      n.row(tri(f, k)) += w;
    }
    const double len = w.norm();
    faces.row(f) = len > 0 ? Eigen::RowVector3d(w / len) : Eigen::RowVector3d::Zero();
  }
  for (Eigen::Index i = 0; i < n.rows(); ++i)
  {
    const double len = n.row(i).norm();
    if (len > 0)
    {
      n.row(i) /= len;
    }
  }
  vertexSpread.assign(static_cast<size_t>(P.rows()), 0.0);
  std::vector<char> seen(static_cast<size_t>(P.rows()), 0);
  for (Eigen::Index f = 0; f < tri.rows(); ++f)
  {
    if (faces.row(f).squaredNorm() == 0)
    {
      continue;
    }
    for (int k = 0; k < 3; ++k)
    {
      const auto   v = static_cast<size_t>(tri(f, k));
      const double c = std::max(-1.0, std::min(1.0, n.row(tri(f, k)).dot(faces.row(f))));
      vertexSpread[v] = std::max(vertexSpread[v], std::acos(c));
      seen[v] = 1;
    }
  }
  for (size_t v = 0; v < seen.size(); ++v)
  {
    if (!seen[v] || n.row(static_cast<Eigen::Index>(v)).squaredNorm() == 0 || (twoSided && (*twoSided)[v]))
    {
      vertexSpread[v] = Pi;
    }
  }
  triangleSpread.resize(static_cast<size_t>(tri.rows()));
  for (Eigen::Index f = 0; f < tri.rows(); ++f)
  {
    triangleSpread[static_cast<size_t>(f)] = std::max({ vertexSpread[static_cast<size_t>(tri(f, 0))],
                                                        vertexSpread[static_cast<size_t>(tri(f, 1))],
                                                        vertexSpread[static_cast<size_t>(tri(f, 2))] });
  }
}

/** Template vertices and subject points per ICP iteration of the similarity start. */
constexpr Eigen::Index SimilaritySamples = 2000;

inline Eigen::Vector3d
Row(const PointArrayType & p, Eigen::Index i)
{
  return p.row(i).transpose();
}

inline OctreeTrilinearTransform::InputPointType
ToPoint(const double * x)
{
  OctreeTrilinearTransform::InputPointType p;
  p[0] = x[0];
  p[1] = x[1];
  p[2] = x[2];
  return p;
}
} // namespace

/** State of one GenerateData() run. */
class MeshToMeshRegistrationFilter::Implementation
{
public:
  const MeshToMeshRegistrationFilter & F;
  const TriangleMesh &                 Template;
  const TriangleMesh &                 Subject;
  TransformType *                      T;
  unsigned int                         Threads;

  PointArrayType X;             // template vertices
  PointArrayType S;             // subject samples (symmetric term)
  PointArrayType SampleNormals; // subject vertex normals at the samples
  PointArrayType SubjectVertexNormals;
  PointArrayType SubjectNormals; // per subject triangle
  // Orientation compatibility (MaximumNormalAngle): pairs only between points whose normals agree.
  bool                         NormalRule{ false };
  double                       MaximumAngle{ 0.0 }; // radians
  LocatorType::Pointer         SubjectLocator;
  std::vector<Eigen::Vector3d> LandmarkX, LandmarkS;
  std::string                  Warning; // for the filter to issue (itkWarningMacro needs the filter)
  bool                         ClosedTemplate{ false };

  // Pair selection, refreshed after each accepted step.
  std::vector<char>            ForwardMask, SymmetricMask;
  std::vector<double>          ForwardDistance, SymmetricDistance;
  std::vector<Eigen::Vector3d> SymmetricTemplatePoint; // template-space position of each sample's counterpart
  std::vector<Eigen::Vector3d> ForwardPoint;           // closest subject point of each template vertex
  double TauForward{ std::numeric_limits<double>::infinity() }, TauSymmetric{ std::numeric_limits<double>::infinity() };
  double SymmetricRejection{ std::numeric_limits<double>::infinity() };

  // Current level.
  unsigned int                                       Level{ 0 };
  std::int64_t                                       Offset{ 0 };
  Eigen::Index                                       NumberOfUnknowns{ 0 };
  std::vector<std::pair<std::int64_t, std::int64_t>> Edges; // local node ranks; second -1 = fixed (inactive) node
  PointArrayType                                     SimilarityNormals; // template triangle normals under S only
  double                                             LandmarkWeight{ 0 }, RegularizationWeight{ 0 };
  unsigned int                                       Evaluations{ 0 }, Iterations{ 0 }, SimilarityIterationsDone{ 0 };
  std::string                                        StartName;
  double PoseSearchScore{ 0 }, PoseSearchRotation{ 0 }, PoseSearchSeconds{ 0 };
  // Seconds spent per stage, printed with DebugOn() (how the time of a fit was found, see README.md).
  std::map<std::string, double> Seconds;
  using Clock = std::chrono::steady_clock;
  void
  Charge(const char * stage, Clock::time_point & since)
  {
    const auto now = Clock::now();
    Seconds[stage] += std::chrono::duration<double>(now - since).count();
    since = now;
  }
  std::vector<Triplet>    ForwardTriplets, SymmetricTriplets, AllTriplets;
  std::vector<int>        ForwardCount, SymmetricCount;
  std::vector<ResultType> LastForward, LastSymmetric; // closest points of the last evaluation

  Implementation(const MeshToMeshRegistrationFilter & f, const TriangleMesh & t, const TriangleMesh & s,
                 TransformType * transform)
    : F(f)
    , Template(t)
    , Subject(s)
    , T(transform)
    , Threads(f.GetNumberOfThreads())
  {
    X = Template.GetPoints();
  }

  void
  Deform(PointArrayType & Y) const
  {
    Y.resize(X.rows(), 3);
    ParallelFor(X.rows(), Threads, [&](Eigen::Index b, Eigen::Index e) {
      for (Eigen::Index i = b; i < e; ++i)
      {
        const auto y = T->TransformPoint(ToPoint(X.data() + 3 * i));
        Y(i, 0) = y[0];
        Y(i, 1) = y[1];
        Y(i, 2) = y[2];
      }
    });
  }

  /** The deformed template's locator: built once, then refitted to the new vertex positions. */
  LocatorType *
  TemplateLocator(const PointArrayType & Y)
  {
    if (!DeformedTemplateLocator)
    {
      DeformedTemplateLocator = LocatorType::New();
      DeformedTemplateLocator->SetNumberOfThreads(Threads);
      DeformedTemplateLocator->Build(Y, Template.GetTriangles(), true);
    }
    else
    {
      DeformedTemplateLocator->UpdatePoints(Y);
    }
    if (NormalRule)
    {
      PointArrayType      n;
      std::vector<double> vertexSpread;
      NormalCones(Y, Template.GetTriangles(), n, vertexSpread, TemplateTriangleSpread, &TwoSided);
      DeformedTemplateLocator->SetOrientationTolerances(TemplateTriangleSpread);
    }
    return DeformedTemplateLocator;
  }
  LocatorType::Pointer DeformedTemplateLocator;
  std::vector<double>  TemplateTriangleSpread;
  // Template vertices on a wall thinner than ThinWall (the template's own opposite-facing surface that close): a CT
  // does not resolve the wall's two sides, and a wall of zero thickness (coincident vertices, as in the phantom's
  // cranium template) cannot lie on both, so the normal rule is not applied there.
  std::vector<char>       TwoSided;
  static constexpr double ThinWall = 1.0;

  void
  FindTwoSidedVertices()
  {
    TwoSided.assign(static_cast<size_t>(X.rows()), 0);
    if (!NormalRule)
    {
      return;
    }
    auto locator = LocatorType::New();
    locator->SetNumberOfThreads(Threads);
    locator->Build(X, Template.GetTriangles());
    PointArrayType      n;
    std::vector<double> vertexSpread, triangleSpread;
    NormalCones(X, Template.GetTriangles(), n, vertexSpread, triangleSpread);
    const PointArrayType    reversed = -n;
    std::vector<ResultType> res;
    locator->FindClosestCompatiblePoints(
      X, reversed, std::vector<double>(static_cast<size_t>(X.rows()), MaximumAngle), res, ThinWall);
    for (size_t i = 0; i < res.size(); ++i)
    {
      TwoSided[i] = res[i].Found();
    }
  }

  /** Closest (compatible, with the normal rule) subject points of the rows `ids` of the deformed template Y (all
   * rows when `ids` is null). */
  void
  QuerySubject(const PointArrayType & Y, const std::vector<Eigen::Index> * ids, std::vector<ResultType> & res,
               double limit) const
  {
    PointArrayType Q;
    if (ids)
    {
      Q.resize(static_cast<Eigen::Index>(ids->size()), 3);
      for (size_t k = 0; k < ids->size(); ++k)
      {
        Q.row(static_cast<Eigen::Index>(k)) = Y.row((*ids)[k]);
      }
    }
    const PointArrayType & queries = ids ? Q : Y;
    if (!NormalRule)
    {
      SubjectLocator->FindClosestPoints(queries, res, limit);
      return;
    }
    PointArrayType      n;
    std::vector<double> spread, triangleSpread;
    NormalCones(Y, Template.GetTriangles(), n, spread, triangleSpread, &TwoSided);
    const size_t        count = ids ? ids->size() : static_cast<size_t>(Y.rows());
    PointArrayType      m(static_cast<Eigen::Index>(count), 3);
    std::vector<double> angle(count);
    for (size_t k = 0; k < count; ++k)
    {
      const Eigen::Index v = ids ? (*ids)[k] : static_cast<Eigen::Index>(k);
      m.row(static_cast<Eigen::Index>(k)) = n.row(v);
      angle[k] = MaximumAngle + spread[static_cast<size_t>(v)];
    }
    SubjectLocator->FindClosestCompatiblePoints(queries, m, angle, res, limit);
  }

  /** Closest (compatible) points on the deformed template (its locator must be up to date) of subject samples. */
  void
  QueryTemplate(LocatorType * locator, const PointArrayType & samples, const PointArrayType & normals,
                std::vector<ResultType> & res, double limit) const
  {
    if (NormalRule)
    {
      locator->FindClosestCompatiblePoints(
        samples, normals, std::vector<double>(static_cast<size_t>(samples.rows()), MaximumAngle), res, limit);
    }
    else
    {
      locator->FindClosestPoints(samples, res, limit);
    }
  }

  /** Leaves out (clears `usable[j]`) the subject samples that lie behind another part of the subject as seen from
   * their counterpart on the deformed template Y, by two tests. (1) The sample is inside the template (for a closed
   * template: inside the solid, by the parity of a ray's crossings; for an open one: behind its counterpart's face) and
   * the subject has a compatible point at less than half the sample's distance (minus MinimumRejectionDistance) from
   * that counterpart: the inner table, endocranial base, sinus walls, turbinates and the inner walls of the temporal
   * squama inside an outer-surface template that already lies on the outer surface there. (2) The line of sight from
   * the counterpart to the sample crosses the subject's surface farther than MinimumRejectionDistance from the
   * counterpart. A template too large for its subject keeps its pairs (its counterparts see their samples across empty
   * space, and their nearest subject points are about as far as the samples), and so do the parts of the subject the
   * template has still to cover (outside it, or seen through the solid from inside a protrusion). The deformed
   * template's locator must be up to date (it is after QueryTemplate). */
  void
  RejectOccludedSamples(const PointArrayType & Y, const PointArrayType & samples, const std::vector<ResultType> & res,
                        std::vector<char> & usable) const
  {
    if (!F.GetRejectOccludedSubjectPoints())
    {
      return;
    }
    const auto &              tri = Template.GetTriangles();
    const double              margin = F.GetMinimumRejectionDistance();
    constexpr double          sampleEnd = 0.5; // the sample's own triangles touch the line of sight at its end
    std::vector<Eigen::Index> sighted;
    PointArrayType            from(static_cast<Eigen::Index>(res.size()), 3), to(from.rows(), 3);
    for (size_t j = 0; j < res.size(); ++j)
    {
      const double d = res[j].Found() ? std::sqrt(res[j].SquaredDistance) : 0.0;
      if (!usable[j] || d <= margin + sampleEnd)
      {
        continue;
      }
      const Eigen::Vector3d c(res[j].Point[0], res[j].Point[1], res[j].Point[2]);
      const Eigen::Vector3d x = Row(samples, static_cast<Eigen::Index>(j));
      const Eigen::Vector3d u = (x - c) / d;
      const auto            k = static_cast<Eigen::Index>(sighted.size());
      from.row(k) = (c + margin * u).transpose();
      to.row(k) = (x - sampleEnd * u).transpose();
      sighted.push_back(static_cast<Eigen::Index>(j));
    }
    if (sighted.empty())
    {
      return;
    }
    from.conservativeResize(static_cast<Eigen::Index>(sighted.size()), 3);
    to.conservativeResize(from.rows(), 3);
    std::vector<char> crossed;
    SubjectLocator->IntersectSegments(from, to, crossed);

    // Inside the template: the parity of a ray to beyond the deformed template's box (a direction off the axes and
    // the diagonals, so that it rarely runs through an edge).
    std::vector<char>     inside(sighted.size(), 0);
    const double          reach = 2.0 * (Y.colwise().maxCoeff() - Y.colwise().minCoeff()).norm();
    const Eigen::Vector3d ray = Eigen::Vector3d(0.5406, 0.6014, 0.5882).normalized() * reach;
    ParallelFor(static_cast<Eigen::Index>(sighted.size()), Threads, [&](Eigen::Index b, Eigen::Index e) {
      for (Eigen::Index k = b; k < e; ++k)
      {
        const Eigen::Index j = sighted[static_cast<size_t>(k)];
        const ResultType & q = res[static_cast<size_t>(j)];
        const double       x[3] = { samples(j, 0), samples(j, 1), samples(j, 2) };
        if (ClosedTemplate)
        {
          const double far[3] = { x[0] + ray[0], x[1] + ray[1], x[2] + ray[2] };
          inside[static_cast<size_t>(k)] = DeformedTemplateLocator->CountSegmentCrossings(x, far) % 2 == 1;
        }
        else
        {
          const Eigen::Index    f = q.Triangle;
          const Eigen::Vector3d n =
            (Row(Y, tri(f, 1)) - Row(Y, tri(f, 0))).cross(Row(Y, tri(f, 2)) - Row(Y, tri(f, 0)));
          inside[static_cast<size_t>(k)] =
            (Row(samples, j) - Eigen::Vector3d(q.Point[0], q.Point[1], q.Point[2])).dot(n) < 0;
        }
      }
    });
    std::vector<Eigen::Index> behind;
    std::vector<double>       within;
    PointArrayType            Q(static_cast<Eigen::Index>(sighted.size()), 3), Nq(Q.rows(), 3);
    double                    limit = 0;
    for (size_t k = 0; k < sighted.size(); ++k)
    {
      const Eigen::Index j = sighted[k];
      if (crossed[k])
      {
        usable[static_cast<size_t>(j)] = 0;
        continue;
      }
      if (!inside[k])
      {
        continue;
      }
      const ResultType &    q = res[static_cast<size_t>(j)];
      const Eigen::Index    f = q.Triangle;
      const Eigen::Vector3d n = (Row(Y, tri(f, 1)) - Row(Y, tri(f, 0))).cross(Row(Y, tri(f, 2)) - Row(Y, tri(f, 0)));
      const auto            h = static_cast<Eigen::Index>(behind.size());
      Q.row(h) << q.Point[0], q.Point[1], q.Point[2];
      Nq.row(h) = n.norm() > 0 ? Eigen::RowVector3d(n.normalized().transpose()) : Eigen::RowVector3d::Zero();
      behind.push_back(j);
      within.push_back(0.5 * (std::sqrt(q.SquaredDistance) - margin));
      limit = std::max(limit, within.back());
    }
    if (behind.empty())
    {
      return;
    }
    Q.conservativeResize(static_cast<Eigen::Index>(behind.size()), 3);
    Nq.conservativeResize(Q.rows(), 3);
    std::vector<ResultType> nearer;
    if (NormalRule)
    {
      SubjectLocator->FindClosestCompatiblePoints(
        Q, Nq, std::vector<double>(behind.size(), MaximumAngle), nearer, limit);
    }
    else
    {
      SubjectLocator->FindClosestPoints(Q, nearer, limit);
    }
    for (size_t k = 0; k < behind.size(); ++k)
    {
      if (nearer[k].Found() && std::sqrt(nearer[k].SquaredDistance) < within[k])
      {
        usable[static_cast<size_t>(behind[k])] = 0;
      }
    }
  }

  double
  Tau(const std::vector<double> & d, const std::vector<char> & usable) const
  {
    std::vector<double> v;
    for (size_t i = 0; i < d.size(); ++i)
    {
      if (usable[i])
      {
        v.push_back(d[i]);
      }
    }
    return std::max(F.GetMinimumRejectionDistance(), F.GetRejectionFactor() * Quantile(v, 0.5));
  }

  /** Closest points at the current transform: distances, thresholds and the pairs that take part. With
   * `reuseLastEvaluation`, the closest points found by the last cost evaluation (at the current transform, searched
   * up to the thresholds) are used instead of new queries: it halves the queries of a level. */
  void
  RefreshPairs(bool reuseLastEvaluation = false)
  {
    PointArrayType          Y;
    std::vector<ResultType> res;
    const double            limitF =
      reuseLastEvaluation ? TauForward : (std::isfinite(TauForward) ? 4.0 * TauForward : TauForward);
    // The symmetric threshold is a constant (below), so searching beyond it finds only pairs that are dropped.
    const double limitS = SymmetricRejection;
    if (reuseLastEvaluation)
    {
      res = LastForward;
    }
    else
    {
      this->Deform(Y);
      // Searching only up to a few thresholds keeps queries cheap; points beyond are rejected anyway.
      this->QuerySubject(Y, nullptr, res, limitF);
    }
    const auto n = static_cast<size_t>(X.rows());
    ForwardDistance.resize(n);
    ForwardPoint.resize(n);
    std::vector<char> usable(n);
    for (size_t i = 0; i < n; ++i)
    {
      ForwardDistance[i] = res[i].Found() ? std::sqrt(res[i].SquaredDistance) : limitF;
      ForwardPoint[i] = Eigen::Vector3d(res[i].Point[0], res[i].Point[1], res[i].Point[2]);
      usable[i] = res[i].Found() && !(F.GetRejectSubjectBoundary() && res[i].OnBoundary);
    }
    TauForward = this->Tau(ForwardDistance, usable);
    ForwardMask.resize(n);
    for (size_t i = 0; i < n; ++i)
    {
      ForwardMask[i] = usable[i] && ForwardDistance[i] <= TauForward;
    }
    if (!F.GetSymmetric())
    {
      return;
    }
    if (reuseLastEvaluation)
    {
      res = LastSymmetric;
    }
    else
    {
      this->QueryTemplate(this->TemplateLocator(Y), S, SampleNormals, res, limitS);
    }
    const auto m = static_cast<size_t>(S.rows());
    SymmetricDistance.resize(m);
    SymmetricTemplatePoint.resize(m);
    usable.resize(m);
    const auto & tri = Template.GetTriangles();
    for (size_t j = 0; j < m; ++j)
    {
      SymmetricDistance[j] = res[j].Found() ? std::sqrt(res[j].SquaredDistance) : limitS;
      usable[j] = res[j].Found() && !res[j].OnBoundary;
      if (!usable[j])
      {
        SymmetricTemplatePoint[j].setZero();
        continue;
      }
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      for (int k = 0; k < 3; ++k)
      {
        p += res[j].Barycentric[k] * Row(X, tri(res[j].Triangle, k));
      }
      SymmetricTemplatePoint[j] = p;
    }
    if (reuseLastEvaluation)
    {
      this->Deform(Y);
    }
    this->RejectOccludedSamples(Y, S, res, usable);
    // The symmetric term exists to pull the template over the parts of the subject it does not cover yet, which
    // are far by definition: a median-based threshold would discard exactly them (cone-on-sphere test). So only
    // the open boundary and an absolute distance reject subject points here.
    TauSymmetric = SymmetricRejection;
    SymmetricMask.resize(m);
    for (size_t j = 0; j < m; ++j)
    {
      SymmetricMask[j] = usable[j] && SymmetricDistance[j] <= TauSymmetric;
    }
  }

  void
  SetSimilarity(const Eigen::Matrix3d & A, const Eigen::Vector3d & t)
  {
    const double              s = std::cbrt(A.determinant());
    const Eigen::Matrix3d     R = A / s;
    itk::Matrix<double, 3, 3> m;
    for (int r = 0; r < 3; ++r)
    {
      for (int c = 0; c < 3; ++c)
      {
        m(r, c) = R(r, c);
      }
    }
    itk::Versor<double> versor;
    versor.Set(m);
    double q[3] = { versor.GetX(), versor.GetY(), versor.GetZ() };
    if (versor.GetW() < 0)
    {
      q[0] = -q[0];
      q[1] = -q[1];
      q[2] = -q[2];
    }
    const auto                                             c = T->GetCenter();
    Eigen::Vector3d                                        ce(c[0], c[1], c[2]);
    const Eigen::Vector3d                                  translation = A * ce + t - ce;
    TransformType::SimilarityTransformType::ParametersType p(7);
    p[0] = q[0];
    p[1] = q[1];
    p[2] = q[2];
    p[3] = translation[0];
    p[4] = translation[1];
    p[5] = translation[2];
    p[6] = s;
    T->SetSimilarityParameters(p);
  }

  void
  Similarity()
  {
    // Start: landmarks when three or more are paired, else the initial pose, else the Start mode.
    Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    if (LandmarkX.size() >= 3)
    {
      WeightedSimilarity(LandmarkX, LandmarkS, std::vector<double>(LandmarkX.size(), 1.0), F.GetEstimateScale(), A, t);
      StartName = "landmarks";
    }
    else if (F.HasInitialPose())
    {
      A = F.GetInitialMatrix();
      t = F.GetInitialOffset();
      StartName = "initial pose";
    }
    else if (F.GetStart() == RegistrationStart::Centroids)
    {
      t = Eigen::Vector3d(Subject.GetPoints().colwise().mean().transpose()) -
          Eigen::Vector3d(X.colwise().mean().transpose());
      StartName = "centroids";
    }
    else if (F.GetStart() == RegistrationStart::PoseSearch)
    {
      auto search = TemplatePoseSearch::New();
      search->SetTemplate(&Template);
      search->SetSubject(&Subject);
      search->SetSubjectLocator(SubjectLocator);
      search->SetEstimateScale(F.GetEstimateScale());
      search->SetNumberOfThreads(F.GetNumberOfThreads());
      search->SetSubjectName(F.GetFixedMeshName());
      if (F.HasSubjectFieldOfView())
      {
        search->SetFieldOfView(F.GetSubjectFieldOfView());
      }
      const auto searchStart = std::chrono::steady_clock::now();
      search->Compute();
      PoseSearchSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - searchStart).count();
      A = search->GetPose().Matrix;
      t = search->GetPose().Offset;
      PoseSearchScore = search->GetPose().Score;
      PoseSearchRotation = search->GetPose().RotationAngle;
      StartName = "pose search";
    }
    else
    {
      StartName = "identity";
    }
    this->SetSimilarity(A, t);

    // No overlap after the start: the fit would be meaningless, so say so rather than return something.
    {
      const auto   b = Template.GetBounds();
      const double diagonal =
        std::sqrt((b[1] - b[0]) * (b[1] - b[0]) + (b[3] - b[2]) * (b[3] - b[2]) + (b[5] - b[4]) * (b[5] - b[4]));
      PointArrayType Y;
      this->Deform(Y);
      std::vector<ResultType> res;
      SubjectLocator->FindClosestPoints(Y, res, 0.1 * diagonal);
      const auto near = std::count_if(res.begin(), res.end(), [](const ResultType & r) { return r.Found(); });
      if (near < F.GetMinimumOverlapFraction() * static_cast<double>(res.size()))
      {
        cfThrowMacro(F.GetFixedMeshName()
                     << ": no overlap with the template after the " << StartName << " start (" << near << " of "
                     << res.size() << " template vertices within " << 0.1 * diagonal << " mm of the subject)");
      }
      if (NormalRule)
      {
        // Meshes oriented oppositely (an STL with inward normals) would leave the rule almost nothing to pair. Not an
        // error: a template started inside a CT's skull is also nearest to the inner table, and the compatible search
        // finds the outer one.
        PointArrayType      n;
        std::vector<double> vertexSpread, triangleSpread;
        NormalCones(Y, Template.GetTriangles(), n, vertexSpread, triangleSpread);
        std::int64_t opposed = 0;
        for (Eigen::Index i = 0; i < Y.rows(); ++i)
        {
          const auto & q = res[static_cast<size_t>(i)];
          opposed += q.Found() && n.row(i).dot(SubjectNormals.row(q.Triangle)) < 0;
        }
        if (opposed > 0.75 * static_cast<double>(near))
        {
          std::ostringstream os;
          os << F.GetFixedMeshName() << ": " << opposed << " of " << near
             << " template vertices near the subject face away from their closest subject triangle; both meshes need "
                "outward normals for the normal rule (MaximumNormalAngle 180 turns it off)";
          Warning = os.str();
        }
      }
    }

    // ICP on evenly strided subsets: 7 parameters need far fewer pairs than the deformation levels, and the full sets
    // made the similarity start 0.69 s of a 2.0 s face fit (5.7k + 10k closest points per iteration); with 2000 + 2000
    // the fitted similarity differs by well under the fit's own error (README.md, "Measured").
    const auto &   tri = Template.GetTriangles();
    const auto     forwardIds = StridedSubset(X.rows(), SimilaritySamples);
    const auto     symmetricIds = StridedSubset(F.GetSymmetric() ? S.rows() : 0, SimilaritySamples);
    PointArrayType Ss(static_cast<Eigen::Index>(symmetricIds.size()), 3), Ns(Ss.rows(), 3);
    for (size_t j = 0; j < symmetricIds.size(); ++j)
    {
      Ss.row(static_cast<Eigen::Index>(j)) = S.row(symmetricIds[j]);
      Ns.row(static_cast<Eigen::Index>(j)) = SampleNormals.row(symmetricIds[j]);
    }
    double                  tau = std::numeric_limits<double>::infinity();
    double                  previous = std::numeric_limits<double>::infinity();
    PointArrayType          Y;
    std::vector<ResultType> res;
    for (unsigned int it = 0; it < F.GetSimilarityIterations(); ++it)
    {
      this->Deform(Y);
      // Searching only up to a few thresholds keeps queries cheap; points beyond are rejected anyway.
      this->QuerySubject(Y, &forwardIds, res, std::isfinite(tau) ? 4.0 * tau : tau);
      std::vector<double> d(res.size());
      std::vector<char>   usable(res.size());
      for (size_t k = 0; k < res.size(); ++k)
      {
        usable[k] = res[k].Found() && !(F.GetRejectSubjectBoundary() && res[k].OnBoundary);
        d[k] = res[k].Found() ? std::sqrt(res[k].SquaredDistance) : 0.0;
      }
      tau = this->Tau(d, usable);
      std::vector<Eigen::Vector3d> src, dst;
      std::vector<double>          w;
      double                       cost = 0;
      for (size_t k = 0; k < res.size(); ++k)
      {
        if (usable[k] && d[k] <= tau)
        {
          src.push_back(Row(X, forwardIds[k]));
          dst.emplace_back(res[k].Point[0], res[k].Point[1], res[k].Point[2]);
          cost += d[k] * d[k];
        }
      }
      const size_t nf = src.size();
      w.assign(nf, 1.0 / static_cast<double>(std::max<size_t>(1, nf)));
      cost /= static_cast<double>(std::max<size_t>(1, nf));
      if (Ss.rows() > 0)
      {
        this->QueryTemplate(this->TemplateLocator(Y), Ss, Ns, res, SymmetricRejection);
        std::vector<char> usableSample(res.size());
        for (size_t j = 0; j < res.size(); ++j)
        {
          usableSample[j] = res[j].Found() && !res[j].OnBoundary;
        }
        this->RejectOccludedSamples(Y, Ss, res, usableSample);
        const size_t first = src.size();
        for (size_t j = 0; j < res.size(); ++j)
        {
          if (usableSample[j])
          {
            Eigen::Vector3d p = Eigen::Vector3d::Zero();
            for (int k = 0; k < 3; ++k)
            {
              p += res[j].Barycentric[k] * Row(X, tri(res[j].Triangle, k));
            }
            src.push_back(p);
            dst.push_back(Row(Ss, static_cast<Eigen::Index>(j)));
          }
        }
        const size_t ns = src.size() - first;
        w.resize(src.size(), F.GetSymmetricWeight() / static_cast<double>(std::max<size_t>(1, ns)));
      }
      for (size_t k = 0; k < LandmarkX.size(); ++k)
      {
        src.push_back(LandmarkX[k]);
        dst.push_back(LandmarkS[k]);
        w.push_back(F.GetLandmarkWeight() / static_cast<double>(LandmarkX.size()));
      }
      if (src.size() < 4 || nf == 0)
      {
        cfThrowMacro(F.GetFixedMeshName() << ": fewer than 4 template points found a counterpart on the subject");
      }
      WeightedSimilarity(src, dst, w, F.GetEstimateScale(), A, t);
      this->SetSimilarity(A, t);
      ++SimilarityIterationsDone;
      if (std::abs(previous - cost) <= 1e-3 * cost)
      {
        break;
      }
      previous = cost;
    }
    TauForward = tau;
    this->RefreshPairs();
  }

  /** Cubes of `level` to refine: those holding template vertices or subject counterparts farther than the
   * refinement distance, dilated by one cube so the deformation fades out smoothly. */
  std::vector<TransformType::LinearNodeIndex>
  CellsToRefine(unsigned int level) const
  {
    const auto                               c = static_cast<std::int64_t>(1) << level;
    std::set<TransformType::LinearNodeIndex> seeds;
    for (size_t i = 0; i < ForwardMask.size(); ++i)
    {
      if (ForwardMask[i] && ForwardDistance[i] > F.GetRefinementDistance())
      {
        seeds.insert(T->GetCellIndex(level, ToPoint(X.data() + 3 * i)));
      }
    }
    for (size_t j = 0; j < SymmetricMask.size(); ++j)
    {
      if (SymmetricMask[j] && SymmetricDistance[j] > F.GetRefinementDistance())
      {
        seeds.insert(T->GetCellIndex(level, ToPoint(SymmetricTemplatePoint[j].data())));
      }
    }
    std::set<TransformType::LinearNodeIndex> cells;
    for (const auto s : seeds)
    {
      const std::int64_t i = s % c, j = (s / c) % c, k = s / (c * c);
      for (std::int64_t dk = -1; dk <= 1; ++dk)
        for (std::int64_t dj = -1; dj <= 1; ++dj)
          for (std::int64_t di = -1; di <= 1; ++di)
          {
            const std::int64_t a = i + di, b = j + dj, d = k + dk;
            if (a >= 0 && b >= 0 && d >= 0 && a < c && b < c && d < c)
            {
              cells.insert(a + c * (b + c * d));
            }
          }
    }
    return { cells.begin(), cells.end() };
  }

  void
  PrepareLevel(unsigned int level)
  {
    Level = level;
    Offset = T->GetLevelParameterOffset(level);
    const auto & nodes = T->GetActiveNodes(level);
    NumberOfUnknowns = 3 * static_cast<Eigen::Index>(nodes.size());
    const std::int64_t n = T->GetNodesPerAxis(level);
    Edges.clear();
    auto rankOf = [&nodes](std::int64_t node) -> std::int64_t {
      const auto it = std::lower_bound(nodes.begin(), nodes.end(), node);
      return (it != nodes.end() && *it == node) ? static_cast<std::int64_t>(it - nodes.begin()) : -1;
    };
    for (size_t r = 0; r < nodes.size(); ++r)
    {
      const std::int64_t node = nodes[r];
      const std::int64_t idx[3] = { node % n, (node / n) % n, node / (n * n) };
      for (int axis = 0; axis < 3; ++axis)
      {
        for (int sign = -1; sign <= 1; sign += 2)
        {
          std::int64_t nb[3] = { idx[0], idx[1], idx[2] };
          nb[axis] += sign;
          if (nb[axis] < 0 || nb[axis] >= n)
          {
            continue;
          }
          const std::int64_t neighbour = nb[0] + n * (nb[1] + n * nb[2]);
          const std::int64_t rank = rankOf(neighbour);
          if (rank < 0)
          {
            Edges.emplace_back(static_cast<std::int64_t>(r), -1);
          }
          else if (rank > static_cast<std::int64_t>(r))
          {
            Edges.emplace_back(static_cast<std::int64_t>(r), rank);
          }
        }
      }
    }
    FrozenGradient.setZero(CheckPoints.rows(), 9);
    if (level > 0)
    {
      ParallelFor(CheckPoints.rows(), Threads, [&](Eigen::Index b, Eigen::Index e) {
        for (Eigen::Index i = b; i < e; ++i)
        {
          double d[3];
          T->ComputeDeformationAndGradient(CheckPoints.data() + 3 * i, d, FrozenGradient.data() + 9 * i, 0, level - 1);
        }
      });
    }
    LandmarkWeight = F.GetLandmarkWeight() * std::pow(F.GetLandmarkWeightDecay(), level);
    RegularizationWeight =
      F.GetRegularizationWeight() * std::pow(F.GetLevelRegularizationFactor(), level) / static_cast<double>(X.rows());
  }

  void
  SetLevelValues(const VectorType & v)
  {
    auto p = T->GetParameters();
    for (Eigen::Index i = 0; i < v.size(); ++i)
    {
      p[static_cast<unsigned int>(Offset + i)] = v[i];
    }
    T->SetParameters(p);
  }

  VectorType
  GetLevelValues() const
  {
    VectorType v(NumberOfUnknowns);
    for (Eigen::Index i = 0; i < v.size(); ++i)
    {
      v[i] = T->GetParameters()[static_cast<unsigned int>(Offset + i)];
    }
    return v;
  }

  /** Minimum det(I + ∇D) over template vertices and triangle centroids, and the number of flipped triangles. */
  void
  FoldCheck(const PointArrayType & Y, double & minDet, std::int64_t & flipped) const
  {
    // Checked where the template lives (vertices and triangle centroids): cell centres of a freshly refined level
    // can sit in empty space compressed by coarser levels, and rejecting every step for them would stall the fit.
    const PointArrayType & P = CheckPoints;
    std::vector<double>    det(static_cast<size_t>(P.rows()));
    // The coarser levels are frozen while a level is optimised: their gradient is kept per point (PrepareLevel) and
    // only the current level is evaluated (the full sum cost 17 % of a face fit).
    const bool         frozen = FrozenGradient.rows() == P.rows();
    const unsigned int first = frozen ? Level : 0;
    const unsigned int last = frozen ? Level : TransformType::MaximumNumberOfLevels;
    ParallelFor(P.rows(), Threads, [&](Eigen::Index b, Eigen::Index e) {
      for (Eigen::Index i = b; i < e; ++i)
      {
        double d[3], g[9];
        T->ComputeDeformationAndGradient(P.data() + 3 * i, d, g, first, last);
        if (frozen)
        {
          for (int k = 0; k < 9; ++k)
          {
            g[k] += FrozenGradient(i, k);
          }
        }
        const Eigen::Matrix3d G =
          Eigen::Matrix3d::Identity() + Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(g);
        det[static_cast<size_t>(i)] = G.determinant();
      }
    });
    minDet = *std::min_element(det.begin(), det.end());
    flipped = 0;
    const auto & tri = Template.GetTriangles();
    for (Eigen::Index f = 0; f < tri.rows(); ++f)
    {
      const Eigen::Vector3d n = (Row(Y, tri(f, 1)) - Row(Y, tri(f, 0))).cross(Row(Y, tri(f, 2)) - Row(Y, tri(f, 0)));
      if (SimilarityNormals.row(f).squaredNorm() > 0 && n.dot(Row(SimilarityNormals, f)) <= 0)
      {
        ++flipped;
      }
    }
  }

  PointArrayType CheckPoints;
  // ∇D of the levels coarser than Level at each check point (row-major 3×3 per row).
  Eigen::Matrix<double, Eigen::Dynamic, 9, Eigen::RowMajor> FrozenGradient;

  // The last feasible evaluation: its level values and deformed template (closest points in LastForward/Symmetric).
  bool           CacheValid{ false };
  unsigned int   CachedLevel{ 0 };
  VectorType     CachedValues;
  PointArrayType CachedY;

  void
  ComputeSimilarityNormals()
  {
    const auto & t = Template.GetTriangles();
    CheckPoints.resize(X.rows() + t.rows(), 3);
    CheckPoints.topRows(X.rows()) = X;
    for (Eigen::Index f = 0; f < t.rows(); ++f)
    {
      CheckPoints.row(X.rows() + f) = (X.row(t(f, 0)) + X.row(t(f, 1)) + X.row(t(f, 2))) / 3.0;
    }
    const auto *   sim = T->GetSimilarityTransform();
    PointArrayType Y(X.rows(), 3);
    for (Eigen::Index i = 0; i < X.rows(); ++i)
    {
      const auto y = sim->TransformPoint(ToPoint(X.data() + 3 * i));
      Y.row(i) << y[0], y[1], y[2];
    }
    const auto & tri = Template.GetTriangles();
    SimilarityNormals.resize(tri.rows(), 3);
    for (Eigen::Index f = 0; f < tri.rows(); ++f)
    {
      SimilarityNormals.row(f) =
        (Row(Y, tri(f, 1)) - Row(Y, tri(f, 0))).cross(Row(Y, tri(f, 2)) - Row(Y, tri(f, 0))).transpose();
    }
  }

  /** Residuals (and Jacobian) of the level's cost at level values v. */
  bool
  Evaluate(const VectorType & v, VectorType & r, SparseMatrixType * J)
  {
    ++Evaluations;
    auto clock = Clock::now();
    // After an accepted step the optimizer evaluates the same point again with the re-selected pairs: the deformed
    // template and its closest points are those of the trial (the pairs kept were found within the old thresholds,
    // see RefreshPairs), so only residuals and Jacobian are rebuilt. Half of a level's evaluations are such repeats.
    const bool repeat = CacheValid && CachedLevel == Level && CachedValues.size() == v.size() && CachedValues == v;
    CacheValid = false;
    this->SetLevelValues(v);
    PointArrayType & Y = CachedY;
    if (!repeat)
    {
      this->Deform(Y);
      this->Charge("evaluate: deform", clock);
      double       minDet;
      std::int64_t flipped;
      this->FoldCheck(Y, minDet, flipped);
      this->Charge("evaluate: fold check", clock);
      if (minDet < F.GetMinimumJacobianDeterminant() || flipped > 0)
      {
        if (F.GetDebug())
          std::cerr << "infeasible: min det " << minDet << ", flipped " << flipped << "\n";
        return false;
      }
    }
    const Eigen::Index N = X.rows(), M = F.GetSymmetric() ? S.rows() : 0;
    const auto         K = static_cast<Eigen::Index>(LandmarkX.size());
    const auto         E = static_cast<Eigen::Index>(Edges.size());
    const Eigen::Index rows = N + M + 3 * K + 3 * E;
    r.setZero(rows);
    const auto &    Mat = T->GetSimilarityTransform()->GetMatrix();
    Eigen::Matrix3d Ms;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        Ms(a, b) = Mat(a, b);

    constexpr int ForwardCapacity = 24, SymmetricCapacity = 72;
    // Buffers kept between evaluations: zero-filling 25 MB of triplets each time cost ~10 % in page faults.
    auto & forward = ForwardTriplets;
    auto & symmetric = SymmetricTriplets;
    auto & forwardCount = ForwardCount;
    auto & symmetricCount = SymmetricCount;
    if (J)
    {
      forward.resize(static_cast<size_t>(N * ForwardCapacity));
      forwardCount.assign(static_cast<size_t>(N), 0);
      symmetric.resize(static_cast<size_t>(M * SymmetricCapacity));
      symmetricCount.assign(static_cast<size_t>(M), 0);
    }

    // Template → subject, point-to-plane (exact distance gradient off the faces).
    {
      const double wf = std::sqrt(1.0 / static_cast<double>(std::max<Eigen::Index>(1, N)));
      auto &       res = LastForward;
      if (!repeat)
      {
        this->QuerySubject(Y, nullptr, res, TauForward);
      }
      const auto & stri = Subject.GetTriangles();
      (void)stri;
      ParallelFor(N, Threads, [&](Eigen::Index b, Eigen::Index e) {
        TransformType::NodeWeights nw;
        for (Eigen::Index i = b; i < e; ++i)
        {
          if (!ForwardMask[static_cast<size_t>(i)])
          {
            continue;
          }
          const ResultType & q = res[static_cast<size_t>(i)];
          // A pair that left the surface during a trial (beyond the threshold, or onto the subject's open boundary)
          // keeps its true distance, capped at the threshold, with no gradient. A constant at the threshold instead
          // makes the cost jump by Tau² for every pair that crosses, and the optimizer rejected 3 of 4 trials for it.
          if (!q.Found())
          {
            r[i] = wf * TauForward;
            continue;
          }
          if (F.GetRejectSubjectBoundary() && q.OnBoundary)
          {
            r[i] = wf * std::min(std::sqrt(q.SquaredDistance), TauForward);
            continue;
          }
          const Eigen::Vector3d y = Row(Y, i), c(q.Point[0], q.Point[1], q.Point[2]);
          Eigen::Vector3d       n;
          const bool            interior = q.Barycentric[0] > 0 && q.Barycentric[1] > 0 && q.Barycentric[2] > 0;
          if (!interior && (y - c).norm() > 1e-9)
          {
            n = (y - c).normalized();
          }
          else
          {
            n = Row(SubjectNormals, q.Triangle);
          }
          r[i] = wf * n.dot(y - c);
          if (J)
          {
            const Eigen::Vector3d g = wf * (Ms.transpose() * n);
            T->ComputeNodeWeights(ToPoint(X.data() + 3 * i), nw, Level, Level);
            Triplet * out = forward.data() + i * ForwardCapacity;
            int       cnt = 0;
            for (unsigned int k = 0; k < nw.Count; ++k)
            {
              const auto col = nw.Parameter[k] - Offset;
              for (int a = 0; a < 3; ++a)
              {
                out[cnt++] = Triplet(static_cast<int>(i), static_cast<int>(col + a), nw.Weight[k] * g[a]);
              }
            }
            forwardCount[static_cast<size_t>(i)] = cnt;
          }
        }
      });
    }

    this->Charge("evaluate: template->subject", clock);
    // Subject → deformed template: the residual spreads over the closest triangle's 3 vertices.
    if (M > 0)
    {
      const double ws = std::sqrt(F.GetSymmetricWeight() / static_cast<double>(M));
      auto &       res = LastSymmetric;
      if (!repeat)
      {
        this->QueryTemplate(this->TemplateLocator(Y), S, SampleNormals, res, TauSymmetric);
      }
      const auto & tri = Template.GetTriangles();
      ParallelFor(M, Threads, [&](Eigen::Index b, Eigen::Index e) {
        TransformType::NodeWeights nw;
        for (Eigen::Index j = b; j < e; ++j)
        {
          if (!SymmetricMask[static_cast<size_t>(j)])
          {
            continue;
          }
          const ResultType & q = res[static_cast<size_t>(j)];
          const Eigen::Index row = N + j;
          if (!q.Found())
          {
            r[row] = ws * TauSymmetric;
            continue;
          }
          if (q.OnBoundary) // as above: continuous, no gradient (it must not pull the template's border outward)
          {
            r[row] = ws * std::min(std::sqrt(q.SquaredDistance), TauSymmetric);
            continue;
          }
          const Eigen::Vector3d s = Row(S, j), c(q.Point[0], q.Point[1], q.Point[2]);
          Eigen::Vector3d       n;
          const bool            interior = q.Barycentric[0] > 0 && q.Barycentric[1] > 0 && q.Barycentric[2] > 0;
          if (!interior && (c - s).norm() > 1e-9)
          {
            n = (c - s).normalized();
          }
          else
          {
            const auto f = q.Triangle;
            n = (Row(Y, tri(f, 1)) - Row(Y, tri(f, 0))).cross(Row(Y, tri(f, 2)) - Row(Y, tri(f, 0)));
            const double len = n.norm();
            n = len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
          }
          r[row] = ws * n.dot(c - s);
          if (J)
          {
            const Eigen::Vector3d g = ws * (Ms.transpose() * n);
            // Merge the node weights of the three vertices (usually the same cube: 8 distinct nodes).
            std::array<std::int64_t, 24> col;
            std::array<double, 24>       wt;
            int                          distinct = 0;
            for (int k = 0; k < 3; ++k)
            {
              if (q.Barycentric[k] == 0.0)
              {
                continue;
              }
              T->ComputeNodeWeights(ToPoint(X.data() + 3 * tri(q.Triangle, k)), nw, Level, Level);
              for (unsigned int m = 0; m < nw.Count; ++m)
              {
                const auto c0 = nw.Parameter[m] - Offset;
                int        slot = 0;
                while (slot < distinct && col[slot] != c0)
                {
                  ++slot;
                }
                if (slot == distinct)
                {
                  col[distinct] = c0;
                  wt[distinct] = 0;
                  ++distinct;
                }
                wt[slot] += q.Barycentric[k] * nw.Weight[m];
              }
            }
            Triplet * out = symmetric.data() + j * SymmetricCapacity;
            int       cnt = 0;
            for (int m = 0; m < distinct; ++m)
            {
              for (int a = 0; a < 3; ++a)
              {
                out[cnt++] = Triplet(static_cast<int>(row), static_cast<int>(col[m] + a), wt[m] * g[a]);
              }
            }
            symmetricCount[static_cast<size_t>(j)] = cnt;
          }
        }
      });
    }

    this->Charge("evaluate: subject->template", clock);
    if (F.GetDebug())
    {
      double       fc = 0, sc = 0, ft = 0, st = 0;
      std::int64_t fn = 0, sn = 0;
      for (Eigen::Index i = 0; i < N; ++i)
      {
        fc += 0.5 * r[i] * r[i];
        if (ForwardMask[static_cast<size_t>(i)] &&
            !(LastForward[static_cast<size_t>(i)].Found() &&
              !(F.GetRejectSubjectBoundary() && LastForward[static_cast<size_t>(i)].OnBoundary)))
        {
          ++fn;
          ft += 0.5 * r[i] * r[i];
        }
      }
      for (Eigen::Index j = 0; j < M; ++j)
      {
        sc += 0.5 * r[N + j] * r[N + j];
        if (SymmetricMask[static_cast<size_t>(j)] &&
            !(LastSymmetric[static_cast<size_t>(j)].Found() && !LastSymmetric[static_cast<size_t>(j)].OnBoundary))
        {
          ++sn;
          st += 0.5 * r[N + j] * r[N + j];
        }
      }
      std::cerr << "  eval: forward " << fc << " (" << fn << " truncated: " << ft << "), symmetric " << sc << " (" << sn
                << " truncated: " << st << ")\n";
    }
    auto & triplets = AllTriplets;
    triplets.clear();
    if (J)
    {
      size_t total = 0;
      for (int c : forwardCount)
        total += static_cast<size_t>(c);
      for (int c : symmetricCount)
        total += static_cast<size_t>(c);
      triplets.reserve(total + static_cast<size_t>(24 * 3 * K + 6 * E));
      for (Eigen::Index i = 0; i < N; ++i)
        triplets.insert(triplets.end(),
                        forward.begin() + i * ForwardCapacity,
                        forward.begin() + i * ForwardCapacity + forwardCount[static_cast<size_t>(i)]);
      for (Eigen::Index j = 0; j < M; ++j)
        triplets.insert(triplets.end(),
                        symmetric.begin() + j * SymmetricCapacity,
                        symmetric.begin() + j * SymmetricCapacity + symmetricCount[static_cast<size_t>(j)]);
    }

    // Landmarks.
    if (K > 0)
    {
      const double               wl = std::sqrt(LandmarkWeight / static_cast<double>(K));
      TransformType::NodeWeights nw;
      for (Eigen::Index k = 0; k < K; ++k)
      {
        const auto         y = T->TransformPoint(ToPoint(LandmarkX[static_cast<size_t>(k)].data()));
        const Eigen::Index row = N + M + 3 * k;
        for (int a = 0; a < 3; ++a)
        {
          r[row + a] = wl * (y[a] - LandmarkS[static_cast<size_t>(k)][a]);
        }
        if (J)
        {
          T->ComputeNodeWeights(ToPoint(LandmarkX[static_cast<size_t>(k)].data()), nw, Level, Level);
          for (unsigned int m = 0; m < nw.Count; ++m)
          {
            for (int out = 0; out < 3; ++out)
              for (int a = 0; a < 3; ++a)
                triplets.emplace_back(static_cast<int>(row + out),
                                      static_cast<int>(nw.Parameter[m] - Offset + a),
                                      wl * nw.Weight[m] * Ms(out, a));
          }
        }
      }
    }

    // Membrane regulariser on the level's nodes (inactive neighbours are fixed at zero).
    {
      const double wr = std::sqrt(RegularizationWeight);
      for (Eigen::Index e = 0; e < E; ++e)
      {
        const auto [a, b] = Edges[static_cast<size_t>(e)];
        const Eigen::Index row = N + M + 3 * K + 3 * e;
        for (int c = 0; c < 3; ++c)
        {
          r[row + c] = wr * (v[3 * a + c] - (b >= 0 ? v[3 * b + c] : 0.0));
          if (J)
          {
            triplets.emplace_back(static_cast<int>(row + c), static_cast<int>(3 * a + c), wr);
            if (b >= 0)
            {
              triplets.emplace_back(static_cast<int>(row + c), static_cast<int>(3 * b + c), -wr);
            }
          }
        }
      }
    }
    if (J)
    {
      J->resize(rows, NumberOfUnknowns);
      J->setFromTriplets(triplets.begin(), triplets.end());
    }
    this->Charge("evaluate: assembly", clock);
    CacheValid = true;
    CachedLevel = Level;
    CachedValues = v;
    return true;
  }
};

MeshToMeshRegistrationFilter::MeshToMeshRegistrationFilter()
{
  this->SetNumberOfRequiredInputs(2);
  m_Transform = TransformType::New();
}

void
MeshToMeshRegistrationFilter::SetFixedMesh(const TriangleMesh * mesh)
{
  this->ProcessObject::SetNthInput(1, const_cast<TriangleMesh *>(mesh));
}

const TriangleMesh *
MeshToMeshRegistrationFilter::GetFixedMesh() const
{
  return dynamic_cast<const TriangleMesh *>(this->ProcessObject::GetInput(1));
}

const char *
RegistrationStartName(RegistrationStart start)
{
  switch (start)
  {
    case RegistrationStart::PoseSearch:
      return "search";
    case RegistrationStart::Centroids:
      return "centroids";
    case RegistrationStart::Identity:
      return "identity";
  }
  return "search";
}

RegistrationStart
RegistrationStartFromName(const std::string & name)
{
  for (const auto s : { RegistrationStart::PoseSearch, RegistrationStart::Centroids, RegistrationStart::Identity })
  {
    if (name == RegistrationStartName(s))
    {
      return s;
    }
  }
  cfThrowMacro("unknown start '" << name << "' (search, centroids or identity)");
}

void
MeshToMeshRegistrationFilter::SetInitialPose(const Eigen::Matrix3d & matrix, const Eigen::Vector3d & offset)
{
  if (!matrix.allFinite() || !offset.allFinite() || !(matrix.determinant() > 0))
  {
    cfThrowMacro(
      m_MovingMeshName << ": the initial pose is not a similarity (non-finite or not orientation-preserving)");
  }
  if (!m_HasInitialPose || matrix != m_InitialMatrix || offset != m_InitialOffset)
  {
    m_HasInitialPose = true;
    m_InitialMatrix = matrix;
    m_InitialOffset = offset;
    this->Modified();
  }
}

void
MeshToMeshRegistrationFilter::RemoveInitialPose()
{
  if (m_HasInitialPose)
  {
    m_HasInitialPose = false;
    this->Modified();
  }
}

void
MeshToMeshRegistrationFilter::SetSubjectFieldOfView(const FieldOfView & field)
{
  const bool same = m_HasSubjectFieldOfView && field.Axes == m_SubjectFieldOfView.Axes &&
                    field.Minimum == m_SubjectFieldOfView.Minimum && field.Maximum == m_SubjectFieldOfView.Maximum;
  if (!same)
  {
    m_HasSubjectFieldOfView = true;
    m_SubjectFieldOfView = field;
    this->Modified();
  }
}

void
MeshToMeshRegistrationFilter::RemoveSubjectFieldOfView()
{
  if (m_HasSubjectFieldOfView)
  {
    m_HasSubjectFieldOfView = false;
    this->Modified();
  }
}

void
MeshToMeshRegistrationFilter::GetFittedSimilarity(Eigen::Matrix3d & matrix, Eigen::Vector3d & offset) const
{
  const auto * sim = m_Transform->GetSimilarityTransform();
  const auto & m = sim->GetMatrix();
  const auto & o = sim->GetOffset();
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      matrix(r, c) = m(r, c);
    }
    offset[r] = o[r];
  }
}

void
MeshToMeshRegistrationFilter::GenerateData()
{
  const auto   start = std::chrono::steady_clock::now();
  const auto * moving = this->GetInput();
  const auto * fixed = this->GetFixedMesh();
  if (moving == nullptr)
  {
    cfThrowMacro(m_MovingMeshName << ": not set");
  }
  if (fixed == nullptr)
  {
    cfThrowMacro(m_FixedMeshName << ": not set");
  }
  moving->Validate(m_MovingMeshName);
  fixed->Validate(m_FixedMeshName);
  if (m_NumberOfLevels > TransformType::MaximumNumberOfLevels)
  {
    cfThrowMacro("registration: NumberOfLevels " << m_NumberOfLevels << " exceeds "
                                                 << TransformType::MaximumNumberOfLevels);
  }
  if (!(m_SymmetricWeight >= 0) || !(m_LandmarkWeight >= 0) || !(m_RegularizationWeight >= 0) ||
      !(m_RejectionFactor > 0) || !(m_MinimumRejectionDistance > 0))
  {
    cfThrowMacro("registration: weights must be non-negative and rejection thresholds positive");
  }
  if (!(m_MaximumNormalAngle > 0))
  {
    cfThrowMacro("registration: MaximumNormalAngle must be positive (degrees; 180 turns the normal rule off)");
  }

  // A new transform per run: a caller holding the previous one keeps it unchanged.
  auto           transform = TransformType::New();
  Implementation impl(*this, *moving, *fixed, transform);
  impl.NormalRule = m_MaximumNormalAngle < 180.0;
  impl.MaximumAngle = m_MaximumNormalAngle * 3.14159265358979323846 / 180.0;

  // Landmarks, paired by label.
  if (!m_MovingLandmarks.empty() || !m_FixedLandmarks.empty())
  {
    std::map<std::string, std::array<double, 3>> subject;
    for (const auto & l : m_FixedLandmarks)
    {
      if (!std::isfinite(l.Point[0]) || !std::isfinite(l.Point[1]) || !std::isfinite(l.Point[2]))
      {
        cfThrowMacro(m_FixedLandmarksName << ": '" << l.Label << "' has a non-finite coordinate");
      }
      if (!subject.emplace(l.Label, l.Point).second)
      {
        cfThrowMacro(m_FixedLandmarksName << ": label '" << l.Label << "' appears twice");
      }
    }
    std::set<std::string> seen;
    std::string           unmatched;
    for (const auto & l : m_MovingLandmarks)
    {
      if (!std::isfinite(l.Point[0]) || !std::isfinite(l.Point[1]) || !std::isfinite(l.Point[2]))
      {
        cfThrowMacro(m_MovingLandmarksName << ": '" << l.Label << "' has a non-finite coordinate");
      }
      if (!seen.insert(l.Label).second)
      {
        cfThrowMacro(m_MovingLandmarksName << ": label '" << l.Label << "' appears twice");
      }
      const auto it = subject.find(l.Label);
      if (it == subject.end())
      {
        unmatched += (unmatched.empty() ? "" : ", ") + l.Label;
        continue;
      }
      impl.LandmarkX.emplace_back(l.Point[0], l.Point[1], l.Point[2]);
      impl.LandmarkS.emplace_back(it->second[0], it->second[1], it->second[2]);
    }
    for (const auto & kv : subject)
    {
      if (!seen.count(kv.first))
      {
        unmatched += (unmatched.empty() ? "" : ", ") + kv.first;
      }
    }
    if (impl.LandmarkX.empty())
    {
      cfThrowMacro(m_FixedLandmarksName << ": no label matches a label of " << m_MovingLandmarksName);
    }
    if (!unmatched.empty())
    {
      itkWarningMacro("landmarks without a partner, ignored: " << unmatched);
    }
  }

  // Subject: locator (with its open boundary) and an evenly strided subsample for the symmetric term.
  auto setupClock = Implementation::Clock::now();
  impl.SubjectLocator = TriangleMeshPointLocator::New();
  impl.SubjectLocator->SetNumberOfThreads(m_NumberOfThreads);
  impl.SubjectLocator->Build(*fixed, true);
  impl.Charge("setup: subject locator", setupClock);
  {
    const auto & sp = fixed->GetPoints();
    const auto & st = fixed->GetTriangles();
    impl.SubjectNormals.resize(st.rows(), 3);
    for (Eigen::Index f = 0; f < st.rows(); ++f)
    {
      const Eigen::Vector3d n = (Row(sp, st(f, 1)) - Row(sp, st(f, 0))).cross(Row(sp, st(f, 2)) - Row(sp, st(f, 0)));
      const double          len = n.norm();
      impl.SubjectNormals.row(f) = len > 0 ? Eigen::RowVector3d(n.transpose() / len) : Eigen::RowVector3d::Zero();
    }
    // Only points used by a triangle: isolated points are not on the surface.
    std::vector<char> used(static_cast<size_t>(sp.rows()), 0);
    for (Eigen::Index f = 0; f < st.rows(); ++f)
      for (int k = 0; k < 3; ++k)
        used[static_cast<size_t>(st(f, k))] = 1;
    std::vector<Eigen::Index> ids;
    for (Eigen::Index i = 0; i < sp.rows(); ++i)
      if (used[static_cast<size_t>(i)])
        ids.push_back(i);
    const size_t m =
      (m_MaximumNumberOfSubjectPoints == 0) ? ids.size() : std::min<size_t>(ids.size(), m_MaximumNumberOfSubjectPoints);
    impl.S.resize(static_cast<Eigen::Index>(m), 3);
    impl.SampleNormals.resize(static_cast<Eigen::Index>(m), 3);
    if (impl.NormalRule)
    {
      impl.SubjectVertexNormals = ComputeVertexNormals(*fixed);
      // The rule tests each subject triangle by the mean of its vertices' normals, not by its own facet normal: a CT
      // iso-surface's facets scatter around the surface's orientation, and a stray facet must not punch a hole in the
      // compatible surface.
      PointArrayType orientation(st.rows(), 3);
      for (Eigen::Index f = 0; f < st.rows(); ++f)
      {
        const Eigen::RowVector3d n = impl.SubjectVertexNormals.row(st(f, 0)) + impl.SubjectVertexNormals.row(st(f, 1)) +
                                     impl.SubjectVertexNormals.row(st(f, 2));
        const double len = n.norm();
        orientation.row(f) = len > 0 ? Eigen::RowVector3d(n / len) : Eigen::RowVector3d::Zero();
      }
      impl.SubjectLocator->SetOrientationNormals(orientation);
    }
    for (size_t j = 0; j < m; ++j)
    {
      impl.S.row(static_cast<Eigen::Index>(j)) = sp.row(ids[j * ids.size() / m]);
      impl.SampleNormals.row(static_cast<Eigen::Index>(j)) =
        impl.NormalRule ? Eigen::RowVector3d(impl.SubjectVertexNormals.row(ids[j * ids.size() / m]))
                        : Eigen::RowVector3d::Zero();
    }
  }

  impl.Charge("setup: subject locator, normals, samples", setupClock);
  // Similarity start.
  const auto b = moving->GetBounds();
  transform->SetGridFromBounds(b, m_GridMargin, std::max(1u, m_NumberOfLevels));
  OctreeTrilinearTransform::InputPointType centre;
  for (unsigned int a = 0; a < 3; ++a)
  {
    centre[a] = 0.5 * (b[2 * a] + b[2 * a + 1]);
  }
  transform->SetCenter(centre);
  // An open template (a face patch) fitted onto a whole-head skin: subject points of the scalp, ears and neck
  // that do not land on the patch's border still lie a few mm to cm away, and at 10 % of the diagonal (~25 mm)
  // they pulled the patch off the face (phantom subject 0: 1526 of 5862 vertices invalid, correspondence error
  // 4.9 mm); at 2 % (~5 mm) 29 invalid, 0.99 mm. A closed template covers its whole subject, so the wide default
  // stays: it is what lets the symmetric term pull a sparse template over parts it does not cover yet.
  const double diagonal =
    std::sqrt((b[1] - b[0]) * (b[1] - b[0]) + (b[3] - b[2]) * (b[3] - b[2]) + (b[5] - b[4]) * (b[5] - b[4]));
  const bool openTemplate = ComputeEdgeTopology(*moving).BoundaryEdges > 0;
  impl.ClosedTemplate = !openTemplate;
  impl.SymmetricRejection =
    m_SymmetricRejectionDistance > 0 ? m_SymmetricRejectionDistance : (openTemplate ? 0.02 : 0.1) * diagonal;
  this->UpdateProgress(0.0f);
  auto stageClock = Implementation::Clock::now();
  impl.FindTwoSidedVertices();
  impl.Similarity();
  if (!impl.Warning.empty())
  {
    itkWarningMacro(<< impl.Warning);
  }
  impl.Charge("similarity", stageClock);
  impl.ComputeSimilarityNormals();
  const bool trace = this->GetDebug(); // DebugOn(): per-level timings on stderr
  auto       lap = [&](const char * what) {
    if (trace)
      std::cerr << what << " at " << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()
                << " s, evaluations " << impl.Evaluations << "\n";
  };
  lap("similarity");
  if (trace)
    std::cerr << "similarity ICP iterations " << impl.SimilarityIterationsDone << "\n";
  const float levelsTotal = static_cast<float>(m_NumberOfLevels + 1);
  this->UpdateProgress(1.0f / levelsTotal);

  // Coarse to fine.
  for (unsigned int level = 0; level < m_NumberOfLevels; ++level)
  {
    if (level == 0)
    {
      transform->ActivateCells(0, { 0 });
    }
    else
    {
      const auto cells = impl.CellsToRefine(level);
      if (cells.empty())
      {
        break; // every point is already within the refinement distance
      }
      transform->ActivateCells(level, cells);
    }
    impl.PrepareLevel(level);
    auto optimizer = SparseLevenbergMarquardtOptimizer::New();
    optimizer->SetMaximumNumberOfIterations(m_MaximumIterationsPerLevel);
    optimizer->SetDebug(this->GetDebug());
    optimizer->SetNumberOfThreads(m_NumberOfThreads);
    optimizer->SetFunctionTolerance(1e-3);
    // Above ~1000 nodes the fill-in of LDLT on a 3D grid dominates (44 % of a phantom face fit in SimplicialLDLT's
    // factorisation at 3177 / 4410 unknowns); CG on the damped system is far cheaper and as good for an LM step.
    // Measured (idle 2 cores, phantom subject 7's 208k-vertex skin, cfRegistrationTiming files): limit 6000 → 3000
    // unknowns, face fit 2.93 → 1.45 s wall, same fit; phantom subjects 0–3: every distance and correspondence figure
    // of the study identical to 4 decimals.
    optimizer->SetDirectSolverLimit(3000);
    optimizer->SetCostFunction(
      [&impl](const VectorType & x, VectorType & r, SparseMatrixType * J) { return impl.Evaluate(x, r, J); });
    optimizer->SetIterationCallback([&](const SparseLevenbergMarquardtOptimizer::IterationReport & report) {
      this->UpdateProgress((1.0f + level + static_cast<float>(report.Iteration) / m_MaximumIterationsPerLevel) /
                           levelsTotal);
      auto refreshClock = Implementation::Clock::now();
      impl.RefreshPairs(true);
      impl.Charge("refresh pairs", refreshClock);
      return SparseLevenbergMarquardtOptimizer::CallbackAction::ProblemChanged;
    });
    VectorType x = impl.GetLevelValues();
    stageClock = Implementation::Clock::now();
    optimizer->Optimize(x);
    impl.Charge("levels: optimizer (all)", stageClock);
    // The optimizer's last evaluation may have been a rejected trial: restore the accepted values.
    impl.SetLevelValues(x);
    impl.Iterations += optimizer->GetNumberOfIterations();
    impl.RefreshPairs();
    if (trace)
      std::cerr << "level " << level << ": " << impl.NumberOfUnknowns << " unknowns, "
                << optimizer->GetNumberOfIterations() << " its, stop: "
                << SparseLevenbergMarquardtOptimizer::StopConditionToString(optimizer->GetStopCondition()) << ", tau "
                << impl.TauForward << "/" << impl.TauSymmetric << "; ";
    lap("level");
  }

  // Outputs.
  lap("levels");
  stageClock = Implementation::Clock::now();
  PointArrayType Y;
  impl.Deform(Y);
  auto * output = this->GetOutput();
  output->DeepCopy(moving);
  output->SetPoints(Y);

  RegistrationSummary     summary;
  std::vector<ResultType> res;
  // With the normal rule the distance is to the counterpart the fit used (the closest compatible point); a vertex with
  // no compatible triangle at all keeps its plain distance.
  impl.QuerySubject(Y, nullptr, res, std::numeric_limits<double>::infinity());
  if (impl.NormalRule)
  {
    for (Eigen::Index i = 0; i < Y.rows(); ++i)
    {
      if (!res[static_cast<size_t>(i)].Found())
      {
        impl.SubjectLocator->FindClosestPoint(Y.data() + 3 * i, res[static_cast<size_t>(i)]);
      }
    }
  }
  TriangleMesh::DataArrayType distance(Y.rows(), 1), valid(Y.rows(), 1);
  std::vector<double>         forward;
  for (Eigen::Index i = 0; i < Y.rows(); ++i)
  {
    distance(i, 0) = std::sqrt(res[static_cast<size_t>(i)].SquaredDistance);
    const bool ok = impl.ForwardMask[static_cast<size_t>(i)] != 0;
    valid(i, 0) = ok ? 1.0 : 0.0;
    if (ok)
    {
      forward.push_back(distance(i, 0));
    }
  }
  output->SetPointData("Distance", std::move(distance));
  output->SetPointData("Valid", std::move(valid), true);
  auto fill = [](const std::vector<double> & d, double & mean, double & p95, double & p99, double & mx) {
    mean = d.empty() ? 0.0 : std::accumulate(d.begin(), d.end(), 0.0) / static_cast<double>(d.size());
    p95 = Quantile(d, 0.95);
    p99 = Quantile(d, 0.99);
    mx = d.empty() ? 0.0 : *std::max_element(d.begin(), d.end());
  };
  fill(forward,
       summary.TemplateToSubjectMean,
       summary.TemplateToSubjectP95,
       summary.TemplateToSubjectP99,
       summary.TemplateToSubjectMax);
  summary.ValidVertices = static_cast<std::int64_t>(forward.size());
  {
    auto locator = impl.TemplateLocator(Y);
    locator->FindClosestPoints(fixed->GetPoints(), res);
    if (impl.NormalRule)
    {
      // A subject point near the template only on its back side (the inner table under an outer-surface template) is a
      // surface the template does not model: left out, as in the fit. A point far from the template in every
      // orientation is a part it does not cover yet and still counts, at its distance to the closest compatible point.
      // Whether a point lies beyond the template's open border is decided by the plain closest point, as without the
      // rule: the back of the head has compatible points far away on a face template, and they swamped the figures.
      const auto & sp = fixed->GetPoints();
      const double reach = impl.SymmetricRejection;
      ParallelFor(sp.rows(), m_NumberOfThreads, [&](Eigen::Index b, Eigen::Index e) {
        for (Eigen::Index j = b; j < e; ++j)
        {
          auto & q = res[static_cast<size_t>(j)];
          if (q.OnBoundary)
          {
            continue;
          }
          const bool   near = q.SquaredDistance <= reach * reach;
          const double x[3] = { sp(j, 0), sp(j, 1), sp(j, 2) };
          const double n[3] = { impl.SubjectVertexNormals(j, 0),
                                impl.SubjectVertexNormals(j, 1),
                                impl.SubjectVertexNormals(j, 2) };
          locator->FindClosestCompatiblePoint(
            x, n, impl.MaximumAngle, q, near ? reach : std::numeric_limits<double>::infinity());
        }
      });
    }
    // Points seen through the subject (a CT's sinus walls and endocranial base inside an outer-surface template) are
    // left out as in the fit: counted, they buried a close fit's figures under the walls' depth (README.md,
    // "Occluded subject points").
    std::vector<char> counted(res.size());
    for (size_t j = 0; j < res.size(); ++j)
    {
      counted[j] = res[j].Found() && !res[j].OnBoundary;
    }
    impl.RejectOccludedSamples(Y, fixed->GetPoints(), res, counted);
    std::vector<double> backward;
    for (size_t j = 0; j < res.size(); ++j)
    {
      if (counted[j])
      {
        backward.push_back(std::sqrt(res[j].SquaredDistance));
      }
    }
    fill(backward,
         summary.SubjectToTemplateMean,
         summary.SubjectToTemplateP95,
         summary.SubjectToTemplateP99,
         summary.SubjectToTemplateMax);
    summary.SubjectPointsUsed = static_cast<std::int64_t>(backward.size());
  }
  if (!impl.LandmarkX.empty())
  {
    double sum = 0;
    for (size_t k = 0; k < impl.LandmarkX.size(); ++k)
    {
      const auto y = transform->TransformPoint(ToPoint(impl.LandmarkX[k].data()));
      sum += (Eigen::Vector3d(y[0], y[1], y[2]) - impl.LandmarkS[k]).squaredNorm();
    }
    summary.LandmarkRMS = std::sqrt(sum / static_cast<double>(impl.LandmarkX.size()));
    summary.MatchedLandmarks = static_cast<unsigned int>(impl.LandmarkX.size());
  }
  impl.FoldCheck(Y, summary.MinimumJacobianDeterminant, summary.FlippedTriangles);
  summary.MinimumJacobianDeterminant *= std::pow(transform->GetSimilarityTransform()->GetScale(), 3);
  summary.Iterations = impl.Iterations;
  summary.Evaluations = impl.Evaluations;
  summary.Start = impl.StartName;
  summary.PoseSearchScore = impl.PoseSearchScore;
  summary.PoseSearchRotation = impl.PoseSearchRotation;
  summary.PoseSearchSeconds = impl.PoseSearchSeconds;
  summary.NumberOfParameters = transform->GetNumberOfParameters();
  summary.Seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  m_Summary = summary;
  m_Transform = transform;
  impl.Charge("outputs and summary", stageClock);
  if (trace)
  {
    for (const auto & kv : impl.Seconds)
    {
      std::cerr << "  " << kv.first << ": " << kv.second << " s\n";
    }
  }
  this->UpdateProgress(1.0f);
}

void
MeshToMeshRegistrationFilter::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "MovingLandmarks: " << m_MovingLandmarks.size() << '\n';
  os << indent << "FixedLandmarks: " << m_FixedLandmarks.size() << '\n';
  os << indent << "NumberOfLevels: " << m_NumberOfLevels << '\n';
  os << indent << "MaximumIterationsPerLevel: " << m_MaximumIterationsPerLevel << '\n';
  os << indent << "SimilarityIterations: " << m_SimilarityIterations << '\n';
  os << indent << "EstimateScale: " << m_EstimateScale << '\n';
  os << indent << "Start: " << RegistrationStartName(m_Start) << '\n';
  os << indent << "InitialPose: " << (m_HasInitialPose ? "set" : "none") << '\n';
  os << indent << "SubjectFieldOfView: " << (m_HasSubjectFieldOfView ? "set" : "none") << '\n';
  os << indent << "Symmetric: " << m_Symmetric << '\n';
  os << indent << "SymmetricWeight: " << m_SymmetricWeight << '\n';
  os << indent << "LandmarkWeight: " << m_LandmarkWeight << '\n';
  os << indent << "LandmarkWeightDecay: " << m_LandmarkWeightDecay << '\n';
  os << indent << "RegularizationWeight: " << m_RegularizationWeight << '\n';
  os << indent << "LevelRegularizationFactor: " << m_LevelRegularizationFactor << '\n';
  os << indent << "MaximumNumberOfSubjectPoints: " << m_MaximumNumberOfSubjectPoints << '\n';
  os << indent << "RejectionFactor: " << m_RejectionFactor << '\n';
  os << indent << "MinimumRejectionDistance: " << m_MinimumRejectionDistance << '\n';
  os << indent << "SymmetricRejectionDistance: " << m_SymmetricRejectionDistance << '\n';
  os << indent << "MaximumNormalAngle: " << m_MaximumNormalAngle << '\n';
  os << indent << "RefinementDistance: " << m_RefinementDistance << '\n';
  os << indent << "MinimumJacobianDeterminant: " << m_MinimumJacobianDeterminant << '\n';
  os << indent << "GridMargin: " << m_GridMargin << '\n';
  os << indent << "RejectSubjectBoundary: " << m_RejectSubjectBoundary << '\n';
  os << indent << "RejectOccludedSubjectPoints: " << m_RejectOccludedSubjectPoints << '\n';
  os << indent << "MinimumOverlapFraction: " << m_MinimumOverlapFraction << '\n';
  os << indent << "NumberOfThreads: " << m_NumberOfThreads << '\n';
  os << indent << "MovingMeshName: " << m_MovingMeshName << '\n';
  os << indent << "FixedMeshName: " << m_FixedMeshName << '\n';
  os << indent << "MovingLandmarksName: " << m_MovingLandmarksName << '\n';
  os << indent << "FixedLandmarksName: " << m_FixedLandmarksName << '\n';
  os << indent << "Summary: mean " << m_Summary.TemplateToSubjectMean << " mm, max " << m_Summary.TemplateToSubjectMax
     << " mm, " << m_Summary.Iterations << " iterations, " << m_Summary.Seconds << " s\n";
}
} // namespace cf
