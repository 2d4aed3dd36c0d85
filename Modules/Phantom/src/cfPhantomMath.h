#ifndef cfPhantomMath_h
#define cfPhantomMath_h

// Internal to CranioFacePhantom: signed-distance-like primitives, smooth CSG operators and a counter-based
// random number generator. Distances are in millimetres, negative inside.

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace cf
{
namespace phantom
{
using Vec3 = Eigen::Vector3d;

inline double
Clamp(double v, double lo, double hi)
{
  return v < lo ? lo : (v > hi ? hi : v);
}

/** 0 at e0, 1 at e1 (either order), cubic in between. */
inline double
SmoothStep(double e0, double e1, double v)
{
  const double t = Clamp((v - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

inline double
Mix(double a, double b, double t)
{
  return a + (b - a) * t;
}

/** Polynomial smooth minimum (union) with blend radius k; exact min when |a-b| >= k. */
inline double
SMin(double a, double b, double k)
{
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - h * h * k * 0.25;
}

/** Smooth maximum (intersection / subtraction with a negated operand). */
inline double
SMax(double a, double b, double k)
{
  return -SMin(-a, -b, k);
}

/** Ellipsoid, Quilez's first-order distance estimate: exact on the surface, |grad| close to 1 near it. */
inline double
Ellipsoid(const Vec3 & p, const Vec3 & r)
{
  const double k0 = p.cwiseQuotient(r).norm();
  const double k1 = p.cwiseQuotient(r.cwiseProduct(r)).norm();
  if (k1 < 1e-12)
  {
    return -r.minCoeff();
  }
  return k0 * (k0 - 1.0) / k1;
}

inline double
Sphere(const Vec3 & p, double r)
{
  return p.norm() - r;
}

/** Box of half sizes b with edges rounded by radius r (r < min(b)). */
inline double
RoundBox(const Vec3 & p, const Vec3 & b, double r)
{
  const Vec3 q = p.cwiseAbs() - b + Vec3::Constant(r);
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0) - r;
}

/** Distance to the segment a-b minus radius r. */
inline double
Capsule(const Vec3 & p, const Vec3 & a, const Vec3 & b, double r)
{
  const Vec3   pa = p - a, ba = b - a;
  const double h = Clamp(pa.dot(ba) / ba.squaredNorm(), 0.0, 1.0);
  return (pa - ba * h).norm() - r;
}

/** Segment parameter and distance in 2D. */
inline double
Segment2(double px, double py, double ax, double ay, double bx, double by, double * t)
{
  const double pax = px - ax, pay = py - ay, bax = bx - ax, bay = by - ay;
  const double h = Clamp((pax * bax + pay * bay) / (bax * bax + bay * bay), 0.0, 1.0);
  *t = h;
  const double dx = pax - bax * h, dy = pay - bay * h;
  return std::sqrt(dx * dx + dy * dy);
}

/** 2D rounded rectangle from two signed extents (each "distance minus half size"). */
inline double
Round2(double qx, double qy, double r)
{
  qx += r;
  qy += r;
  const double ox = std::max(qx, 0.0), oy = std::max(qy, 0.0);
  return std::sqrt(ox * ox + oy * oy) + std::min(std::max(qx, qy), 0.0) - r;
}

/** Lower bound of the distance to an axis-aligned box (0 inside). */
inline double
BoxLowerBound(const Vec3 & p, const Vec3 & lo, const Vec3 & hi)
{
  const Vec3 d = (lo - p).cwiseMax(p - hi).cwiseMax(0.0);
  return d.norm();
}

// ---- counter-based random numbers: every value is a pure function of its key, so results do not depend on
// thread count or evaluation order. SplitMix64 finaliser (Steele et al. 2014), as a hash.
inline std::uint64_t
Mix64(std::uint64_t z)
{
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

inline std::uint64_t
Hash(std::uint64_t a, std::uint64_t b, std::uint64_t c = 0)
{
  return Mix64(Mix64(Mix64(a) ^ b) ^ c);
}

/** Uniform in (0, 1). */
inline double
Uniform(std::uint64_t key)
{
  return (static_cast<double>(key >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

/** Standard normal from two hashed uniforms (Box-Muller). */
inline double
Normal(std::uint64_t a, std::uint64_t b, std::uint64_t c)
{
  const double u1 = Uniform(Hash(a, b, 2 * c));
  const double u2 = Uniform(Hash(a, b, 2 * c + 1));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}
} // namespace phantom
} // namespace cf

#endif
