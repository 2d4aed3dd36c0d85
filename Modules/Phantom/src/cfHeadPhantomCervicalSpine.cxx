#include "cfHeadPhantomCervicalSpine.h"

#include "cfPhantomMath.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace cf
{
using namespace phantom;

namespace
{
constexpr double kPi = 3.14159265358979323846;
// The canal's centre lies this far behind the basion, the dens's axis 2 mm in front of it: the dens tip stands under
// the front edge of the foramen magnum, the cord behind it. (The phantom's nape is thin: further back, the atlas'
// posterior arch would come within 3 mm of the skin.)
constexpr double kCanalBehindBasion = 3.5;
// How far the atlas' facets press into the skull base (mm): enough for the bone iso-surface to join them at any
// spacing up to the ramp width, little enough that the facets stay inside the base plate.
constexpr double kFacetOverlap = 0.6;

/** An arc of an elliptical tube in the plane z = zc + slope * max(v, 0): centre line (a cos t, b sin t) for t in [t0,
 * t1] about (0, cy) in (x, y); in-plane radius r, the section stretched to r / zScale in z. The nearest point of the
 * centre line is approximated by the point at the same elliptic angle (exact for a circle; the arches are close to
 * one). */
double
ArcTube(const Eigen::Vector3d & p, double cy, double a, double b, double t0, double t1, double zc, double slope,
        double r, double zScale)
{
  const double u = p.x(), v = p.y() - cy;
  const double t = Clamp(std::atan2(v / b, u / a), t0, t1);
  const double du = u - a * std::cos(t), dv = v - b * std::sin(t);
  const double dz = (p.z() - zc - slope * std::max(b * std::sin(t), 0.0)) * zScale;
  return std::sqrt(du * du + dv * dv + dz * dz) - r;
}

/** Lowest bone (cranium) above z = -100 mm along the vertical line through (x, y); NaN when there is none below 0. */
double
LowestBone(const HeadAnatomy & anatomy, double x, double y)
{
  double z = -100.0;
  for (; z < 0.0; z += 0.25)
  {
    if (anatomy.Cranium(Eigen::Vector3d(x, y, z)) < 0.0)
    {
      break;
    }
  }
  if (z >= 0.0)
  {
    return std::numeric_limits<double>::quiet_NaN();
  }
  double lo = z - 0.25, hi = z;
  for (int it = 0; it < 12; ++it)
  {
    const double m = 0.5 * (lo + hi);
    (anatomy.Cranium(Eigen::Vector3d(x, y, m)) < 0.0 ? hi : lo) = m;
  }
  return hi;
}
} // namespace

HeadPhantomCervicalSpine::HeadPhantomCervicalSpine(const HeadAnatomy & anatomy)
{
  // The foramen magnum on the midline: the longest run of vertical lines with no bone between z = -70 and 0 mm.
  auto free = [&anatomy](double y) {
    for (double z = -70.0; z <= 0.0; z += 0.5)
    {
      if (anatomy.Cranium(Vec3(0.0, y, z)) < 0.0)
      {
        return false;
      }
    }
    return true;
  };
  double bestStart = 0.0, bestLength = -1.0, start = 0.0;
  bool   inRun = false;
  for (double y = -40.0; y <= 80.0; y += 0.5)
  {
    const bool f = free(y);
    if (f && !inRun)
    {
      start = y;
    }
    if (!f && inRun && y - start > bestLength)
    {
      bestLength = y - start;
      bestStart = start;
    }
    inRun = f;
  }
  const double basionY = bestStart - 0.25;
  m_Basion = Vec3(0.0, basionY, LowestBone(anatomy, 0.0, basionY - 0.5));
  m_CanalY = basionY + kCanalBehindBasion;

  // The facet plane: on the lowest bone under the flat faces of the lateral masses (75th percentile of its height,
  // so that a notch in the base cannot lift the whole facet), plus the overlap.
  std::vector<double> heights;
  for (int side = -1; side <= 1; side += 2)
  {
    for (double dx = -3.5; dx <= 3.5; dx += 1.0)
    {
      for (double dy = -6.0; dy <= 6.0; dy += 1.0)
      {
        const double z = LowestBone(anatomy, side * (kLateralMassX + dx), m_CanalY - 1.0 + dy);
        if (std::isfinite(z))
        {
          heights.push_back(z);
        }
      }
    }
  }
  std::sort(heights.begin(), heights.end());
  const double base = heights.empty() ? m_Basion.z() : heights[(3 * heights.size()) / 4];
  m_FacetHeight = base + kFacetOverlap;
  m_Bounds = { -44.0, m_CanalY - 21.0, m_FacetHeight - 65.0, 44.0, m_CanalY + 28.0, m_FacetHeight + 1.5 };
}

const HeadPhantomCervicalSpine &
HeadPhantomCervicalSpine::Instance()
{
  if (HeadAnatomy::Instance().GetKind() == HeadAnatomyKind::Real)
  {
    static const HeadPhantomCervicalSpine real(HeadAnatomy::Instance(HeadAnatomyKind::Real));
    return real;
  }
  static const HeadPhantomCervicalSpine schematic(HeadAnatomy::Instance(HeadAnatomyKind::Schematic));
  return schematic;
}

// Each vertebra in the frame of the facet plane: p = x - (0, canal centre, facet height); m mirrors to the left.
double
HeadPhantomCervicalSpine::Atlas(const Vec3 & p) const
{
  const Vec3 m(std::abs(p.x()), p.y(), p.z());
  // Lateral masses (flat upper facets on the plane), anterior and posterior arches, transverse processes.
  double d = RoundBox(m - Vec3(kLateralMassX, -1.0, -8.0), Vec3(6.0, 8.5, 8.0), 2.5);
  d = SMin(d, ArcTube(p, 1.0, 22.0, 16.5, -0.5 * kPi - 0.9, -0.5 * kPi + 0.9, -10.0, 0.0, 3.5, 0.7), 2.0);
  d = SMin(d, ArcTube(p, 1.0, 21.0, 14.5, 0.5 * kPi - 1.25, 0.5 * kPi + 1.25, -10.0, -0.85, 3.0, 1.0), 2.0);
  d = SMin(d, Capsule(m, Vec3(22.0, -1.0, -9.0), Vec3(38.0, 0.0, -10.0), 3.5), 2.0);
  return d;
}

double
HeadPhantomCervicalSpine::Axis(const Vec3 & p) const
{
  const Vec3 m(std::abs(p.x()), p.y(), p.z());
  // Dens rising into the atlas ring, body, superior facets, pedicles and laminae, spinous and transverse processes.
  double d = Capsule(p, Vec3(0.0, -5.5, -8.8), Vec3(0.0, -6.5, -25.0), 4.8);
  d = SMin(d, RoundBox(p - Vec3(0.0, -7.0, -30.5), Vec3(9.0, 8.0, 9.5), 3.0), 3.0);
  d = SMin(d, RoundBox(m - Vec3(15.0, -2.5, -21.5), Vec3(5.5, 7.0, 3.5), 2.0), 2.0);
  d = SMin(d, ArcTube(p, 1.0, 15.0, 14.0, 0.5 * kPi - 1.2, 0.5 * kPi + 1.2, -32.0, 0.0, 3.5, 0.8), 2.0);
  d = SMin(d, Capsule(p, Vec3(0.0, 15.0, -33.0), Vec3(0.0, 22.0, -36.0), 4.0), 2.0);
  d = SMin(d, Capsule(m, Vec3(11.0, -4.0, -28.0), Vec3(23.0, -2.0, -29.0), 3.0), 2.0);
  return d;
}

double
HeadPhantomCervicalSpine::Third(const Vec3 & p) const
{
  const Vec3 m(std::abs(p.x()), p.y(), p.z());
  double     d = RoundBox(p - Vec3(0.0, -6.0, -53.0), Vec3(8.5, 7.5, 8.0), 3.0);
  d = SMin(d, RoundBox(m - Vec3(14.0, 1.0, -52.0), Vec3(5.0, 6.0, 8.5), 2.5), 2.0);
  d = SMin(d, ArcTube(p, 1.5, 14.0, 13.0, 0.5 * kPi - 1.2, 0.5 * kPi + 1.2, -53.0, 0.0, 3.5, 0.8), 2.0);
  d = SMin(d, Capsule(p, Vec3(0.0, 14.0, -53.0), Vec3(0.0, 21.0, -57.0), 3.5), 2.0);
  d = SMin(d, Capsule(m, Vec3(12.0, -5.0, -53.0), Vec3(24.0, -4.0, -54.0), 3.0), 2.0);
  return d;
}

double
HeadPhantomCervicalSpine::Field(const Vec3 & x, double * interiorHU, double far) const
{
  const double lb =
    BoxLowerBound(x, Vec3(m_Bounds[0], m_Bounds[1], m_Bounds[2]), Vec3(m_Bounds[3], m_Bounds[4], m_Bounds[5]));
  if (lb > far)
  {
    if (interiorHU)
    {
      *interiorHU = HeadAnatomy::CorticalBoneHU;
    }
    return lb;
  }
  const Vec3   p = x - Vec3(0.0, m_CanalY, m_FacetHeight);
  const double d = std::min({ this->Atlas(p), this->Axis(p), this->Third(p) });
  if (interiorHU)
  {
    *interiorHU = Mix(HeadAnatomy::CorticalBoneHU, HeadAnatomy::CancellousBoneHU + 100.0, SmoothStep(1.6, 2.6, -d));
  }
  return d;
}

int
HeadPhantomCervicalSpine::VertebraAt(const Vec3 & x) const
{
  const Vec3   p = x - Vec3(0.0, m_CanalY, m_FacetHeight);
  const double d[3] = { this->Atlas(p), this->Axis(p), this->Third(p) };
  const int    k = static_cast<int>(std::min_element(d, d + 3) - d);
  return d[k] < 0.0 ? k + 1 : 0;
}
} // namespace cf
