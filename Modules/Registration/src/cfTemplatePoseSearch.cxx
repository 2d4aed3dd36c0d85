#include "cfTemplatePoseSearch.h"

#include "cfMacro.h"
#include "cfMeshMeasures.h"

#include "itkMultiThreaderBase.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <limits>

namespace cf
{
namespace
{
using PointArrayType = TriangleMesh::PointArrayType;
using Locator = TriangleMeshPointLocator;

constexpr double Pi = 3.14159265358979323846;
/** Normals of a voting pair must agree within this angle. */
const double VoteCosine = std::cos(45.0 * Pi / 180.0);
/** Compatible closest points of the refinement and the score. */
constexpr double RefinementAngle = 60.0 * Pi / 180.0;
constexpr size_t MaximumVotingTemplateSamples = 120;
constexpr size_t MaximumVotingSubjectSamples = 2000;
/** Every candidate is refined coarsely (few samples, few iterations), the best few again finely. */
constexpr size_t   CoarseCheckSamples = 100, FineCheckSamples = 600;
constexpr unsigned CoarseIterations = 6, FineIterations = 10;
constexpr size_t   FineCandidates = 3;
constexpr size_t   PeaksPerRotation = 3;

struct Samples
{
  std::vector<Eigen::Vector3d> Points, Normals;
};

/** One sample per occupied cell and dominant normal direction (the mean of the vertices there): an even spread over
 * the surface whatever its mesh density, with both sides of a thin wall kept. */
Samples
GridSamples(const PointArrayType & points, const PointArrayType & normals, double cell)
{
  Eigen::Vector3d lo = points.colwise().minCoeff().transpose();
  struct Entry
  {
    std::uint64_t Key;
    Eigen::Index  Vertex;
  };
  std::vector<Entry> entries;
  entries.reserve(static_cast<size_t>(points.rows()));
  for (Eigen::Index i = 0; i < points.rows(); ++i)
  {
    const Eigen::Vector3d n = normals.row(i).transpose();
    if (n.squaredNorm() < 0.25)
    {
      continue;
    }
    Eigen::Index axis;
    n.cwiseAbs().maxCoeff(&axis);
    const std::uint64_t bin = static_cast<std::uint64_t>(2 * axis + (n[axis] < 0 ? 1 : 0));
    std::uint64_t       key = bin;
    for (int a = 0; a < 3; ++a)
    {
      key = key * (1u << 20) + static_cast<std::uint64_t>(std::floor((points(i, a) - lo[a]) / cell));
    }
    entries.push_back({ key, i });
  }
  std::stable_sort(entries.begin(), entries.end(), [](const Entry & a, const Entry & b) { return a.Key < b.Key; });
  Samples s;
  for (size_t b = 0; b < entries.size();)
  {
    size_t          e = b;
    Eigen::Vector3d p = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero();
    for (; e < entries.size() && entries[e].Key == entries[b].Key; ++e)
    {
      p += points.row(entries[e].Vertex).transpose();
      n += normals.row(entries[e].Vertex).transpose();
    }
    if (n.norm() > 0)
    {
      s.Points.push_back(p / static_cast<double>(e - b));
      s.Normals.push_back(n.normalized());
    }
    b = e;
  }
  return s;
}

Samples
Strided(const Samples & s, size_t count)
{
  if (s.Points.size() <= count)
  {
    return s;
  }
  Samples out;
  for (size_t k = 0; k < count; ++k)
  {
    const size_t i = k * s.Points.size() / count;
    out.Points.push_back(s.Points[i]);
    out.Normals.push_back(s.Normals[i]);
  }
  return out;
}

/** Rotations spread evenly over SO(3) (super-Fibonacci spirals, Alexa 2022) and the 24 that permute the axes. */
std::vector<Eigen::Matrix3d>
RotationSet(unsigned int n)
{
  std::vector<Eigen::Matrix3d> rotations;
  // The 24 proper signed permutations first: the identity is the first, so that ties keep the given pose.
  const int perms[6][3] = { { 0, 1, 2 }, { 1, 2, 0 }, { 2, 0, 1 }, { 0, 2, 1 }, { 2, 1, 0 }, { 1, 0, 2 } };
  for (const auto & p : perms)
  {
    for (int signs = 0; signs < 8; ++signs)
    {
      Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
      for (int r = 0; r < 3; ++r)
      {
        R(r, p[r]) = (signs >> r) & 1 ? -1.0 : 1.0;
      }
      if (R.determinant() > 0)
      {
        rotations.push_back(R);
      }
    }
  }
  const double phi = std::sqrt(2.0), psi = 1.533751168755204288118041;
  for (unsigned int i = 0; i < n; ++i)
  {
    const double             s = i + 0.5, r = std::sqrt(s / n), R = std::sqrt(1.0 - s / n);
    const double             alpha = 2 * Pi * s / phi, beta = 2 * Pi * s / psi;
    const Eigen::Quaterniond q(R * std::cos(beta), r * std::sin(alpha), r * std::cos(alpha), R * std::sin(beta));
    rotations.push_back(q.normalized().toRotationMatrix());
  }
  return rotations;
}

double
RotationAngle(const Eigen::Matrix3d & R)
{
  return std::acos(std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0));
}

/** Subject samples grouped by normal direction (bins around a Fibonacci sphere), so that a template normal visits only
 * the bins that can agree with it. */
struct NormalBins
{
  std::vector<Eigen::Vector3d>     Centres;
  std::vector<double>              Radius; // largest angle of a member to its centre
  std::vector<std::vector<size_t>> Members;

  NormalBins(const Samples & s, unsigned int count)
  {
    for (unsigned int k = 0; k < count; ++k)
    {
      const double z = 1.0 - (2.0 * k + 1.0) / count, r = std::sqrt(1.0 - z * z);
      const double a = k * Pi * (3.0 - std::sqrt(5.0));
      Centres.emplace_back(r * std::cos(a), r * std::sin(a), z);
    }
    Radius.assign(count, 0.0);
    Members.resize(count);
    for (size_t j = 0; j < s.Normals.size(); ++j)
    {
      size_t best = 0;
      double bestDot = -2;
      for (size_t b = 0; b < Centres.size(); ++b)
      {
        const double d = Centres[b].dot(s.Normals[j]);
        if (d > bestDot)
        {
          bestDot = d;
          best = b;
        }
      }
      Members[best].push_back(j);
      Radius[best] = std::max(Radius[best], std::acos(std::clamp(bestDot, -1.0, 1.0)));
    }
  }
};

/** Subject samples by grid cell (a dense grid over their bounding box, cells listed in one array), to ask whether a
 * point has a compatible sample near it: asked for every template sample of every vote peak. */
class SampleGrid
{
public:
  SampleGrid(const Samples & s, double cell)
    : m_Samples(s)
    , m_Cell(cell)
  {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const auto & p : s.Points)
    {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    m_Lo = lo;
    for (int a = 0; a < 3; ++a)
    {
      m_Size[a] = static_cast<std::int64_t>(std::floor((hi[a] - lo[a]) / cell)) + 1;
    }
    std::vector<std::int64_t> cellOf(s.Points.size());
    m_Start.assign(static_cast<size_t>(m_Size[0] * m_Size[1] * m_Size[2] + 1), 0);
    for (size_t j = 0; j < s.Points.size(); ++j)
    {
      cellOf[j] = this->Cell(s.Points[j]);
      ++m_Start[static_cast<size_t>(cellOf[j]) + 1];
    }
    std::partial_sum(m_Start.begin(), m_Start.end(), m_Start.begin());
    m_Ids.resize(s.Points.size());
    std::vector<std::int64_t> next(m_Start.begin(), m_Start.end() - 1);
    for (size_t j = 0; j < s.Points.size(); ++j)
    {
      m_Ids[static_cast<size_t>(next[static_cast<size_t>(cellOf[j])]++)] = j;
    }
  }

  /** Whether a sample lies within `radius` (about a cell) of p with a normal within 45° of n. */
  bool
  HasMatch(const Eigen::Vector3d & p, const Eigen::Vector3d & n, double radius) const
  {
    const double r2 = radius * radius;
    std::int64_t c[3];
    for (int a = 0; a < 3; ++a)
    {
      c[a] = static_cast<std::int64_t>(std::floor((p[a] - m_Lo[a]) / m_Cell));
      if (c[a] < -1 || c[a] > m_Size[a])
        return false;
    }
    for (std::int64_t k = std::max<std::int64_t>(0, c[2] - 1); k <= std::min(m_Size[2] - 1, c[2] + 1); ++k)
      for (std::int64_t j = std::max<std::int64_t>(0, c[1] - 1); j <= std::min(m_Size[1] - 1, c[1] + 1); ++j)
        for (std::int64_t i = std::max<std::int64_t>(0, c[0] - 1); i <= std::min(m_Size[0] - 1, c[0] + 1); ++i)
        {
          const auto cell = static_cast<size_t>(i + m_Size[0] * (j + m_Size[1] * k));
          for (auto q = m_Start[cell]; q < m_Start[cell + 1]; ++q)
          {
            const size_t id = m_Ids[static_cast<size_t>(q)];
            if ((m_Samples.Points[id] - p).squaredNorm() <= r2 && m_Samples.Normals[id].dot(n) >= VoteCosine)
              return true;
          }
        }
    return false;
  }

private:
  std::int64_t
  Cell(const Eigen::Vector3d & p) const
  {
    std::int64_t c[3];
    for (int a = 0; a < 3; ++a)
    {
      c[a] =
        std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor((p[a] - m_Lo[a]) / m_Cell)), 0, m_Size[a] - 1);
    }
    return c[0] + m_Size[0] * (c[1] + m_Size[1] * c[2]);
  }

  const Samples &           m_Samples;
  double                    m_Cell;
  Eigen::Vector3d           m_Lo;
  std::int64_t              m_Size[3]{ 1, 1, 1 };
  std::vector<std::int64_t> m_Start; // cell c's samples are m_Ids[m_Start[c] .. m_Start[c + 1])
  std::vector<size_t>       m_Ids;
};

struct Peak
{
  double          Votes{ 0 };                             // template samples with a compatible subject sample near them
  Eigen::Vector3d Translation{ Eigen::Vector3d::Zero() }; // where the template's centre goes
};

/** The translation accumulator of one rotation (one per work unit, reused). */
class Accumulator
{
public:
  Accumulator(const Eigen::Vector3d & lo, const Eigen::Vector3d & hi, double cell)
    : m_Lo(lo)
    , m_Cell(cell)
  {
    for (int a = 0; a < 3; ++a)
    {
      m_Size[a] = static_cast<std::int64_t>(std::ceil((hi[a] - lo[a]) / cell)) + 1;
    }
    m_Counts.assign(static_cast<size_t>(m_Size[0] * m_Size[1] * m_Size[2]), 0);
  }

  void
  Vote(const Eigen::Vector3d & t)
  {
    std::int64_t idx[3];
    for (int a = 0; a < 3; ++a)
    {
      idx[a] = static_cast<std::int64_t>(std::floor((t[a] - m_Lo[a]) / m_Cell));
      if (idx[a] < 0 || idx[a] >= m_Size[a])
      {
        return;
      }
    }
    const auto k = static_cast<size_t>(idx[0] + m_Size[0] * (idx[1] + m_Size[1] * idx[2]));
    if (m_Counts[k]++ == 0)
    {
      m_Touched.push_back(k);
    }
  }

  /** The translations of the largest cells (each refined to the vote-weighted centre of its 3 × 3 × 3
   * neighbourhood), then clears the touched cells. */
  std::vector<Eigen::Vector3d>
  TakePeaks(size_t count)
  {
    std::vector<size_t> top(m_Touched.begin(), m_Touched.end());
    const size_t        n = std::min(count, top.size());
    std::partial_sort(top.begin(), top.begin() + static_cast<std::ptrdiff_t>(n), top.end(), [this](size_t a, size_t b) {
      return m_Counts[a] > m_Counts[b] || (m_Counts[a] == m_Counts[b] && a < b);
    });
    std::vector<Eigen::Vector3d> peaks;
    for (size_t q = 0; q < n; ++q)
    {
      const std::int64_t k = static_cast<std::int64_t>(top[q]);
      const std::int64_t i = k % m_Size[0], j = (k / m_Size[0]) % m_Size[1], l = k / (m_Size[0] * m_Size[1]);
      double             sum = 0;
      Eigen::Vector3d    centre = Eigen::Vector3d::Zero();
      for (std::int64_t dl = -1; dl <= 1; ++dl)
        for (std::int64_t dj = -1; dj <= 1; ++dj)
          for (std::int64_t di = -1; di <= 1; ++di)
          {
            const std::int64_t a = i + di, b = j + dj, c = l + dl;
            if (a < 0 || b < 0 || c < 0 || a >= m_Size[0] || b >= m_Size[1] || c >= m_Size[2])
              continue;
            const double v = m_Counts[static_cast<size_t>(a + m_Size[0] * (b + m_Size[1] * c))];
            sum += v;
            centre += v * Eigen::Vector3d(a + 0.5, b + 0.5, c + 0.5);
          }
      peaks.push_back(m_Lo + m_Cell * centre / sum);
    }
    for (const auto k : m_Touched)
    {
      m_Counts[k] = 0;
    }
    m_Touched.clear();
    return peaks;
  }

private:
  Eigen::Vector3d            m_Lo;
  double                     m_Cell;
  std::int64_t               m_Size[3]{ 0, 0, 0 };
  std::vector<std::uint32_t> m_Counts;
  std::vector<size_t>        m_Touched;
};

/** The surface samples a search works on. */
struct SearchSamples
{
  Samples Voters;                 // template samples, about the centre of the template's box
  Samples Subject;                // subject samples, at most MaximumVotingSubjectSamples
  Samples CoarseCheck, FineCheck; // template samples that judge a pose, in the coarse and the fine refinement
  double  VoterRadius{ 0 };       // the farthest voter from the centre
};

SearchSamples
SampleSurfaces(const TriangleMesh & templateMesh, const TriangleMesh & subject, double cell,
               const Eigen::Vector3d & centre, const std::string & subjectName)
{
  const auto &  X = templateMesh.GetPoints();
  const auto    templateNormals = ComputeVertexNormals(templateMesh);
  const auto    subjectNormals = ComputeVertexNormals(subject);
  SearchSamples s;
  s.Voters = Strided(GridSamples(X, templateNormals, cell), MaximumVotingTemplateSamples);
  for (double c = cell;; c *= 1.25)
  {
    s.Subject = GridSamples(subject.GetPoints(), subjectNormals, c);
    if (s.Subject.Points.size() <= MaximumVotingSubjectSamples)
      break;
  }
  const Samples fine = GridSamples(X, templateNormals, 0.5 * cell);
  s.CoarseCheck = Strided(fine, CoarseCheckSamples);
  s.FineCheck = Strided(fine, FineCheckSamples);
  if (s.Voters.Points.size() < 4 || s.Subject.Points.size() < 4)
  {
    cfThrowMacro(subjectName << ": too few surface samples for the pose search");
  }
  for (auto & p : s.Voters.Points)
  {
    p -= centre;
  }
  for (const auto & p : s.Voters.Points)
  {
    s.VoterRadius = std::max(s.VoterRadius, p.norm());
  }
  return s;
}

/** Every pair of a voter turned by R and a subject sample whose normals agree votes for the translation that puts one
 * on the other. */
void
VoteForTranslations(Accumulator & acc, const Eigen::Matrix3d & R, const Samples & voters, const Samples & subject,
                    const NormalBins & bins)
{
  for (size_t i = 0; i < voters.Points.size(); ++i)
  {
    const Eigen::Vector3d q = R * voters.Points[i];
    const Eigen::Vector3d m = R * voters.Normals[i];
    for (size_t b = 0; b < bins.Centres.size(); ++b)
    {
      if (bins.Members[b].empty() || bins.Centres[b].dot(m) < std::cos(std::min(Pi, 0.25 * Pi + bins.Radius[b])))
        continue;
      for (const size_t j : bins.Members[b])
      {
        if (subject.Normals[j].dot(m) >= VoteCosine)
        {
          acc.Vote(subject.Points[j] - q);
        }
      }
    }
  }
}

/** The rotation's best peak: its worth is how many voters it puts near a compatible subject sample, each counted once
 * (unlike its votes, which a large flat surface such as a head-rest collects from every sample at its depth). */
Peak
BestPeak(const std::vector<Eigen::Vector3d> & translations, const Eigen::Matrix3d & R, const Samples & voters,
         const SampleGrid & grid, double cell)
{
  Peak best;
  for (const Eigen::Vector3d & T : translations)
  {
    double matched = 0;
    for (size_t i = 0; i < voters.Points.size(); ++i)
    {
      const Eigen::Vector3d q = R * voters.Points[i];
      matched += grid.HasMatch(q + T, R * voters.Normals[i], cell * (0.75 + 0.002 * q.norm()));
    }
    if (matched > best.Votes)
    {
      best.Votes = matched;
      best.Translation = T;
    }
  }
  return best;
}

/** Steps 1 and 2, rotation by rotation (each on its own, so the result does not depend on the threads): the votes,
 * and the translation of the best of the largest accumulator cells. */
std::vector<Peak>
VoteForEachRotation(const std::vector<Eigen::Matrix3d> & rotations, const SearchSamples & samples,
                    const PointArrayType & subjectPoints, double cell, unsigned int threads)
{
  const NormalBins      bins(samples.Subject, 48);
  const SampleGrid      grid(samples.Subject, cell);
  const Eigen::Vector3d slo = subjectPoints.colwise().minCoeff().transpose();
  const Eigen::Vector3d shi = subjectPoints.colwise().maxCoeff().transpose();
  const Eigen::Vector3d margin = Eigen::Vector3d::Constant(samples.VoterRadius + 2 * cell);
  std::vector<Peak>     peaks(rotations.size());
  auto                  threader = itk::MultiThreaderBase::New();
  if (threads > 0)
  {
    threader->SetMaximumNumberOfThreads(threads);
    threader->SetNumberOfWorkUnits(threads);
  }
  const unsigned int units = std::max(1u, threader->GetNumberOfWorkUnits());
  threader->ParallelizeArray(
    0,
    units,
    [&](itk::SizeValueType unit) {
      Accumulator acc(slo - margin, shi + margin, cell);
      for (size_t r = unit; r < rotations.size(); r += units)
      {
        VoteForTranslations(acc, rotations[r], samples.Voters, samples.Subject, bins);
        peaks[r] = BestPeak(acc.TakePeaks(PeaksPerRotation), rotations[r], samples.Voters, grid, cell);
      }
    },
    nullptr);
  return peaks;
}

/** The `count` best rotations by their peak's worth, leaving out any within 25° and 3 cells of one already chosen. */
std::vector<size_t>
DistinctBestPeaks(const std::vector<Eigen::Matrix3d> & rotations, const std::vector<Peak> & peaks, size_t count,
                  double cell)
{
  std::vector<size_t> order(rotations.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return peaks[a].Votes > peaks[b].Votes; });
  std::vector<size_t> chosen;
  for (const size_t r : order)
  {
    if (chosen.size() >= count || peaks[r].Votes <= 0)
      break;
    const bool near = std::any_of(chosen.begin(), chosen.end(), [&](size_t c) {
      return RotationAngle(rotations[c].transpose() * rotations[r]) < 25.0 * Pi / 180.0 &&
             (peaks[c].Translation - peaks[r].Translation).norm() < 3 * cell;
    });
    if (!near)
      chosen.push_back(r);
  }
  return chosen;
}

/** The check samples under a pose (x ↦ A·x + t) and their closest compatible subject points. */
class PosedSamples
{
public:
  explicit PosedSamples(const Samples & check)
    : Points(static_cast<Eigen::Index>(check.Points.size()), 3)
    , Normals(Points.rows(), 3)
    , m_Check(check)
    , m_Angles(check.Points.size(), RefinementAngle)
  {}

  void
  Query(const Locator & subject, const Eigen::Matrix3d & A, const Eigen::Vector3d & t, double maximumDistance)
  {
    const Eigen::Matrix3d R = A / std::cbrt(A.determinant());
    for (Eigen::Index i = 0; i < Points.rows(); ++i)
    {
      Points.row(i) = (A * m_Check.Points[static_cast<size_t>(i)] + t).transpose();
      Normals.row(i) = (R * m_Check.Normals[static_cast<size_t>(i)]).transpose();
    }
    subject.FindClosestCompatiblePoints(Points, Normals, m_Angles, Closest, maximumDistance);
  }

  PointArrayType               Points, Normals;
  std::vector<Locator::Result> Closest;

private:
  const Samples &     m_Check;
  std::vector<double> m_Angles;
};

/** One point-to-plane similarity step on the found pairs (a small similarity about their centroid): it slides along
 * smooth surfaces in a few iterations where point-to-point ICP needs dozens. False, and A and t unchanged, when fewer
 * than 10 pairs were found or the system is singular. */
bool
PointToPlaneStep(const Locator & subject, const PosedSamples & posed, bool estimateScale, Eigen::Matrix3d & A,
                 Eigen::Vector3d & t)
{
  const PointArrayType & Y = posed.Points;
  const auto &           res = posed.Closest;
  const Eigen::Index     m = Y.rows();
  Eigen::Vector3d        centroid = Eigen::Vector3d::Zero();
  Eigen::Index           k = 0;
  for (Eigen::Index i = 0; i < m; ++i)
  {
    if (res[static_cast<size_t>(i)].Found())
    {
      centroid += Y.row(i).transpose();
      ++k;
    }
  }
  if (k < 10)
  {
    return false;
  }
  centroid /= static_cast<double>(k);
  const int                   dof = estimateScale ? 7 : 6;
  Eigen::Matrix<double, 7, 7> H = Eigen::Matrix<double, 7, 7>::Zero();
  Eigen::Matrix<double, 7, 1> g = Eigen::Matrix<double, 7, 1>::Zero();
  for (Eigen::Index i = 0; i < m; ++i)
  {
    const auto & r = res[static_cast<size_t>(i)];
    if (!r.Found())
      continue;
    double n[3];
    subject.GetTriangleNormal(r.Triangle, n);
    const Eigen::Vector3d       nv(n[0], n[1], n[2]);
    const Eigen::Vector3d       y = Y.row(i).transpose(), d = y - centroid;
    Eigen::Matrix<double, 7, 1> J;
    J << d.cross(nv), nv, d.dot(nv);
    const double residual = (Eigen::Vector3d(r.Point[0], r.Point[1], r.Point[2]) - y).dot(nv);
    H += J * J.transpose();
    g += J * residual;
  }
  const Eigen::MatrixXd Hs = H.topLeftCorner(dof, dof) + 1e-9 * H.trace() * Eigen::MatrixXd::Identity(dof, dof);
  const Eigen::VectorXd x = Hs.ldlt().solve(g.head(dof));
  if (!x.allFinite())
  {
    return false;
  }
  const Eigen::Vector3d omega = x.head<3>();
  const double          sigma = estimateScale ? x[6] : 0.0;
  const Eigen::Matrix3d dR = omega.norm() > 0 ? Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix()
                                              : Eigen::Matrix3d::Identity();
  Eigen::Matrix3d       nextA = (1.0 + sigma) * dR * A;
  const double          scale = std::cbrt(nextA.determinant());
  if (scale < 0.6 || scale > 1.6)
  {
    nextA /= (1.0 + sigma);
  }
  const double applied = std::cbrt(nextA.determinant() / A.determinant());
  t = applied * dR * (t - centroid) + centroid + Eigen::Vector3d(x.segment<3>(3));
  A = nextA;
  return true;
}

/** The pose with its score: the fraction of check samples with a compatible subject point within the inlier distance.
 * Samples outside the field of view are not judged: the scan did not see there (a vault above a CT's field of view).
 * At least half the samples are, so that a pose cannot win by leaving the subject. */
TemplatePose
ScorePose(const FieldOfView & field, const PosedSamples & posed, const Eigen::Matrix3d & A, const Eigen::Vector3d & t,
          double inlierDistance)
{
  const Eigen::Index m = posed.Points.rows();
  TemplatePose       pose;
  pose.Matrix = A;
  pose.Offset = t;
  pose.InlierDistance = inlierDistance;
  double       sum = 0;
  std::int64_t inliers = 0, seen = 0;
  for (Eigen::Index i = 0; i < m; ++i)
  {
    const auto & r = posed.Closest[static_cast<size_t>(i)];
    seen += field.Contains(posed.Points.row(i).transpose(), inlierDistance);
    if (r.Found())
    {
      sum += std::sqrt(r.SquaredDistance);
      ++inliers;
    }
  }
  const double judged = std::max(static_cast<double>(seen), 0.5 * static_cast<double>(m));
  pose.Score = m > 0 ? std::min(1.0, static_cast<double>(inliers) / judged) : 0.0;
  pose.InlierMean = inliers > 0 ? sum / static_cast<double>(inliers) : 0.0;
  pose.RotationAngle = RotationAngle(A / std::cbrt(A.determinant())) * 180.0 / Pi;
  return pose;
}

/** Trimmed similarity ICP from a pose, the threshold shrinking from startDistance to inlierDistance, then its score. */
TemplatePose
Refine(const Locator & subject, const FieldOfView & field, const Samples & check, Eigen::Matrix3d A, Eigen::Vector3d t,
       unsigned iterations, double startDistance, double inlierDistance, bool estimateScale)
{
  PosedSamples posed(check);
  const double decay = iterations > 1 ? std::pow(inlierDistance / startDistance, 1.0 / (iterations - 1)) : 1.0;
  for (unsigned it = 0; it < iterations; ++it)
  {
    posed.Query(subject, A, t, std::max(inlierDistance, startDistance * std::pow(decay, it)));
    if (!PointToPlaneStep(subject, posed, estimateScale, A, t))
    {
      break;
    }
  }
  posed.Query(subject, A, t, inlierDistance);
  return ScorePose(field, posed, A, t, inlierDistance);
}

/** Step 3: the pose as given and each chosen peak refined coarsely, the best few again finely (from where the coarse
 * pass left them); best first. */
std::vector<TemplatePose>
RefineCandidates(const Locator & subject, const FieldOfView & field, const SearchSamples & samples,
                 const std::vector<Eigen::Matrix3d> & rotations, const std::vector<Peak> & peaks,
                 const std::vector<size_t> & chosen, const Eigen::Vector3d & centre, double cell, double inlierDistance,
                 bool estimateScale)
{
  auto better = [](const TemplatePose & a, const TemplatePose & b) {
    return a.Score > b.Score || (a.Score == b.Score && a.InlierMean < b.InlierMean);
  };
  const double              start = 2.5 * cell;
  std::vector<TemplatePose> candidates;
  candidates.push_back(Refine(subject,
                              field,
                              samples.CoarseCheck,
                              Eigen::Matrix3d::Identity(),
                              Eigen::Vector3d::Zero(),
                              CoarseIterations,
                              start,
                              inlierDistance,
                              estimateScale));
  for (const size_t r : chosen)
  {
    const Eigen::Matrix3d & R = rotations[r];
    candidates.push_back(Refine(subject,
                                field,
                                samples.CoarseCheck,
                                R,
                                peaks[r].Translation - R * centre,
                                CoarseIterations,
                                start,
                                inlierDistance,
                                estimateScale));
  }
  std::stable_sort(candidates.begin(), candidates.end(), better);
  const size_t fine = std::min(FineCandidates, candidates.size());
  for (size_t c = 0; c < fine; ++c)
  {
    candidates[c] = Refine(subject,
                           field,
                           samples.FineCheck,
                           candidates[c].Matrix,
                           candidates[c].Offset,
                           FineIterations,
                           4 * inlierDistance,
                           inlierDistance,
                           estimateScale);
  }
  std::stable_sort(candidates.begin(), candidates.begin() + static_cast<std::ptrdiff_t>(fine), better);
  return candidates;
}
} // namespace

void
TemplatePoseSearch::Compute()
{
  if (m_Template.IsNull() || m_Template->GetNumberOfTriangles() == 0)
  {
    cfThrowMacro("pose search: no template mesh");
  }
  if (m_Subject.IsNull() || m_Subject->GetNumberOfTriangles() == 0)
  {
    cfThrowMacro(m_SubjectName << ": no triangles for the pose search");
  }
  const auto &          X = m_Template->GetPoints();
  const Eigen::Vector3d tlo = X.colwise().minCoeff().transpose(), thi = X.colwise().maxCoeff().transpose();
  const double          diagonal = (thi - tlo).norm();
  const Eigen::Vector3d centre = 0.5 * (tlo + thi);
  const double          cell = m_CellSize > 0 ? m_CellSize : 0.04 * diagonal;
  const double          inlierDistance = std::max(2.0, 0.01 * diagonal);

  Locator::ConstPointer subject = m_SubjectLocator;
  if (subject.IsNull())
  {
    auto l = Locator::New();
    l->SetNumberOfThreads(m_NumberOfThreads);
    l->Build(*m_Subject);
    subject = l;
  }
  const SearchSamples samples = SampleSurfaces(*m_Template, *m_Subject, cell, centre, m_SubjectName);
  const FieldOfView   field = m_HasFieldOfView ? m_FieldOfView : FieldOfView::OfPoints(m_Subject->GetPoints());

  const auto rotations = RotationSet(m_NumberOfRotations);
  const auto peaks = VoteForEachRotation(rotations, samples, m_Subject->GetPoints(), cell, m_NumberOfThreads);
  const auto chosen = DistinctBestPeaks(rotations, peaks, m_NumberOfCandidates, cell);
  if (chosen.empty())
  {
    cfThrowMacro(m_SubjectName << ": no orientation of the template overlaps the subject (pose search)");
  }
  m_Candidates =
    RefineCandidates(*subject, field, samples, rotations, peaks, chosen, centre, cell, inlierDistance, m_EstimateScale);
  m_Pose = m_Candidates.front();
}

void
TemplatePoseSearch::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "NumberOfRotations: " << m_NumberOfRotations << '\n';
  os << indent << "NumberOfCandidates: " << m_NumberOfCandidates << '\n';
  os << indent << "CellSize: " << m_CellSize << '\n';
  os << indent << "FieldOfView: " << (m_HasFieldOfView ? "set" : "the subject's bounding box") << '\n';
  os << indent << "EstimateScale: " << m_EstimateScale << '\n';
  os << indent << "NumberOfThreads: " << m_NumberOfThreads << '\n';
}
} // namespace cf
