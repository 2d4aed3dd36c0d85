#include "cfMeshToMeshRegistrationFilter.h"
#include "cfTemplatePoseSearch.h"

#include "cfMacro.h"
#include "cfParallelFor.h"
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
using TriangleArrayType = TriangleMesh::TriangleArrayType;
using LocatorType = TriangleMeshPointLocator;
using ResultType = LocatorType::Result;
using SparseMatrixType = SparseLevenbergMarquardtOptimizer::SparseMatrixType;
using VectorType = SparseLevenbergMarquardtOptimizer::VectorType;
using Triplet = Eigen::Triplet<double>;
using TransformType = MeshToMeshRegistrationFilter::TransformType;
using Clock = std::chrono::steady_clock;

/** Points per task of the parallel loops: enough work per task to amortise the pool, small enough to balance. */
constexpr std::size_t PointsPerTask = 128;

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

/** Point pairs for a weighted similarity fit, added in groups that share a total weight evenly: the similarity ICP
 * weighs its template→subject pairs, its subject→template pairs and the landmarks as the levels' cost does. */
class WeightedPointPairs
{
public:
  void
  Add(const Eigen::Vector3d & from, const Eigen::Vector3d & to)
  {
    m_From.push_back(from);
    m_To.push_back(to);
  }
  /** The pairs added since the last group share `weight`; returns how many they are. */
  size_t
  CloseGroup(double weight)
  {
    const size_t count = m_From.size() - m_Weights.size();
    m_Weights.resize(m_From.size(), weight / static_cast<double>(std::max<size_t>(1, count)));
    return count;
  }
  size_t
  Size() const
  {
    return m_From.size();
  }
  /** dst ≈ A·src + t over the pairs (WeightedSimilarity). */
  void
  FitSimilarity(bool scale, Eigen::Matrix3d & A, Eigen::Vector3d & t) const
  {
    WeightedSimilarity(m_From, m_To, m_Weights, scale, A, t);
  }

private:
  std::vector<Eigen::Vector3d> m_From, m_To;
  std::vector<double>          m_Weights;
};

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
NormalCones(const PointArrayType & P, const TriangleArrayType & tri, PointArrayType & n,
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

/** The normal of triangle f scaled by twice its area (not normalised). */
inline Eigen::Vector3d
TriangleNormal(const PointArrayType & points, const TriangleArrayType & triangles, Eigen::Index f)
{
  return (Row(points, triangles(f, 1)) - Row(points, triangles(f, 0)))
    .cross(Row(points, triangles(f, 2)) - Row(points, triangles(f, 0)));
}

inline Eigen::Vector3d
ClosestPointOf(const ResultType & q)
{
  return Eigen::Vector3d(q.Point[0], q.Point[1], q.Point[2]);
}

/** The residual of a pair that left its surface during a trial (not found within the threshold, or on an open
 * boundary): its true distance, capped at the threshold, with no gradient. A constant at the threshold instead made the
 * cost jump by Tau² for every pair that crossed, and the optimizer rejected 3 of 4 trials for it. */
inline double
TruncatedDistance(const ResultType & q, double threshold)
{
  return q.Found() ? std::min(std::sqrt(q.SquaredDistance), threshold) : threshold;
}

/** The unit gradient direction of a point-to-surface distance: along the pair (`along`, from the surface point to the
 * query or back) when the closest point is on an edge or a vertex, the triangle's normal (`faceNormal()`) inside it. */
template <typename FaceNormal>
inline Eigen::Vector3d
DistanceDirection(const ResultType & q, const Eigen::Vector3d & along, FaceNormal && faceNormal)
{
  const bool interior = q.Barycentric[0] > 0 && q.Barycentric[1] > 0 && q.Barycentric[2] > 0;
  if (!interior && along.norm() > 1e-9)
  {
    return along.normalized();
  }
  return faceNormal();
}

/** The diagonal of bounds {xmin, xmax, ymin, ymax, zmin, zmax}. */
double
BoundsDiagonal(const std::array<double, 6> & b)
{
  return std::sqrt((b[1] - b[0]) * (b[1] - b[0]) + (b[3] - b[2]) * (b[3] - b[2]) + (b[5] - b[4]) * (b[5] - b[4]));
}

/** Mean, 95th and 99th percentiles and maximum of distances (zeros when there are none). */
void
DistanceFigures(const std::vector<double> & d, double & mean, double & p95, double & p99, double & maximum)
{
  mean = d.empty() ? 0.0 : std::accumulate(d.begin(), d.end(), 0.0) / static_cast<double>(d.size());
  p95 = Quantile(d, 0.95);
  p99 = Quantile(d, 0.99);
  maximum = d.empty() ? 0.0 : *std::max_element(d.begin(), d.end());
}

/** Seconds spent per stage of a fit, printed with DebugOn() (how the time of a fit was found, see README.md). */
class StageTimes
{
public:
  /** Adds the time since `since` to `stage` and restarts `since`. */
  void
  Charge(const char * stage, Clock::time_point & since)
  {
    const auto now = Clock::now();
    m_Seconds[stage] += std::chrono::duration<double>(now - since).count();
    since = now;
  }
  void
  Print(std::ostream & os) const
  {
    for (const auto & kv : m_Seconds)
    {
      os << "  " << kv.first << ": " << kv.second << " s\n";
    }
  }

private:
  std::map<std::string, double> m_Seconds;
};

/** What every part of one fit reads: the filter's settings, the two meshes, the paired landmarks and the transform
 * being fitted (template space → subject space). */
struct RegistrationProblem
{
  RegistrationProblem(const MeshToMeshRegistrationFilter & filter, const TriangleMesh & templateMesh,
                      const TriangleMesh & subject, TransformType * transform)
    : Filter(filter)
    , Template(templateMesh)
    , Subject(subject)
    , Transform(transform)
    , Threads(filter.GetNumberOfThreads())
    , TemplatePoints(templateMesh.GetPoints())
  {}

  /** The template's vertices under the current transform. */
  void
  DeformTemplate(PointArrayType & deformed) const
  {
    deformed.resize(TemplatePoints.rows(), 3);
    cf::ParallelForChunks(TemplatePoints.rows(), PointsPerTask, Threads, [&](Eigen::Index b, Eigen::Index e) {
      for (Eigen::Index i = b; i < e; ++i)
      {
        const auto y = Transform->TransformPoint(ToPoint(TemplatePoints.data() + 3 * i));
        deformed(i, 0) = y[0];
        deformed(i, 1) = y[1];
        deformed(i, 2) = y[2];
      }
    });
  }

  /** Pairs the filter's template and subject landmarks by label (TemplateLandmarks[k] ↔ SubjectLandmarks[k], in the
   * template's order). Throws on a non-finite coordinate, a label given twice, or landmarks without any pair; returns
   * the labels left without a partner. */
  std::vector<std::string>
  PairLandmarks()
  {
    const auto & templateLandmarks = Filter.GetMovingLandmarks();
    const auto & subjectLandmarks = Filter.GetFixedLandmarks();
    if (templateLandmarks.empty() && subjectLandmarks.empty())
    {
      return {};
    }
    const std::string & templateName = Filter.GetMovingLandmarksName();
    const std::string & subjectName = Filter.GetFixedLandmarksName();
    for (const auto & [list, name] :
         { std::pair{ &subjectLandmarks, &subjectName }, std::pair{ &templateLandmarks, &templateName } })
    {
      for (const auto & l : *list)
      {
        if (!std::isfinite(l.Position[0]) || !std::isfinite(l.Position[1]) || !std::isfinite(l.Position[2]))
        {
          cfThrowMacro(*name << ": '" << l.Label << "' has a non-finite coordinate");
        }
      }
    }
    const LandmarkPairs pairs = PairLandmarksByLabel(templateLandmarks, subjectLandmarks, templateName, subjectName);
    if (pairs.First.empty())
    {
      cfThrowMacro(subjectName << ": no label matches a label of " << templateName);
    }
    for (size_t k = 0; k < pairs.First.size(); ++k)
    {
      const auto & t = pairs.First[k].Position;
      const auto & q = pairs.Second[k].Position;
      TemplateLandmarks.emplace_back(t[0], t[1], t[2]);
      SubjectLandmarks.emplace_back(q[0], q[1], q[2]);
    }
    return pairs.Unpaired;
  }

  const MeshToMeshRegistrationFilter & Filter;
  const TriangleMesh &                 Template;
  const TriangleMesh &                 Subject;
  TransformType *                      Transform;
  const unsigned int                   Threads;
  const PointArrayType                 TemplatePoints; // in template space, as given
  std::vector<Eigen::Vector3d>         TemplateLandmarks, SubjectLandmarks;
};

/** Closest points between the deformed template and the subject, both ways: the subject's locator, normals and
 * samples, the deformed template's locator, the normal rule (MaximumNormalAngle: pairs only between points whose
 * normals agree) and the test that leaves out subject samples seen through the subject (RejectOccludedSubjectPoints).
 */
class CorrespondenceSearch
{
public:
  explicit CorrespondenceSearch(const RegistrationProblem & problem)
    : NormalRule(problem.Filter.GetMaximumNormalAngle() < 180.0)
    , MaximumAngle(problem.Filter.GetMaximumNormalAngle() * 3.14159265358979323846 / 180.0)
    , m_Problem(problem)
  {}

  /** The subject's locator (with its open boundary), its triangle normals (and under the normal rule its vertex
   * normals and the orientation the rule tests its triangles by), and an evenly strided subsample of its surface
   * points for the symmetric term. */
  void
  PrepareSubject(StageTimes & times)
  {
    auto clock = Clock::now();
    SubjectLocator = TriangleMeshPointLocator::New();
    SubjectLocator->SetNumberOfThreads(m_Problem.Threads);
    SubjectLocator->Build(m_Problem.Subject, true);
    times.Charge("setup: subject locator", clock);
    this->ComputeSubjectTriangleNormals();
    if (NormalRule)
    {
      this->SetSubjectOrientationNormals();
    }
    this->SampleSubject();
    times.Charge("setup: subject locator, normals, samples", clock);
  }

  // Template vertices on a wall thinner than ThinWall (the template's own opposite-facing surface that close): a CT
  // does not resolve the wall's two sides, and a wall of zero thickness (coincident vertices, as in the phantom's
  // cranium template) cannot lie on both, so the normal rule is not applied there.
  void
  FindTwoSidedVertices()
  {
    const PointArrayType & X = m_Problem.TemplatePoints;
    m_TwoSidedVertices.assign(static_cast<size_t>(X.rows()), 0);
    if (!NormalRule)
    {
      return;
    }
    auto locator = LocatorType::New();
    locator->SetNumberOfThreads(m_Problem.Threads);
    locator->Build(X, m_Problem.Template.GetTriangles());
    PointArrayType      n;
    std::vector<double> vertexSpread, triangleSpread;
    NormalCones(X, m_Problem.Template.GetTriangles(), n, vertexSpread, triangleSpread);
    const PointArrayType    reversed = -n;
    std::vector<ResultType> res;
    locator->FindClosestCompatiblePoints(
      X, reversed, std::vector<double>(static_cast<size_t>(X.rows()), MaximumAngle), res, ThinWall);
    for (size_t i = 0; i < res.size(); ++i)
    {
      m_TwoSidedVertices[i] = res[i].Found();
    }
  }

  /** The deformed template's locator: built once, then refitted to the new vertex positions. */
  LocatorType *
  UpdateTemplateLocator(const PointArrayType & deformed)
  {
    if (!m_DeformedTemplateLocator)
    {
      m_DeformedTemplateLocator = LocatorType::New();
      m_DeformedTemplateLocator->SetNumberOfThreads(m_Problem.Threads);
      m_DeformedTemplateLocator->Build(deformed, m_Problem.Template.GetTriangles(), true);
    }
    else
    {
      m_DeformedTemplateLocator->UpdatePoints(deformed);
    }
    if (NormalRule)
    {
      PointArrayType      n;
      std::vector<double> vertexSpread;
      NormalCones(
        deformed, m_Problem.Template.GetTriangles(), n, vertexSpread, m_TemplateTriangleSpread, &m_TwoSidedVertices);
      m_DeformedTemplateLocator->SetOrientationTolerances(m_TemplateTriangleSpread);
    }
    return m_DeformedTemplateLocator;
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
    NormalCones(Y, m_Problem.Template.GetTriangles(), n, spread, triangleSpread, &m_TwoSidedVertices);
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

  /** Closest (compatible) points of subject samples on the deformed template Y (its locator updated to Y first). */
  void
  QueryTemplate(const PointArrayType & Y, const PointArrayType & samples, const PointArrayType & normals,
                std::vector<ResultType> & res, double limit)
  {
    LocatorType * locator = this->UpdateTemplateLocator(Y);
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

  /** Where a closest point found on the deformed template lies on the template as given (its barycentric weights
   * applied to the template's own vertices). */
  Eigen::Vector3d
  TemplatePointOf(const ResultType & q) const
  {
    const auto &    tri = m_Problem.Template.GetTriangles();
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k)
    {
      p += q.Barycentric[k] * Row(m_Problem.TemplatePoints, tri(q.Triangle, k));
    }
    return p;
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
    if (!m_Problem.Filter.GetRejectOccludedSubjectPoints())
    {
      return;
    }
    const double              margin = m_Problem.Filter.GetMinimumRejectionDistance();
    std::vector<Eigen::Index> sighted;
    this->RejectSamplesOutOfSight(samples, res, margin, sighted, usable);
    if (sighted.empty())
    {
      return;
    }
    const std::vector<char> inside = this->SamplesInsideTheTemplate(Y, samples, res, sighted);
    this->RejectSamplesBehindANearerSubjectSurface(Y, res, margin, sighted, inside, usable);
  }

  const bool   NormalRule;
  const double MaximumAngle; // radians
  bool         ClosedTemplate{ false };

  LocatorType::Pointer SubjectLocator;
  PointArrayType       SubjectTriangleNormals;
  PointArrayType       SubjectVertexNormals; // under the normal rule
  PointArrayType       Samples;              // subject points of the symmetric term
  PointArrayType       SampleNormals;        // their vertex normals (zero without the normal rule)

  static constexpr double ThinWall = 1.0;

private:
  void
  ComputeSubjectTriangleNormals()
  {
    const auto & sp = m_Problem.Subject.GetPoints();
    const auto & st = m_Problem.Subject.GetTriangles();
    SubjectTriangleNormals.resize(st.rows(), 3);
    for (Eigen::Index f = 0; f < st.rows(); ++f)
    {
      const Eigen::Vector3d n = TriangleNormal(sp, st, f);
      const double          len = n.norm();
      SubjectTriangleNormals.row(f) = len > 0 ? Eigen::RowVector3d(n.transpose() / len) : Eigen::RowVector3d::Zero();
    }
  }

  void
  SetSubjectOrientationNormals()
  {
    const auto & st = m_Problem.Subject.GetTriangles();
    SubjectVertexNormals = ComputeVertexNormals(m_Problem.Subject);
    // The rule tests each subject triangle by the mean of its vertices' normals, not by its own facet normal: a CT
    // iso-surface's facets scatter around the surface's orientation, and a stray facet must not punch a hole in the
    // compatible surface.
    PointArrayType orientation(st.rows(), 3);
    for (Eigen::Index f = 0; f < st.rows(); ++f)
    {
      const Eigen::RowVector3d n =
        SubjectVertexNormals.row(st(f, 0)) + SubjectVertexNormals.row(st(f, 1)) + SubjectVertexNormals.row(st(f, 2));
      const double len = n.norm();
      orientation.row(f) = len > 0 ? Eigen::RowVector3d(n / len) : Eigen::RowVector3d::Zero();
    }
    SubjectLocator->SetOrientationNormals(orientation);
  }

  void
  SampleSubject()
  {
    const auto & sp = m_Problem.Subject.GetPoints();
    const auto & st = m_Problem.Subject.GetTriangles();
    // Only points used by a triangle: isolated points are not on the surface.
    std::vector<char> used(static_cast<size_t>(sp.rows()), 0);
    for (Eigen::Index f = 0; f < st.rows(); ++f)
      for (int k = 0; k < 3; ++k)
        used[static_cast<size_t>(st(f, k))] = 1;
    std::vector<Eigen::Index> ids;
    for (Eigen::Index i = 0; i < sp.rows(); ++i)
      if (used[static_cast<size_t>(i)])
        ids.push_back(i);
    const unsigned int maximum = m_Problem.Filter.GetMaximumNumberOfSubjectPoints();
    const size_t       m = (maximum == 0) ? ids.size() : std::min<size_t>(ids.size(), maximum);
    Samples.resize(static_cast<Eigen::Index>(m), 3);
    SampleNormals.resize(static_cast<Eigen::Index>(m), 3);
    for (size_t j = 0; j < m; ++j)
    {
      Samples.row(static_cast<Eigen::Index>(j)) = sp.row(ids[j * ids.size() / m]);
      SampleNormals.row(static_cast<Eigen::Index>(j)) =
        NormalRule ? Eigen::RowVector3d(SubjectVertexNormals.row(ids[j * ids.size() / m])) : Eigen::RowVector3d::Zero();
    }
  }

  /** Test (2) of RejectOccludedSamples on the usable samples farther than the margin (and the sample's own end of the
   * line) from their counterparts; `sighted` receives those the line of sight reaches. */
  void
  RejectSamplesOutOfSight(const PointArrayType & samples, const std::vector<ResultType> & res, double margin,
                          std::vector<Eigen::Index> & sighted, std::vector<char> & usable) const
  {
    constexpr double          sampleEnd = 0.5; // the sample's own triangles touch the line of sight at its end
    std::vector<Eigen::Index> candidates;
    PointArrayType            from(static_cast<Eigen::Index>(res.size()), 3), to(from.rows(), 3);
    for (size_t j = 0; j < res.size(); ++j)
    {
      const double d = res[j].Found() ? std::sqrt(res[j].SquaredDistance) : 0.0;
      if (!usable[j] || d <= margin + sampleEnd)
      {
        continue;
      }
      const Eigen::Vector3d c = ClosestPointOf(res[j]);
      const Eigen::Vector3d x = Row(samples, static_cast<Eigen::Index>(j));
      const Eigen::Vector3d u = (x - c) / d;
      const auto            k = static_cast<Eigen::Index>(candidates.size());
      from.row(k) = (c + margin * u).transpose();
      to.row(k) = (x - sampleEnd * u).transpose();
      candidates.push_back(static_cast<Eigen::Index>(j));
    }
    if (candidates.empty())
    {
      return;
    }
    from.conservativeResize(static_cast<Eigen::Index>(candidates.size()), 3);
    to.conservativeResize(from.rows(), 3);
    std::vector<char> crossed;
    SubjectLocator->IntersectSegments(from, to, crossed);
    for (size_t k = 0; k < candidates.size(); ++k)
    {
      if (crossed[k])
      {
        usable[static_cast<size_t>(candidates[k])] = 0;
      }
      else
      {
        sighted.push_back(candidates[k]);
      }
    }
  }

  /** Whether each sighted sample lies inside the deformed template Y: for a closed template the parity of a ray to
   * beyond the deformed template's box (a direction off the axes and the diagonals, so that it rarely runs through an
   * edge), for an open one behind its counterpart's face. */
  std::vector<char>
  SamplesInsideTheTemplate(const PointArrayType & Y, const PointArrayType & samples,
                           const std::vector<ResultType> & res, const std::vector<Eigen::Index> & sighted) const
  {
    const auto &          tri = m_Problem.Template.GetTriangles();
    std::vector<char>     inside(sighted.size(), 0);
    const double          reach = 2.0 * (Y.colwise().maxCoeff() - Y.colwise().minCoeff()).norm();
    const Eigen::Vector3d ray = Eigen::Vector3d(0.5406, 0.6014, 0.5882).normalized() * reach;
    cf::ParallelForChunks(
      static_cast<Eigen::Index>(sighted.size()), PointsPerTask, m_Problem.Threads, [&](Eigen::Index b, Eigen::Index e) {
        for (Eigen::Index k = b; k < e; ++k)
        {
          const Eigen::Index j = sighted[static_cast<size_t>(k)];
          const ResultType & q = res[static_cast<size_t>(j)];
          const double       x[3] = { samples(j, 0), samples(j, 1), samples(j, 2) };
          if (ClosedTemplate)
          {
            const double far[3] = { x[0] + ray[0], x[1] + ray[1], x[2] + ray[2] };
            inside[static_cast<size_t>(k)] = m_DeformedTemplateLocator->CountSegmentCrossings(x, far) % 2 == 1;
          }
          else
          {
            const Eigen::Vector3d n = TriangleNormal(Y, tri, q.Triangle);
            inside[static_cast<size_t>(k)] = (Row(samples, j) - ClosestPointOf(q)).dot(n) < 0;
          }
        }
      });
    return inside;
  }

  /** Test (1) of RejectOccludedSamples on the sighted samples inside the template. */
  void
  RejectSamplesBehindANearerSubjectSurface(const PointArrayType & Y, const std::vector<ResultType> & res, double margin,
                                           const std::vector<Eigen::Index> & sighted, const std::vector<char> & inside,
                                           std::vector<char> & usable) const
  {
    const auto &              tri = m_Problem.Template.GetTriangles();
    std::vector<Eigen::Index> behind;
    std::vector<double>       within;
    PointArrayType            Q(static_cast<Eigen::Index>(sighted.size()), 3), Nq(Q.rows(), 3);
    double                    limit = 0;
    for (size_t k = 0; k < sighted.size(); ++k)
    {
      if (!inside[k])
      {
        continue;
      }
      const Eigen::Index    j = sighted[k];
      const ResultType &    q = res[static_cast<size_t>(j)];
      const Eigen::Vector3d n = TriangleNormal(Y, tri, q.Triangle);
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

  const RegistrationProblem & m_Problem;
  LocatorType::Pointer        m_DeformedTemplateLocator;
  std::vector<double>         m_TemplateTriangleSpread;
  std::vector<char>           m_TwoSidedVertices;
};

/** The closest points of one cost evaluation: of every template vertex on the subject, of every subject sample on
 * the deformed template. */
struct ClosestPoints
{
  std::vector<ResultType> OfVertices, OfSamples;
};

/** The pairs that take part in the cost and their thresholds, selected again after every accepted step. A template
 * vertex takes part when its closest subject point is usable (found; not on the subject's open boundary, a scan's cut,
 * with RejectSubjectBoundary) and within a robust threshold; a subject sample when its counterpart is off the
 * template's open boundary, in sight (RejectOccludedSubjectPoints) and within the symmetric rejection distance. */
class PairSelection
{
public:
  PairSelection(const RegistrationProblem & problem, CorrespondenceSearch & search)
    : m_Problem(problem)
    , m_Search(search)
  {}

  bool
  IsUsableVertexPair(const ResultType & q) const
  {
    return q.Found() && !(m_Problem.Filter.GetRejectSubjectBoundary() && q.OnBoundary);
  }

  /** max(MinimumRejectionDistance, RejectionFactor × median of the usable distances). */
  double
  RobustThreshold(const std::vector<double> & d, const std::vector<char> & usable) const
  {
    std::vector<double> v;
    for (size_t i = 0; i < d.size(); ++i)
    {
      if (usable[i])
      {
        v.push_back(d[i]);
      }
    }
    return std::max(m_Problem.Filter.GetMinimumRejectionDistance(),
                    m_Problem.Filter.GetRejectionFactor() * Quantile(v, 0.5));
  }

  /** Selects the pairs at the current transform. With `lastEvaluation` (made at the current transform, searched up to
   * the thresholds) its closest points are used instead of new queries: it halves the queries of a level. */
  void
  Refresh(const ClosestPoints * lastEvaluation = nullptr)
  {
    PointArrayType          Y;
    std::vector<ResultType> res;
    const double            vertexLimit =
      lastEvaluation ? VertexThreshold : (std::isfinite(VertexThreshold) ? 4.0 * VertexThreshold : VertexThreshold);
    if (lastEvaluation)
    {
      res = lastEvaluation->OfVertices;
    }
    else
    {
      m_Problem.DeformTemplate(Y);
      // Searching only up to a few thresholds keeps queries cheap; points beyond are rejected anyway.
      m_Search.QuerySubject(Y, nullptr, res, vertexLimit);
    }
    this->SelectVertexPairs(res, vertexLimit);
    if (!m_Problem.Filter.GetSymmetric())
    {
      return;
    }
    // The symmetric threshold is a constant (below), so searching beyond it finds only pairs that are dropped.
    if (lastEvaluation)
    {
      res = lastEvaluation->OfSamples;
      m_Problem.DeformTemplate(Y);
    }
    else
    {
      m_Search.QueryTemplate(Y, m_Search.Samples, m_Search.SampleNormals, res, SampleRejectionDistance);
    }
    this->SelectSamplePairs(Y, res);
  }

  // Template vertex → subject.
  std::vector<char>   VertexUsed;
  std::vector<double> VertexDistance;
  double              VertexThreshold{ std::numeric_limits<double>::infinity() };
  // Subject sample → deformed template.
  std::vector<char>            SampleUsed;
  std::vector<double>          SampleDistance;
  std::vector<Eigen::Vector3d> SampleCounterpart; // template-space position of each sample's counterpart
  double                       SampleThreshold{ std::numeric_limits<double>::infinity() };
  double                       SampleRejectionDistance{ std::numeric_limits<double>::infinity() };

private:
  void
  SelectVertexPairs(const std::vector<ResultType> & res, double limit)
  {
    const auto n = static_cast<size_t>(m_Problem.TemplatePoints.rows());
    VertexDistance.resize(n);
    std::vector<char> usable(n);
    for (size_t i = 0; i < n; ++i)
    {
      VertexDistance[i] = res[i].Found() ? std::sqrt(res[i].SquaredDistance) : limit;
      usable[i] = this->IsUsableVertexPair(res[i]);
    }
    VertexThreshold = this->RobustThreshold(VertexDistance, usable);
    VertexUsed.resize(n);
    for (size_t i = 0; i < n; ++i)
    {
      VertexUsed[i] = usable[i] && VertexDistance[i] <= VertexThreshold;
    }
  }

  void
  SelectSamplePairs(const PointArrayType & Y, const std::vector<ResultType> & res)
  {
    const auto m = static_cast<size_t>(m_Search.Samples.rows());
    SampleDistance.resize(m);
    SampleCounterpart.resize(m);
    std::vector<char> usable(m);
    for (size_t j = 0; j < m; ++j)
    {
      SampleDistance[j] = res[j].Found() ? std::sqrt(res[j].SquaredDistance) : SampleRejectionDistance;
      usable[j] = res[j].Found() && !res[j].OnBoundary;
      if (usable[j])
      {
        SampleCounterpart[j] = m_Search.TemplatePointOf(res[j]);
      }
      else
      {
        SampleCounterpart[j].setZero();
      }
    }
    m_Search.RejectOccludedSamples(Y, m_Search.Samples, res, usable);
    // The symmetric term exists to pull the template over the parts of the subject it does not cover yet, which
    // are far by definition: a median-based threshold would discard exactly them (cone-on-sphere test). So only
    // the open boundary and an absolute distance reject subject points here.
    SampleThreshold = SampleRejectionDistance;
    SampleUsed.resize(m);
    for (size_t j = 0; j < m; ++j)
    {
      SampleUsed[j] = usable[j] && SampleDistance[j] <= SampleThreshold;
    }
  }

  const RegistrationProblem & m_Problem;
  CorrespondenceSearch &      m_Search;
};

/** Sets the transform's similarity part to x ↦ A·x + t (A = scale × rotation). */
void
SetSimilarity(TransformType & transform, const Eigen::Matrix3d & A, const Eigen::Vector3d & t)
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
  const auto                                             c = transform.GetCenter();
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
  transform.SetSimilarityParameters(p);
}

/** The similarity the levels start from: a start pose (paired landmarks, the initial pose, or the Start mode), the
 * check that the template then overlaps the subject, and a similarity ICP on the levels' cost (both terms and the
 * landmarks), after which the pairs are selected for level 0. */
class SimilarityStart
{
public:
  SimilarityStart(const RegistrationProblem & problem, CorrespondenceSearch & search, PairSelection & pairs)
    : m_Problem(problem)
    , m_Search(search)
    , m_Pairs(pairs)
  {}

  void
  Run()
  {
    Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    this->ChooseStartPose(A, t);
    SetSimilarity(*m_Problem.Transform, A, t);
    this->CheckOverlap();
    this->IterateClosestPoints();
  }

  std::string  Name; // what the fit started from (RegistrationSummary::Start)
  double       PoseSearchScore{ 0 }, PoseSearchRotation{ 0 }, PoseSearchSeconds{ 0 };
  std::string  Warning; // for the filter to issue (itkWarningMacro needs the filter)
  unsigned int Iterations{ 0 };

private:
  /** Landmarks when three or more are paired, else the initial pose, else the Start mode. */
  void
  ChooseStartPose(Eigen::Matrix3d & A, Eigen::Vector3d & t)
  {
    const auto & filter = m_Problem.Filter;
    if (m_Problem.TemplateLandmarks.size() >= 3)
    {
      WeightedSimilarity(m_Problem.TemplateLandmarks,
                         m_Problem.SubjectLandmarks,
                         std::vector<double>(m_Problem.TemplateLandmarks.size(), 1.0),
                         filter.GetEstimateScale(),
                         A,
                         t);
      Name = "landmarks";
    }
    else if (filter.HasInitialPose())
    {
      A = filter.GetInitialMatrix();
      t = filter.GetInitialOffset();
      Name = "initial pose";
    }
    else if (filter.GetStart() == RegistrationStart::Centroids)
    {
      t = Eigen::Vector3d(m_Problem.Subject.GetPoints().colwise().mean().transpose()) -
          Eigen::Vector3d(m_Problem.TemplatePoints.colwise().mean().transpose());
      Name = "centroids";
    }
    else if (filter.GetStart() == RegistrationStart::PoseSearch)
    {
      this->SearchPose(A, t);
      Name = "pose search";
    }
    else
    {
      Name = "identity";
    }
  }

  void
  SearchPose(Eigen::Matrix3d & A, Eigen::Vector3d & t)
  {
    const auto & filter = m_Problem.Filter;
    auto         search = TemplatePoseSearch::New();
    search->SetTemplate(&m_Problem.Template);
    search->SetSubject(&m_Problem.Subject);
    search->SetSubjectLocator(m_Search.SubjectLocator);
    search->SetEstimateScale(filter.GetEstimateScale());
    search->SetNumberOfThreads(filter.GetNumberOfThreads());
    search->SetSubjectName(filter.GetFixedMeshName());
    if (filter.HasSubjectFieldOfView())
    {
      search->SetFieldOfView(filter.GetSubjectFieldOfView());
    }
    const auto searchStart = Clock::now();
    search->Compute();
    PoseSearchSeconds = std::chrono::duration<double>(Clock::now() - searchStart).count();
    A = search->GetPose().Matrix;
    t = search->GetPose().Offset;
    PoseSearchScore = search->GetPose().Score;
    PoseSearchRotation = search->GetPose().RotationAngle;
  }

  /** No overlap after the start: the fit would be meaningless, so say so rather than return something. */
  void
  CheckOverlap()
  {
    const auto &   filter = m_Problem.Filter;
    const double   diagonal = BoundsDiagonal(m_Problem.Template.GetBounds());
    PointArrayType Y;
    m_Problem.DeformTemplate(Y);
    std::vector<ResultType> res;
    m_Search.SubjectLocator->FindClosestPoints(Y, res, 0.1 * diagonal);
    const auto near = std::count_if(res.begin(), res.end(), [](const ResultType & r) { return r.Found(); });
    if (near < filter.GetMinimumOverlapFraction() * static_cast<double>(res.size()))
    {
      cfThrowMacro(filter.GetFixedMeshName()
                   << ": no overlap with the template after the " << Name << " start (" << near << " of " << res.size()
                   << " template vertices within " << 0.1 * diagonal << " mm of the subject)");
    }
    if (m_Search.NormalRule)
    {
      this->WarnWhenOrientedOppositely(Y, res, near);
    }
  }

  /** Meshes oriented oppositely (an STL with inward normals) would leave the normal rule almost nothing to pair. Not an
   * error: a template started inside a CT's skull is also nearest to the inner table, and the compatible search finds
   * the outer one. */
  void
  WarnWhenOrientedOppositely(const PointArrayType & Y, const std::vector<ResultType> & res, std::int64_t near)
  {
    PointArrayType      n;
    std::vector<double> vertexSpread, triangleSpread;
    NormalCones(Y, m_Problem.Template.GetTriangles(), n, vertexSpread, triangleSpread);
    std::int64_t opposed = 0;
    for (Eigen::Index i = 0; i < Y.rows(); ++i)
    {
      const auto & q = res[static_cast<size_t>(i)];
      opposed += q.Found() && n.row(i).dot(m_Search.SubjectTriangleNormals.row(q.Triangle)) < 0;
    }
    if (opposed > 0.75 * static_cast<double>(near))
    {
      std::ostringstream os;
      os << m_Problem.Filter.GetFixedMeshName() << ": " << opposed << " of " << near
         << " template vertices near the subject face away from their closest subject triangle; both meshes need "
            "outward normals for the normal rule (MaximumNormalAngle 180 turns it off)";
      Warning = os.str();
    }
  }

  /** ICP on evenly strided subsets: 7 parameters need far fewer pairs than the deformation levels, and the full sets
   * made the similarity start a third of a face fit; with 2000 + 2000 the fitted similarity differs by well under
   * the fit's own error (README.md, "Measured"). */
  void
  IterateClosestPoints()
  {
    const auto &   filter = m_Problem.Filter;
    const auto     vertexIds = StridedSubset(m_Problem.TemplatePoints.rows(), SimilaritySamples);
    const auto     sampleIds = StridedSubset(filter.GetSymmetric() ? m_Search.Samples.rows() : 0, SimilaritySamples);
    PointArrayType samples(static_cast<Eigen::Index>(sampleIds.size()), 3), sampleNormals(samples.rows(), 3);
    for (size_t j = 0; j < sampleIds.size(); ++j)
    {
      samples.row(static_cast<Eigen::Index>(j)) = m_Search.Samples.row(sampleIds[j]);
      sampleNormals.row(static_cast<Eigen::Index>(j)) = m_Search.SampleNormals.row(sampleIds[j]);
    }
    double          threshold = std::numeric_limits<double>::infinity();
    double          previous = std::numeric_limits<double>::infinity();
    PointArrayType  Y;
    Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    for (unsigned int it = 0; it < filter.GetSimilarityIterations(); ++it)
    {
      m_Problem.DeformTemplate(Y);
      WeightedPointPairs pairs;
      double             cost = 0;
      const size_t       vertexPairs = this->AddVertexPairs(Y, vertexIds, threshold, pairs, cost);
      if (samples.rows() > 0)
      {
        this->AddSamplePairs(Y, samples, sampleNormals, pairs);
      }
      for (size_t k = 0; k < m_Problem.TemplateLandmarks.size(); ++k)
      {
        pairs.Add(m_Problem.TemplateLandmarks[k], m_Problem.SubjectLandmarks[k]);
      }
      pairs.CloseGroup(filter.GetLandmarkWeight());
      if (pairs.Size() < 4 || vertexPairs == 0)
      {
        cfThrowMacro(filter.GetFixedMeshName() << ": fewer than 4 template points found a counterpart on the subject");
      }
      pairs.FitSimilarity(filter.GetEstimateScale(), A, t);
      SetSimilarity(*m_Problem.Transform, A, t);
      ++Iterations;
      if (std::abs(previous - cost) <= 1e-3 * cost)
      {
        break;
      }
      previous = cost;
    }
    m_Pairs.VertexThreshold = threshold;
    m_Pairs.Refresh();
  }

  /** Template→subject pairs of one ICP step: the subset's vertices whose closest subject point is usable and within the
   * robust threshold (updated from this step's distances). `cost` receives their mean squared distance. */
  size_t
  AddVertexPairs(const PointArrayType & Y, const std::vector<Eigen::Index> & ids, double & threshold,
                 WeightedPointPairs & pairs, double & cost) const
  {
    std::vector<ResultType> res;
    // Searching only up to a few thresholds keeps queries cheap; points beyond are rejected anyway.
    m_Search.QuerySubject(Y, &ids, res, std::isfinite(threshold) ? 4.0 * threshold : threshold);
    std::vector<double> d(res.size());
    std::vector<char>   usable(res.size());
    for (size_t k = 0; k < res.size(); ++k)
    {
      usable[k] = m_Pairs.IsUsableVertexPair(res[k]);
      d[k] = res[k].Found() ? std::sqrt(res[k].SquaredDistance) : 0.0;
    }
    threshold = m_Pairs.RobustThreshold(d, usable);
    cost = 0;
    for (size_t k = 0; k < res.size(); ++k)
    {
      if (usable[k] && d[k] <= threshold)
      {
        pairs.Add(Row(m_Problem.TemplatePoints, ids[k]), ClosestPointOf(res[k]));
        cost += d[k] * d[k];
      }
    }
    const size_t count = pairs.CloseGroup(1.0);
    cost /= static_cast<double>(std::max<size_t>(1, count));
    return count;
  }

  /** Subject→template pairs of one ICP step: the samples whose counterpart on the deformed template is off its open
   * boundary and in sight, paired with where that counterpart lies on the template as given. */
  void
  AddSamplePairs(const PointArrayType & Y, const PointArrayType & samples, const PointArrayType & normals,
                 WeightedPointPairs & pairs)
  {
    std::vector<ResultType> res;
    m_Search.QueryTemplate(Y, samples, normals, res, m_Pairs.SampleRejectionDistance);
    std::vector<char> usable(res.size());
    for (size_t j = 0; j < res.size(); ++j)
    {
      usable[j] = res[j].Found() && !res[j].OnBoundary;
    }
    m_Search.RejectOccludedSamples(Y, samples, res, usable);
    for (size_t j = 0; j < res.size(); ++j)
    {
      if (usable[j])
      {
        pairs.Add(m_Search.TemplatePointOf(res[j]), Row(samples, static_cast<Eigen::Index>(j)));
      }
    }
    pairs.CloseGroup(m_Problem.Filter.GetSymmetricWeight());
  }

  const RegistrationProblem & m_Problem;
  CorrespondenceSearch &      m_Search;
  PairSelection &             m_Pairs;
};

/** The cost of one octree level as Levenberg–Marquardt sees it, in the level's node displacements (the similarity and
 * the coarser levels frozen). Residual rows, in this order: template vertex → subject (point-to-plane), subject
 * sample → deformed template, landmarks (3 each), membrane regulariser (3 per grid edge). A trial that folds the
 * template is infeasible. */
class LevelCost
{
public:
  LevelCost(const RegistrationProblem & problem, CorrespondenceSearch & search, const PairSelection & pairs,
            StageTimes & times)
    : m_Problem(problem)
    , m_Search(search)
    , m_Pairs(pairs)
    , m_Times(times)
  {}

  /** Where folds are checked (template vertices and triangle centroids) and the template's triangle normals under the
   * similarity alone, against which a flipped triangle is recognised. Called once, after the similarity start. */
  void
  PrepareFoldCheck()
  {
    const PointArrayType & X = m_Problem.TemplatePoints;
    const auto &           tri = m_Problem.Template.GetTriangles();
    m_CheckPoints.resize(X.rows() + tri.rows(), 3);
    m_CheckPoints.topRows(X.rows()) = X;
    for (Eigen::Index f = 0; f < tri.rows(); ++f)
    {
      m_CheckPoints.row(X.rows() + f) = (X.row(tri(f, 0)) + X.row(tri(f, 1)) + X.row(tri(f, 2))) / 3.0;
    }
    const auto *   sim = m_Problem.Transform->GetSimilarityTransform();
    PointArrayType Y(X.rows(), 3);
    for (Eigen::Index i = 0; i < X.rows(); ++i)
    {
      const auto y = sim->TransformPoint(ToPoint(X.data() + 3 * i));
      Y.row(i) << y[0], y[1], y[2];
    }
    m_SimilarityTriangleNormals.resize(tri.rows(), 3);
    for (Eigen::Index f = 0; f < tri.rows(); ++f)
    {
      m_SimilarityTriangleNormals.row(f) = TriangleNormal(Y, tri, f).transpose();
    }
  }

  /** The unknowns of `level` (its active nodes, activated before), its membrane edges, the frozen coarser levels'
   * gradient at the check points, and the level's landmark and regulariser weights. */
  void
  PrepareLevel(unsigned int level)
  {
    const auto & filter = m_Problem.Filter;
    m_Level = level;
    m_ParameterOffset = m_Problem.Transform->GetLevelParameterOffset(level);
    NumberOfUnknowns = 3 * static_cast<Eigen::Index>(m_Problem.Transform->GetActiveNodes(level).size());
    this->FindMembraneEdges();
    this->FreezeCoarserLevels();
    m_LandmarkWeight = filter.GetLandmarkWeight() * std::pow(filter.GetLandmarkWeightDecay(), level);
    m_RegularizationWeight = filter.GetRegularizationWeight() * std::pow(filter.GetLevelRegularizationFactor(), level) /
                             static_cast<double>(m_Problem.TemplatePoints.rows());
  }

  void
  SetLevelValues(const VectorType & v)
  {
    auto p = m_Problem.Transform->GetParameters();
    for (Eigen::Index i = 0; i < v.size(); ++i)
    {
      p[static_cast<unsigned int>(m_ParameterOffset + i)] = v[i];
    }
    m_Problem.Transform->SetParameters(p);
  }

  VectorType
  GetLevelValues() const
  {
    VectorType v(NumberOfUnknowns);
    for (Eigen::Index i = 0; i < v.size(); ++i)
    {
      v[i] = m_Problem.Transform->GetParameters()[static_cast<unsigned int>(m_ParameterOffset + i)];
    }
    return v;
  }

  /** Minimum det(I + ∇D) over template vertices and triangle centroids, and the number of flipped triangles. */
  void
  FoldCheck(const PointArrayType & Y, double & minDet, std::int64_t & flipped) const
  {
    // Checked where the template lives (vertices and triangle centroids): cell centres of a freshly refined level
    // can sit in empty space compressed by coarser levels, and rejecting every step for them would stall the fit.
    const PointArrayType & P = m_CheckPoints;
    std::vector<double>    det(static_cast<size_t>(P.rows()));
    // The coarser levels are frozen while a level is optimised: their gradient is kept per point (PrepareLevel) and
    // only the current level is evaluated (the full sum was a noticeable share of a face fit).
    const bool         frozen = m_FrozenGradient.rows() == P.rows();
    const unsigned int first = frozen ? m_Level : 0;
    const unsigned int last = frozen ? m_Level : TransformType::MaximumNumberOfLevels;
    cf::ParallelForChunks(P.rows(), PointsPerTask, m_Problem.Threads, [&](Eigen::Index b, Eigen::Index e) {
      for (Eigen::Index i = b; i < e; ++i)
      {
        double d[3], g[9];
        m_Problem.Transform->ComputeDeformationAndGradient(P.data() + 3 * i, d, g, first, last);
        if (frozen)
        {
          for (int k = 0; k < 9; ++k)
          {
            g[k] += m_FrozenGradient(i, k);
          }
        }
        const Eigen::Matrix3d G =
          Eigen::Matrix3d::Identity() + Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(g);
        det[static_cast<size_t>(i)] = G.determinant();
      }
    });
    minDet = *std::min_element(det.begin(), det.end());
    flipped = 0;
    const auto & tri = m_Problem.Template.GetTriangles();
    for (Eigen::Index f = 0; f < tri.rows(); ++f)
    {
      const Eigen::Vector3d n = TriangleNormal(Y, tri, f);
      if (m_SimilarityTriangleNormals.row(f).squaredNorm() > 0 && n.dot(Row(m_SimilarityTriangleNormals, f)) <= 0)
      {
        ++flipped;
      }
    }
  }

  /** Residuals (and Jacobian) of the level's cost at level values v; false when the trial folds the template. */
  bool
  Evaluate(const VectorType & v, VectorType & r, SparseMatrixType * J)
  {
    ++Evaluations;
    auto clock = Clock::now();
    // After an accepted step the optimizer evaluates the same point again with the re-selected pairs: the deformed
    // template and its closest points are those of the trial (the pairs kept were found within the old thresholds,
    // see PairSelection::Refresh), so only residuals and Jacobian are rebuilt. Half of a level's evaluations are such
    // repeats.
    const bool repeat =
      m_CacheValid && m_CachedLevel == m_Level && m_CachedValues.size() == v.size() && m_CachedValues == v;
    m_CacheValid = false;
    this->SetLevelValues(v);
    PointArrayType & Y = m_CachedDeformed;
    if (!repeat && !this->DeformWithoutFolds(Y, clock))
    {
      return false;
    }
    const Rows rows{ m_Problem.TemplatePoints.rows(),
                     m_Problem.Filter.GetSymmetric() ? m_Search.Samples.rows() : 0,
                     static_cast<Eigen::Index>(m_Problem.TemplateLandmarks.size()),
                     static_cast<Eigen::Index>(m_Edges.size()) };
    r.setZero(rows.Total());
    const auto &    matrix = m_Problem.Transform->GetSimilarityTransform()->GetMatrix();
    Eigen::Matrix3d similarity;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        similarity(a, b) = matrix(a, b);
    if (J)
    {
      // Buffers kept between evaluations: zero-filling the triplets afresh each time costs page faults (README).
      m_VertexTriplets.resize(static_cast<size_t>(rows.Vertices * VertexTripletCapacity));
      m_VertexTripletCount.assign(static_cast<size_t>(rows.Vertices), 0);
      m_SampleTriplets.resize(static_cast<size_t>(rows.Samples * SampleTripletCapacity));
      m_SampleTripletCount.assign(static_cast<size_t>(rows.Samples), 0);
    }
    this->AddTemplateToSubjectResiduals(Y, repeat, similarity, r, J != nullptr);
    m_Times.Charge("evaluate: template->subject", clock);
    if (rows.Samples > 0)
    {
      this->AddSubjectToTemplateResiduals(Y, repeat, similarity, r, J != nullptr);
    }
    m_Times.Charge("evaluate: subject->template", clock);
    if (m_Problem.Filter.GetDebug())
    {
      this->TraceTerms(r, rows);
    }
    m_Triplets.clear();
    if (J)
    {
      this->CollectTermTriplets(rows);
    }
    if (rows.Landmarks > 0)
    {
      this->AddLandmarkResiduals(rows, similarity, r, J != nullptr);
    }
    this->AddMembraneResiduals(rows, v, r, J != nullptr);
    if (J)
    {
      J->resize(rows.Total(), NumberOfUnknowns);
      J->setFromTriplets(m_Triplets.begin(), m_Triplets.end());
    }
    m_Times.Charge("evaluate: assembly", clock);
    m_CacheValid = true;
    m_CachedLevel = m_Level;
    m_CachedValues = v;
    return true;
  }

  Eigen::Index  NumberOfUnknowns{ 0 };
  unsigned int  Evaluations{ 0 };
  ClosestPoints LastEvaluation; // of the last feasible evaluation, at the values it was made at

private:
  /** The residual rows: one per template vertex, one per subject sample, three per landmark and per membrane edge. */
  struct Rows
  {
    Eigen::Index Vertices, Samples, Landmarks, Edges;
    Eigen::Index
    FirstLandmark() const
    {
      return Vertices + Samples;
    }
    Eigen::Index
    FirstEdge() const
    {
      return Vertices + Samples + 3 * Landmarks;
    }
    Eigen::Index
    Total() const
    {
      return Vertices + Samples + 3 * Landmarks + 3 * Edges;
    }
  };
  static constexpr int VertexTripletCapacity = 24, SampleTripletCapacity = 72;

  /** Grid neighbours of the level's active nodes, by local rank; an inactive neighbour (fixed at zero) is -1. */
  void
  FindMembraneEdges()
  {
    const auto &       nodes = m_Problem.Transform->GetActiveNodes(m_Level);
    const std::int64_t n = m_Problem.Transform->GetNodesPerAxis(m_Level);
    m_Edges.clear();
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
            m_Edges.emplace_back(static_cast<std::int64_t>(r), -1);
          }
          else if (rank > static_cast<std::int64_t>(r))
          {
            m_Edges.emplace_back(static_cast<std::int64_t>(r), rank);
          }
        }
      }
    }
  }

  /** ∇D of the levels coarser than the current one at each check point, for FoldCheck. */
  void
  FreezeCoarserLevels()
  {
    m_FrozenGradient.setZero(m_CheckPoints.rows(), 9);
    if (m_Level > 0)
    {
      cf::ParallelForChunks(
        m_CheckPoints.rows(), PointsPerTask, m_Problem.Threads, [&](Eigen::Index b, Eigen::Index e) {
          for (Eigen::Index i = b; i < e; ++i)
          {
            double d[3];
            m_Problem.Transform->ComputeDeformationAndGradient(
              m_CheckPoints.data() + 3 * i, d, m_FrozenGradient.data() + 9 * i, 0, m_Level - 1);
          }
        });
    }
  }

  /** Deforms the template at the trial values; false when the trial folds it. */
  bool
  DeformWithoutFolds(PointArrayType & Y, Clock::time_point & clock)
  {
    m_Problem.DeformTemplate(Y);
    m_Times.Charge("evaluate: deform", clock);
    double       minDet;
    std::int64_t flipped;
    this->FoldCheck(Y, minDet, flipped);
    m_Times.Charge("evaluate: fold check", clock);
    if (minDet < m_Problem.Filter.GetMinimumJacobianDeterminant() || flipped > 0)
    {
      if (m_Problem.Filter.GetDebug())
        std::cerr << "infeasible: min det " << minDet << ", flipped " << flipped << "\n";
      return false;
    }
    return true;
  }

  /** Template → subject, point-to-plane (exact distance gradient off the faces). */
  void
  AddTemplateToSubjectResiduals(const PointArrayType & Y, bool repeat, const Eigen::Matrix3d & similarity,
                                VectorType & r, bool jacobian)
  {
    const PointArrayType & X = m_Problem.TemplatePoints;
    const Eigen::Index     N = X.rows();
    const double           wf = std::sqrt(1.0 / static_cast<double>(std::max<Eigen::Index>(1, N)));
    const double           tau = m_Pairs.VertexThreshold;
    auto &                 res = LastEvaluation.OfVertices;
    if (!repeat)
    {
      m_Search.QuerySubject(Y, nullptr, res, tau);
    }
    cf::ParallelForChunks(N, PointsPerTask, m_Problem.Threads, [&](Eigen::Index b, Eigen::Index e) {
      TransformType::NodeWeights nw;
      for (Eigen::Index i = b; i < e; ++i)
      {
        if (!m_Pairs.VertexUsed[static_cast<size_t>(i)])
        {
          continue;
        }
        const ResultType & q = res[static_cast<size_t>(i)];
        if (!q.Found() || (m_Problem.Filter.GetRejectSubjectBoundary() && q.OnBoundary))
        {
          r[i] = wf * TruncatedDistance(q, tau);
          continue;
        }
        const Eigen::Vector3d y = Row(Y, i), c = ClosestPointOf(q);
        const Eigen::Vector3d n =
          DistanceDirection(q, y - c, [&] { return Row(m_Search.SubjectTriangleNormals, q.Triangle); });
        r[i] = wf * n.dot(y - c);
        if (jacobian)
        {
          const Eigen::Vector3d g = wf * (similarity.transpose() * n);
          m_Problem.Transform->ComputeNodeWeights(ToPoint(X.data() + 3 * i), nw, m_Level, m_Level);
          Triplet * out = m_VertexTriplets.data() + i * VertexTripletCapacity;
          int       cnt = 0;
          for (unsigned int k = 0; k < nw.Count; ++k)
          {
            const auto col = nw.Parameter[k] - m_ParameterOffset;
            for (int a = 0; a < 3; ++a)
            {
              out[cnt++] = Triplet(static_cast<int>(i), static_cast<int>(col + a), nw.Weight[k] * g[a]);
            }
          }
          m_VertexTripletCount[static_cast<size_t>(i)] = cnt;
        }
      }
    });
  }

  /** Subject → deformed template: the residual spreads over the closest triangle's 3 vertices. */
  void
  AddSubjectToTemplateResiduals(const PointArrayType & Y, bool repeat, const Eigen::Matrix3d & similarity,
                                VectorType & r, bool jacobian)
  {
    const PointArrayType & X = m_Problem.TemplatePoints;
    const PointArrayType & S = m_Search.Samples;
    const Eigen::Index     N = X.rows(), M = S.rows();
    const double           ws = std::sqrt(m_Problem.Filter.GetSymmetricWeight() / static_cast<double>(M));
    const double           tau = m_Pairs.SampleThreshold;
    auto &                 res = LastEvaluation.OfSamples;
    if (!repeat)
    {
      m_Search.QueryTemplate(Y, S, m_Search.SampleNormals, res, tau);
    }
    const auto & tri = m_Problem.Template.GetTriangles();
    cf::ParallelForChunks(M, PointsPerTask, m_Problem.Threads, [&](Eigen::Index b, Eigen::Index e) {
      TransformType::NodeWeights nw;
      for (Eigen::Index j = b; j < e; ++j)
      {
        if (!m_Pairs.SampleUsed[static_cast<size_t>(j)])
        {
          continue;
        }
        const ResultType & q = res[static_cast<size_t>(j)];
        const Eigen::Index row = N + j;
        if (!q.Found() || q.OnBoundary) // on the template's border: it must not pull the border outward
        {
          r[row] = ws * TruncatedDistance(q, tau);
          continue;
        }
        const Eigen::Vector3d s = Row(S, j), c = ClosestPointOf(q);
        const Eigen::Vector3d n = DistanceDirection(q, c - s, [&] {
          const Eigen::Vector3d face = TriangleNormal(Y, tri, q.Triangle);
          const double          len = face.norm();
          return len > 0 ? Eigen::Vector3d(face / len) : Eigen::Vector3d::Zero();
        });
        r[row] = ws * n.dot(c - s);
        if (jacobian)
        {
          const Eigen::Vector3d g = ws * (similarity.transpose() * n);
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
            m_Problem.Transform->ComputeNodeWeights(ToPoint(X.data() + 3 * tri(q.Triangle, k)), nw, m_Level, m_Level);
            for (unsigned int m = 0; m < nw.Count; ++m)
            {
              const auto c0 = nw.Parameter[m] - m_ParameterOffset;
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
          Triplet * out = m_SampleTriplets.data() + j * SampleTripletCapacity;
          int       cnt = 0;
          for (int m = 0; m < distinct; ++m)
          {
            for (int a = 0; a < 3; ++a)
            {
              out[cnt++] = Triplet(static_cast<int>(row), static_cast<int>(col[m] + a), wt[m] * g[a]);
            }
          }
          m_SampleTripletCount[static_cast<size_t>(j)] = cnt;
        }
      }
    });
  }

  /** DebugOn(): each term's half squared sum, and the part of it from pairs that left their surface (truncated). */
  void
  TraceTerms(const VectorType & r, const Rows & rows) const
  {
    const Eigen::Index N = rows.Vertices, M = rows.Samples;
    const auto &       forward = LastEvaluation.OfVertices;
    const auto &       symmetric = LastEvaluation.OfSamples;
    double             fc = 0, sc = 0, ft = 0, st = 0;
    std::int64_t       fn = 0, sn = 0;
    for (Eigen::Index i = 0; i < N; ++i)
    {
      fc += 0.5 * r[i] * r[i];
      if (m_Pairs.VertexUsed[static_cast<size_t>(i)] && !m_Pairs.IsUsableVertexPair(forward[static_cast<size_t>(i)]))
      {
        ++fn;
        ft += 0.5 * r[i] * r[i];
      }
    }
    for (Eigen::Index j = 0; j < M; ++j)
    {
      sc += 0.5 * r[N + j] * r[N + j];
      if (m_Pairs.SampleUsed[static_cast<size_t>(j)] &&
          !(symmetric[static_cast<size_t>(j)].Found() && !symmetric[static_cast<size_t>(j)].OnBoundary))
      {
        ++sn;
        st += 0.5 * r[N + j] * r[N + j];
      }
    }
    std::cerr << "  eval: forward " << fc << " (" << fn << " truncated: " << ft << "), symmetric " << sc << " (" << sn
              << " truncated: " << st << ")\n";
  }

  /** The Jacobian entries of both distance terms, row by row, ahead of the landmarks' and the membrane's. */
  void
  CollectTermTriplets(const Rows & rows)
  {
    size_t total = 0;
    for (int c : m_VertexTripletCount)
      total += static_cast<size_t>(c);
    for (int c : m_SampleTripletCount)
      total += static_cast<size_t>(c);
    m_Triplets.reserve(total + static_cast<size_t>(24 * 3 * rows.Landmarks + 6 * rows.Edges));
    for (Eigen::Index i = 0; i < rows.Vertices; ++i)
      m_Triplets.insert(m_Triplets.end(),
                        m_VertexTriplets.begin() + i * VertexTripletCapacity,
                        m_VertexTriplets.begin() + i * VertexTripletCapacity +
                          m_VertexTripletCount[static_cast<size_t>(i)]);
    for (Eigen::Index j = 0; j < rows.Samples; ++j)
      m_Triplets.insert(m_Triplets.end(),
                        m_SampleTriplets.begin() + j * SampleTripletCapacity,
                        m_SampleTriplets.begin() + j * SampleTripletCapacity +
                          m_SampleTripletCount[static_cast<size_t>(j)]);
  }

  void
  AddLandmarkResiduals(const Rows & rows, const Eigen::Matrix3d & similarity, VectorType & r, bool jacobian)
  {
    const auto &               from = m_Problem.TemplateLandmarks;
    const auto &               to = m_Problem.SubjectLandmarks;
    const Eigen::Index         K = rows.Landmarks;
    const double               wl = std::sqrt(m_LandmarkWeight / static_cast<double>(K));
    TransformType::NodeWeights nw;
    for (Eigen::Index k = 0; k < K; ++k)
    {
      const auto         y = m_Problem.Transform->TransformPoint(ToPoint(from[static_cast<size_t>(k)].data()));
      const Eigen::Index row = rows.FirstLandmark() + 3 * k;
      for (int a = 0; a < 3; ++a)
      {
        r[row + a] = wl * (y[a] - to[static_cast<size_t>(k)][a]);
      }
      if (jacobian)
      {
        m_Problem.Transform->ComputeNodeWeights(ToPoint(from[static_cast<size_t>(k)].data()), nw, m_Level, m_Level);
        for (unsigned int m = 0; m < nw.Count; ++m)
        {
          for (int out = 0; out < 3; ++out)
            for (int a = 0; a < 3; ++a)
              m_Triplets.emplace_back(static_cast<int>(row + out),
                                      static_cast<int>(nw.Parameter[m] - m_ParameterOffset + a),
                                      wl * nw.Weight[m] * similarity(out, a));
        }
      }
    }
  }

  /** Membrane regulariser on the level's nodes (inactive neighbours are fixed at zero). */
  void
  AddMembraneResiduals(const Rows & rows, const VectorType & v, VectorType & r, bool jacobian)
  {
    const double wr = std::sqrt(m_RegularizationWeight);
    for (Eigen::Index e = 0; e < rows.Edges; ++e)
    {
      const auto [a, b] = m_Edges[static_cast<size_t>(e)];
      const Eigen::Index row = rows.FirstEdge() + 3 * e;
      for (int c = 0; c < 3; ++c)
      {
        r[row + c] = wr * (v[3 * a + c] - (b >= 0 ? v[3 * b + c] : 0.0));
        if (jacobian)
        {
          m_Triplets.emplace_back(static_cast<int>(row + c), static_cast<int>(3 * a + c), wr);
          if (b >= 0)
          {
            m_Triplets.emplace_back(static_cast<int>(row + c), static_cast<int>(3 * b + c), -wr);
          }
        }
      }
    }
  }

  const RegistrationProblem & m_Problem;
  CorrespondenceSearch &      m_Search;
  const PairSelection &       m_Pairs;
  StageTimes &                m_Times;

  // The level being optimised.
  unsigned int                                       m_Level{ 0 };
  std::int64_t                                       m_ParameterOffset{ 0 };
  std::vector<std::pair<std::int64_t, std::int64_t>> m_Edges; // local node ranks; second -1 = fixed (inactive) node
  double                                             m_LandmarkWeight{ 0 }, m_RegularizationWeight{ 0 };

  // Fold check: template vertices and triangle centroids, the coarser levels' ∇D there (row-major 3×3 per row), and
  // the template's triangle normals under the similarity only.
  PointArrayType                                            m_CheckPoints;
  Eigen::Matrix<double, Eigen::Dynamic, 9, Eigen::RowMajor> m_FrozenGradient;
  PointArrayType                                            m_SimilarityTriangleNormals;

  // Jacobian entries: fixed slots per vertex and per sample (filled in parallel), then all in row order.
  std::vector<Triplet> m_VertexTriplets, m_SampleTriplets, m_Triplets;
  std::vector<int>     m_VertexTripletCount, m_SampleTripletCount;

  // The last feasible evaluation: its level values and deformed template (closest points in LastEvaluation).
  bool           m_CacheValid{ false };
  unsigned int   m_CachedLevel{ 0 };
  VectorType     m_CachedValues;
  PointArrayType m_CachedDeformed;
};
} // namespace

/** One GenerateData() run: the parts above put together, the level schedule (coarse to fine, each level one
 * Levenberg–Marquardt run) and the figures of the fit. */
class MeshToMeshRegistrationFilter::Implementation
{
public:
  Implementation(MeshToMeshRegistrationFilter & filter, const TriangleMesh & templateMesh, const TriangleMesh & subject,
                 TransformType * transform)
    : Problem(filter, templateMesh, subject, transform)
    , Search(Problem)
    , Pairs(Problem, Search)
    , Start(Problem, Search, Pairs)
    , Cost(Problem, Search, Pairs, Times)
    , m_Filter(filter)
    , m_Begin(Clock::now())
    , m_Trace(filter.GetDebug())
  {}

  /** The octree's root box around the template, the similarity's centre (the box's), and the symmetric rejection
   * distance, which depends on whether the template is closed. */
  void
  PlaceOctree()
  {
    const auto & filter = Problem.Filter;
    const auto   b = Problem.Template.GetBounds();
    Problem.Transform->SetGridFromBounds(b, filter.GetGridMargin(), std::max(1u, filter.GetNumberOfLevels()));
    OctreeTrilinearTransform::InputPointType centre;
    for (unsigned int a = 0; a < 3; ++a)
    {
      centre[a] = 0.5 * (b[2 * a] + b[2 * a + 1]);
    }
    Problem.Transform->SetCenter(centre);
    // An open template (a face patch) fitted onto a whole-head skin: subject points of the scalp, ears and neck
    // that do not land on the patch's border still lie a few mm to cm away, and at 10 % of the diagonal they pulled
    // the patch off the face (a quarter of its vertices invalid); at 2 % almost none (Pipeline's README.md,
    // "Choices", has the figures). A closed template covers its whole subject, so the wide default
    // stays: it is what lets the symmetric term pull a sparse template over parts it does not cover yet.
    const double diagonal = BoundsDiagonal(b);
    const bool   openTemplate = ComputeEdgeTopology(Problem.Template).BoundaryEdges > 0;
    Search.ClosedTemplate = !openTemplate;
    Pairs.SampleRejectionDistance = filter.GetSymmetricRejectionDistance() > 0 ? filter.GetSymmetricRejectionDistance()
                                                                               : (openTemplate ? 0.02 : 0.1) * diagonal;
  }

  /** The similarity start (SimilarityStart), then the fold check's reference. */
  void
  StartFromASimilarity()
  {
    auto clock = Clock::now();
    Search.FindTwoSidedVertices();
    Start.Run();
    Times.Charge("similarity", clock);
    Cost.PrepareFoldCheck();
    this->Lap("similarity");
    if (m_Trace)
      std::cerr << "similarity ICP iterations " << Start.Iterations << "\n";
  }

  /** Coarse to fine: level 0 is one cube over the template's box; a finer level refines only the cubes that still
   * hold far points, and the fit stops early when none does. */
  void
  FitLevels()
  {
    const unsigned int levels = Problem.Filter.GetNumberOfLevels();
    for (unsigned int level = 0; level < levels; ++level)
    {
      if (!this->ActivateLevel(level))
      {
        break; // every point is already within the refinement distance
      }
      Cost.PrepareLevel(level);
      this->OptimizeLevel(level);
    }
    this->Lap("levels");
  }

  /** The deformed template with its Distance and Valid arrays into `output`, and the figures of the fit. */
  RegistrationSummary
  Summarize(TriangleMesh & output)
  {
    auto           clock = Clock::now();
    PointArrayType Y;
    Problem.DeformTemplate(Y);
    output.DeepCopy(&Problem.Template);
    output.SetPoints(Y);
    RegistrationSummary summary;
    this->SetDistanceArraysAndTemplateToSubjectFigures(Y, output, summary);
    this->SubjectToTemplateFigures(Y, summary);
    this->LandmarkFigures(summary);
    Cost.FoldCheck(Y, summary.MinimumJacobianDeterminant, summary.FlippedTriangles);
    summary.MinimumJacobianDeterminant *= std::pow(Problem.Transform->GetSimilarityTransform()->GetScale(), 3);
    summary.Iterations = m_Iterations;
    summary.Evaluations = Cost.Evaluations;
    summary.Start = Start.Name;
    summary.PoseSearchScore = Start.PoseSearchScore;
    summary.PoseSearchRotation = Start.PoseSearchRotation;
    summary.PoseSearchSeconds = Start.PoseSearchSeconds;
    summary.NumberOfParameters = Problem.Transform->GetNumberOfParameters();
    summary.Seconds = std::chrono::duration<double>(Clock::now() - m_Begin).count();
    Times.Charge("outputs and summary", clock);
    if (m_Trace)
    {
      Times.Print(std::cerr);
    }
    return summary;
  }

  RegistrationProblem  Problem;
  StageTimes           Times;
  CorrespondenceSearch Search;
  PairSelection        Pairs;
  SimilarityStart      Start;
  LevelCost            Cost;

private:
  /** DebugOn(): the time since the start of the run and the evaluations so far. */
  void
  Lap(const char * what) const
  {
    if (m_Trace)
      std::cerr << what << " at " << std::chrono::duration<double>(Clock::now() - m_Begin).count() << " s, evaluations "
                << Cost.Evaluations << "\n";
  }

  /** Activates level 0's one cube, or the cubes of a finer level to refine; false when there are none. */
  bool
  ActivateLevel(unsigned int level)
  {
    if (level == 0)
    {
      Problem.Transform->ActivateCells(0, { 0 });
      return true;
    }
    const auto cells = this->CellsToRefine(level);
    if (cells.empty())
    {
      return false;
    }
    Problem.Transform->ActivateCells(level, cells);
    return true;
  }

  /** Cubes of `level` to refine: those holding template vertices or subject counterparts farther than the
   * refinement distance, dilated by one cube so the deformation fades out smoothly. */
  std::vector<TransformType::LinearNodeIndex>
  CellsToRefine(unsigned int level) const
  {
    const auto                               c = static_cast<std::int64_t>(1) << level;
    const double                             refinement = Problem.Filter.GetRefinementDistance();
    std::set<TransformType::LinearNodeIndex> seeds;
    for (size_t i = 0; i < Pairs.VertexUsed.size(); ++i)
    {
      if (Pairs.VertexUsed[i] && Pairs.VertexDistance[i] > refinement)
      {
        seeds.insert(Problem.Transform->GetCellIndex(level, ToPoint(Problem.TemplatePoints.data() + 3 * i)));
      }
    }
    for (size_t j = 0; j < Pairs.SampleUsed.size(); ++j)
    {
      if (Pairs.SampleUsed[j] && Pairs.SampleDistance[j] > refinement)
      {
        seeds.insert(Problem.Transform->GetCellIndex(level, ToPoint(Pairs.SampleCounterpart[j].data())));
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

  /** Levenberg–Marquardt on the level's unknowns, the pairs re-selected after every accepted step. */
  void
  OptimizeLevel(unsigned int level)
  {
    const auto &       filter = Problem.Filter;
    const unsigned int iterationsPerLevel = filter.GetMaximumIterationsPerLevel();
    const float        levelsTotal = static_cast<float>(filter.GetNumberOfLevels() + 1);
    auto               optimizer = SparseLevenbergMarquardtOptimizer::New();
    optimizer->SetMaximumNumberOfIterations(iterationsPerLevel);
    optimizer->SetDebug(filter.GetDebug());
    optimizer->SetNumberOfThreads(filter.GetNumberOfThreads());
    optimizer->SetFunctionTolerance(1e-3);
    // Above ~1000 nodes the fill-in of LDLT on a 3D grid dominates a face fit; CG on the damped system is far cheaper
    // and as good for an LM step. The limit's timings and its effect on the fits: README.md, "Measured".
    optimizer->SetDirectSolverLimit(3000);
    optimizer->SetCostFunction(
      [this](const VectorType & x, VectorType & r, SparseMatrixType * J) { return Cost.Evaluate(x, r, J); });
    optimizer->SetIterationCallback([&](const SparseLevenbergMarquardtOptimizer::IterationReport & report) {
      m_Filter.UpdateProgress((1.0f + level + static_cast<float>(report.Iteration) / iterationsPerLevel) / levelsTotal);
      auto refreshClock = Clock::now();
      Pairs.Refresh(&Cost.LastEvaluation);
      Times.Charge("refresh pairs", refreshClock);
      return SparseLevenbergMarquardtOptimizer::CallbackAction::ProblemChanged;
    });
    VectorType x = Cost.GetLevelValues();
    auto       clock = Clock::now();
    optimizer->Optimize(x);
    Times.Charge("levels: optimizer (all)", clock);
    // The optimizer's last evaluation may have been a rejected trial: restore the accepted values.
    Cost.SetLevelValues(x);
    m_Iterations += optimizer->GetNumberOfIterations();
    Pairs.Refresh();
    if (m_Trace)
      std::cerr << "level " << level << ": " << Cost.NumberOfUnknowns << " unknowns, "
                << optimizer->GetNumberOfIterations() << " its, stop: "
                << SparseLevenbergMarquardtOptimizer::StopConditionToString(optimizer->GetStopCondition()) << ", tau "
                << Pairs.VertexThreshold << "/" << Pairs.SampleThreshold << "; ";
    this->Lap("level");
  }

  /** Per vertex the distance to the subject surface and whether it has a real counterpart (its pair takes part), and
   * the template→subject figures over the valid vertices. */
  void
  SetDistanceArraysAndTemplateToSubjectFigures(const PointArrayType & Y, TriangleMesh & output,
                                               RegistrationSummary & summary) const
  {
    std::vector<ResultType> res;
    // With the normal rule the distance is to the counterpart the fit used (the closest compatible point); a vertex
    // with no compatible triangle at all keeps its plain distance.
    Search.QuerySubject(Y, nullptr, res, std::numeric_limits<double>::infinity());
    if (Search.NormalRule)
    {
      for (Eigen::Index i = 0; i < Y.rows(); ++i)
      {
        if (!res[static_cast<size_t>(i)].Found())
        {
          Search.SubjectLocator->FindClosestPoint(Y.data() + 3 * i, res[static_cast<size_t>(i)]);
        }
      }
    }
    TriangleMesh::DataArrayType distance(Y.rows(), 1), valid(Y.rows(), 1);
    std::vector<double>         forward;
    for (Eigen::Index i = 0; i < Y.rows(); ++i)
    {
      distance(i, 0) = std::sqrt(res[static_cast<size_t>(i)].SquaredDistance);
      const bool ok = Pairs.VertexUsed[static_cast<size_t>(i)] != 0;
      valid(i, 0) = ok ? 1.0 : 0.0;
      if (ok)
      {
        forward.push_back(distance(i, 0));
      }
    }
    output.SetPointData("Distance", std::move(distance));
    output.SetPointData("Valid", std::move(valid), true);
    DistanceFigures(forward,
                    summary.TemplateToSubjectMean,
                    summary.TemplateToSubjectP95,
                    summary.TemplateToSubjectP99,
                    summary.TemplateToSubjectMax);
    summary.ValidVertices = static_cast<std::int64_t>(forward.size());
  }

  /** Distances from the subject's points to the deformed template Y, leaving out what the fit leaves out. */
  void
  SubjectToTemplateFigures(const PointArrayType & Y, RegistrationSummary & summary)
  {
    const auto &            sp = Problem.Subject.GetPoints();
    auto                    locator = Search.UpdateTemplateLocator(Y);
    std::vector<ResultType> res;
    locator->FindClosestPoints(sp, res);
    if (Search.NormalRule)
    {
      // A subject point near the template only on its back side (the inner table under an outer-surface template) is
      // a surface the template does not model: left out, as in the fit. A point far from the template in every
      // orientation is a part it does not cover yet and still counts, at its distance to the closest compatible
      // point. Whether a point lies beyond the template's open border is decided by the plain closest point, as
      // without the rule: the back of the head has compatible points far away on a face template, and they swamped
      // the figures.
      const double reach = Pairs.SampleRejectionDistance;
      cf::ParallelForChunks(sp.rows(), PointsPerTask, Problem.Threads, [&](Eigen::Index b, Eigen::Index e) {
        for (Eigen::Index j = b; j < e; ++j)
        {
          auto & q = res[static_cast<size_t>(j)];
          if (q.OnBoundary)
          {
            continue;
          }
          const bool   near = q.SquaredDistance <= reach * reach;
          const double x[3] = { sp(j, 0), sp(j, 1), sp(j, 2) };
          const double n[3] = { Search.SubjectVertexNormals(j, 0),
                                Search.SubjectVertexNormals(j, 1),
                                Search.SubjectVertexNormals(j, 2) };
          locator->FindClosestCompatiblePoint(
            x, n, Search.MaximumAngle, q, near ? reach : std::numeric_limits<double>::infinity());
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
    Search.RejectOccludedSamples(Y, sp, res, counted);
    std::vector<double> backward;
    for (size_t j = 0; j < res.size(); ++j)
    {
      if (counted[j])
      {
        backward.push_back(std::sqrt(res[j].SquaredDistance));
      }
    }
    DistanceFigures(backward,
                    summary.SubjectToTemplateMean,
                    summary.SubjectToTemplateP95,
                    summary.SubjectToTemplateP99,
                    summary.SubjectToTemplateMax);
    summary.SubjectPointsUsed = static_cast<std::int64_t>(backward.size());
  }

  /** RMS distance of the paired landmarks after the fit. */
  void
  LandmarkFigures(RegistrationSummary & summary) const
  {
    const auto & from = Problem.TemplateLandmarks;
    if (from.empty())
    {
      return;
    }
    double sum = 0;
    for (size_t k = 0; k < from.size(); ++k)
    {
      const auto y = Problem.Transform->TransformPoint(ToPoint(from[k].data()));
      sum += (Eigen::Vector3d(y[0], y[1], y[2]) - Problem.SubjectLandmarks[k]).squaredNorm();
    }
    summary.LandmarkRMS = std::sqrt(sum / static_cast<double>(from.size()));
    summary.MatchedLandmarks = static_cast<unsigned int>(from.size());
  }

  MeshToMeshRegistrationFilter & m_Filter; // for progress
  const Clock::time_point        m_Begin;
  const bool                     m_Trace; // DebugOn(): per-level timings on stderr
  unsigned int                   m_Iterations{ 0 };
};

namespace
{
/** The inputs and the settings that make no fit; throws naming the input. */
void
CheckRegistrationInputs(const MeshToMeshRegistrationFilter & filter, const TriangleMesh * moving,
                        const TriangleMesh * fixed)
{
  if (moving == nullptr)
  {
    cfThrowMacro(filter.GetMovingMeshName() << ": not set");
  }
  if (fixed == nullptr)
  {
    cfThrowMacro(filter.GetFixedMeshName() << ": not set");
  }
  moving->Validate(filter.GetMovingMeshName());
  fixed->Validate(filter.GetFixedMeshName());
  if (filter.GetNumberOfLevels() > MeshToMeshRegistrationFilter::TransformType::MaximumNumberOfLevels)
  {
    cfThrowMacro("registration: NumberOfLevels " << filter.GetNumberOfLevels() << " exceeds "
                                                 << MeshToMeshRegistrationFilter::TransformType::MaximumNumberOfLevels);
  }
  if (!(filter.GetSymmetricWeight() >= 0) || !(filter.GetLandmarkWeight() >= 0) ||
      !(filter.GetRegularizationWeight() >= 0) || !(filter.GetRejectionFactor() > 0) ||
      !(filter.GetMinimumRejectionDistance() > 0))
  {
    cfThrowMacro("registration: weights must be non-negative and rejection thresholds positive");
  }
  if (!(filter.GetMaximumNormalAngle() > 0))
  {
    cfThrowMacro("registration: MaximumNormalAngle must be positive (degrees; 180 turns the normal rule off)");
  }
}
} // namespace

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
  const auto * moving = this->GetInput();
  const auto * fixed = this->GetFixedMesh();
  CheckRegistrationInputs(*this, moving, fixed);
  // A new transform per run: a caller holding the previous one keeps it unchanged.
  auto           transform = TransformType::New();
  Implementation fit(*this, *moving, *fixed, transform);
  m_UnpairedLandmarkLabels = fit.Problem.PairLandmarks();
  fit.Search.PrepareSubject(fit.Times);
  fit.PlaceOctree();
  this->UpdateProgress(0.0f);
  fit.StartFromASimilarity();
  if (!fit.Start.Warning.empty())
  {
    itkWarningMacro(<< fit.Start.Warning);
  }
  this->UpdateProgress(1.0f / static_cast<float>(m_NumberOfLevels + 1));
  fit.FitLevels();
  m_Summary = fit.Summarize(*this->GetOutput());
  m_Transform = transform;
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
