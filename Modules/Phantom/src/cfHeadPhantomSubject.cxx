#include "cfHeadPhantomSubject.h"

#include "cfHeadPhantomCervicalSpine.h"

#include "cfMacro.h"
#include "cfPhantomMath.h"

#include "itkMultiThreaderBase.h"

#include <Eigen/LU>

#include <cmath>

namespace cf
{
using namespace phantom;
using LM = HeadPhantomLatentModel;

namespace
{
// Centres of the residual RBF displacements (canonical mm), spread over skull and face.
const double kResidualCenters[LM::NumberOfResidualCenters][3] = {
  { 0.0, -85.0, 30.0 }, { 40.0, -70.0, -20.0 }, { -40.0, -70.0, -20.0 }, { 0.0, -80.0, -80.0 },  { 50.0, 0.0, 40.0 },
  { -50.0, 0.0, 40.0 }, { 0.0, 60.0, 60.0 },    { 0.0, -30.0, 90.0 },    { 45.0, -20.0, -70.0 }, { -45.0, -20.0, -70.0 }
};
const double kResidualSigma = 35.0;
const double kResidualAmplitude = 1.2;

} // namespace

HeadPhantomSubject::HeadPhantomSubject(const VectorType & latent)
  : m_Latent(LM::Validate(latent))
{
  this->Build();
}

HeadPhantomSubject::HeadPhantomSubject(std::uint64_t seed, std::uint64_t index)
  : m_Latent(LM::Sample(seed, index))
{
  this->Build();
}

void
HeadPhantomSubject::SetFaceFactors(const Eigen::VectorXd & faceFactors)
{
  if (faceFactors.size() != static_cast<Eigen::Index>(LM::NumberOfFaceFactors))
  {
    cfThrowMacro("face factors: " << faceFactors.size() << " values given, " << LM::NumberOfFaceFactors << " expected");
  }
  VectorType z = m_Latent;
  z.tail(LM::NumberOfFaceFactors) = faceFactors;
  m_Latent = LM::Validate(z);
  m_Soft = LM::SoftTissue(m_Latent, m_Sex);
}

void
HeadPhantomSubject::SetMouthOpeningDegrees(double degrees)
{
  if (!std::isnan(degrees) && !(degrees >= -10.0 && degrees <= 30.0))
  {
    cfThrowMacro("mouth opening " << degrees << " degrees: must lie within -10 to 30");
  }
  m_MouthOverride = degrees;
  this->Build();
}

void
HeadPhantomSubject::SetVertebrae(bool on)
{
  m_Spine = on ? &HeadPhantomCervicalSpine::Instance() : nullptr;
}

double
HeadPhantomSubject::VertebraeField(const Vec3 & y) const
{
  Vec3 x;
  this->InverseMap(y, x);
  return HeadPhantomCervicalSpine::Instance().Field(x);
}

void
HeadPhantomSubject::Build()
{
  const auto & z = m_Latent;
  m_Sex = Clamp(4.0 * z[LM::Sex], -1.0, 1.0);
  const double s = m_Sex;
  const double size = 1.0 + 0.025 * z[LM::Size] + 0.03 * s;
  m_Scale =
    size *
    Vec3(1.0 + 0.03 * z[LM::CranialBreadth], 1.0 + 0.025 * z[LM::CranialLength], 1.0 + 0.03 * z[LM::VaultHeight]);
  m_MouthDegrees = std::isnan(m_MouthOverride) ? Clamp(2.0 + 1.5 * z[LM::MouthOpening], 0.0, 6.0) : m_MouthOverride;
  m_MouthRadians = m_MouthDegrees * 3.14159265358979323846 / 180.0;
  m_CloseCos = std::cos(-m_MouthRadians);
  m_CloseSin = std::sin(-m_MouthRadians);

  m_Terms.clear();
  auto add =
    [this](
      const Vec3 & c, const Vec3 & sigma, const Eigen::Matrix3d & linear, const Vec3 & anchor, const Vec3 & shift) {
      Term t;
      t.Center = c;
      t.InvTwoSigma2 = (2.0 * sigma.cwiseProduct(sigma)).cwiseInverse();
      t.Linear = linear;
      t.Anchor = anchor;
      t.Shift = shift;
      m_Terms.push_back(t);
    };
  const Eigen::Matrix3d zero = Eigen::Matrix3d::Zero();
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  auto                  diag = [](double a, double b, double c) { return Vec3(a, b, c).asDiagonal().toDenseMatrix(); };
  // Facial height: stretch below the nasion.
  add(Vec3(0, -70, -35),
      Vec3(60, 40, 45),
      diag(0, 0, 0.04 * z[LM::FacialHeight] + 0.01 * s),
      Vec3(0, -70, 20),
      Vec3::Zero());
  // Facial (bizygomatic) width.
  add(
    Vec3(0, -55, -10), Vec3(65, 45, 35), diag(0.035 * z[LM::FacialWidth] + 0.01 * s, 0, 0), Vec3::Zero(), Vec3::Zero());
  // Prognathism: both jaws forward (-y is anterior).
  add(Vec3(0, -78, -65), Vec3(45, 28, 30), zero, Vec3::Zero(), Vec3(0, -2.5 * z[LM::Prognathism], 0));
  // Orbits (and eyes) about their centres.
  for (int side = -1; side <= 1; side += 2)
  {
    const Vec3 c(side * 33.0, -82.0, 8.0);
    add(c, Vec3(17, 18, 16), 0.06 * z[LM::OrbitSize] * I, c, Vec3::Zero());
  }
  // Piriform aperture and nose base.
  add(Vec3(0, -88, -26),
      Vec3(15, 14, 18),
      diag(0.08, 0.024, 0.08) * z[LM::ApertureSize],
      Vec3(0, -88, -26),
      Vec3::Zero());
  // Mandible width (bigonial), stronger in males.
  add(Vec3(0, -40, -85), Vec3(70, 50, 28), diag(0.05 * z[LM::JawWidth] + 0.015 * s, 0, 0), Vec3::Zero(), Vec3::Zero());
  // Chin projection.
  add(Vec3(0, -86, -92), Vec3(20, 15, 15), zero, Vec3::Zero(), Vec3(0, -2.0 * z[LM::ChinProjection] - 0.8 * s, 0));
  // Sex dimorphism of the brow ridges and mastoids.
  add(Vec3(0, -88, 35), Vec3(38, 9, 9), zero, Vec3::Zero(), Vec3(0, -1.8 * s, 0));
  for (int side = -1; side <= 1; side += 2)
  {
    const Vec3 c(side * 50.0, 20.0, -16.0);
    add(c, Vec3(10, 10, 12), 0.12 * s * I, c, Vec3::Zero());
  }
  // Local skull modes, anchored at this anatomy's landmarks (the schematic position moved by the offset of the
  // nearest bone landmark of the real head).
  const auto & anatomy = HeadAnatomy::Instance();
  auto         at = [&anatomy](const Vec3 & schematic, bool midline) {
    return Vec3(schematic + anatomy.NearestLandmarkOffset(schematic, midline));
  };
  for (int side = -1; side <= 1; side += 2)
  {
    // Zygomatic body outward and forward.
    add(at(Vec3(side * 52.0, -62.0, -8.0), false),
        Vec3(16, 16, 16),
        zero,
        Vec3::Zero(),
        1.2 * z[LM::ZygomaProjection] * Vec3(side * 0.8, -0.6, 0.0));
    // Orbit shape: wider and lower, or narrower and taller, about the orbit's centre.
    const Vec3 orbit = at(Vec3(side * 33.0, -82.0, 8.0), false);
    add(orbit, Vec3(17, 18, 16), diag(0.03, 0.0, -0.03) * z[LM::OrbitShape], orbit, Vec3::Zero());
    // Gonial angle: lower (ramus height) and outward (flare).
    add(at(Vec3(side * 51.0, -4.0, -94.0), false),
        Vec3(16, 18, 18),
        zero,
        Vec3::Zero(),
        Vec3(side * 1.5 * z[LM::GonialFlare], 0.0, -1.5 * z[LM::RamusHeight]));
  }
  // Piriform aperture shape: wider and shorter, or narrower and taller.
  const Vec3 aperture = at(Vec3(0, -88, -26), true);
  add(aperture, Vec3(15, 14, 18), diag(0.04, 0.0, -0.04) * z[LM::ApertureShape], aperture, Vec3::Zero());
  // Chin width about the midline.
  const Vec3 chin = at(Vec3(0, -86, -90), true);
  add(chin, Vec3(18, 14, 14), diag(0.06 * z[LM::ChinWidth], 0, 0), chin, Vec3::Zero());
  // Both dental arches wider or narrower about the midline.
  const Vec3 arch = at(Vec3(0, -70, -64), true);
  add(arch, Vec3(32, 22, 14), diag(0.03 * z[LM::DentalArchWidth], 0, 0), arch, Vec3::Zero());
  // Smooth residual.
  for (unsigned int k = 0; k < LM::NumberOfResidualCenters; ++k)
  {
    const Vec3 c(kResidualCenters[k][0], kResidualCenters[k][1], kResidualCenters[k][2]);
    const Vec3 shift = kResidualAmplitude * z.segment<3>(LM::FirstResidual + 3 * k);
    add(c, Vec3::Constant(kResidualSigma), zero, Vec3::Zero(), shift);
  }
  // Soft tissue.
  this->SetFaceFactors(z.tail(LM::NumberOfFaceFactors));
  m_Grid.clear();
}

HeadPhantomSubject::Vec3
HeadPhantomSubject::Displacement(const Vec3 & x) const
{
  Vec3 u = Vec3::Zero();
  for (const auto & t : m_Terms)
  {
    const Vec3   d = x - t.Center;
    const double r2 = d.cwiseProduct(d).dot(t.InvTwoSigma2);
    if (r2 > 16.0)
    {
      continue;
    }
    u += std::exp(-r2) * (t.Linear * (x - t.Anchor) + t.Shift);
  }
  return u;
}

HeadPhantomSubject::Vec3
HeadPhantomSubject::Displacement(const Vec3 & x, Eigen::Matrix3d & jacobian) const
{
  Vec3 u = Vec3::Zero();
  jacobian.setZero();
  for (const auto & t : m_Terms)
  {
    const Vec3   d = x - t.Center;
    const double r2 = d.cwiseProduct(d).dot(t.InvTwoSigma2);
    if (r2 > 16.0)
    {
      continue;
    }
    const double g = std::exp(-r2);
    const Vec3   v = t.Linear * (x - t.Anchor) + t.Shift;
    u += g * v;
    jacobian += g * (t.Linear - v * (2.0 * d.cwiseProduct(t.InvTwoSigma2)).transpose());
  }
  return u;
}

HeadPhantomSubject::Vec3
HeadPhantomSubject::Map(const Vec3 & x) const
{
  return (x + this->Displacement(x)).cwiseProduct(m_Scale);
}

HeadPhantomSubject::Vec3
HeadPhantomSubject::RotateJaw(const Vec3 & x, double angle) const
{
  // Opening (angle > 0) moves the chin down and back: rotation about +x through the condylar axis.
  const Vec3   a = HeadAnatomy::CondylarAxisPoint();
  const double c = std::cos(angle), s = std::sin(angle);
  const double y = x.y() - a.y(), z = x.z() - a.z();
  return Vec3(x.x(), a.y() + c * y - s * z, a.z() + s * y + c * z);
}

HeadPhantomSubject::Vec3
HeadPhantomSubject::CloseJaw(const Vec3 & x) const
{
  const Vec3   a = HeadAnatomy::CondylarAxisPoint();
  const double y = x.y() - a.y(), z = x.z() - a.z();
  return Vec3(x.x(), a.y() + m_CloseCos * y - m_CloseSin * z, a.z() + m_CloseSin * y + m_CloseCos * z);
}

HeadPhantomSubject::Vec3
HeadPhantomSubject::MapMandible(const Vec3 & x) const
{
  return this->Map(this->RotateJaw(x, m_MouthRadians));
}

HeadPhantomSubject::Vec3
HeadPhantomSubject::JawWarp(const Vec3 & x) const
{
  const double w = HeadAnatomy::Instance().JawWeight(x);
  return w > 0.0 ? this->RotateJaw(x, w * m_MouthRadians) : x;
}

HeadPhantomSubject::Vec3
HeadPhantomSubject::JawUnwarp(const Vec3 & x) const
{
  if (m_MouthRadians == 0.0 || x.z() > -45.0 || x.z() < -150.0 || x.y() > 40.0)
  {
    return x;
  }
  const auto & anatomy = HeadAnatomy::Instance();
  Vec3         p = x;
  for (int it = 0; it < 6; ++it)
  {
    const double w = anatomy.JawWeight(p);
    const Vec3   next = this->RotateJaw(x, -w * m_MouthRadians);
    if ((next - p).squaredNorm() < 1e-12)
    {
      p = next;
      break;
    }
    p = next;
  }
  return p;
}

HeadPhantomSubject::Vec3
HeadPhantomSubject::ProjectOntoSkin(const Vec3 & x0) const
{
  // The subject's skin point on the line through x0 along the mean skin's normal there: a 1-D search
  // along a fixed direction keeps neighbouring vertices in order (no flips), unlike a projection along the
  // subject field's own gradient, which can jump across narrow grooves (mouth line, nostrils).
  const auto &               anatomy = HeadAnatomy::Instance();
  const SoftTissueParameters mean;
  const double               e = 0.01;
  const double               f0 = anatomy.Skin(x0, mean);
  Vec3                       n;
  for (int k = 0; k < 3; ++k)
  {
    Vec3 a = x0;
    a[k] += e;
    n[k] = (anatomy.Skin(a, mean) - f0) / e;
  }
  if (n.squaredNorm() < 1e-12)
  {
    return x0;
  }
  return this->ProjectOntoSkin(x0, n.normalized());
}

HeadPhantomSubject::Vec3
HeadPhantomSubject::ProjectOntoSkin(const Vec3 & x0, const Vec3 & n) const
{
  const auto & anatomy = HeadAnatomy::Instance();
  const double e = 0.01;
  double       t = 0.0;
  for (int it = 0; it < 12; ++it)
  {
    const Vec3   x = x0 + t * n;
    const double f = anatomy.Skin(x, m_Soft);
    if (std::abs(f) < 1e-5)
    {
      break;
    }
    const double df = (anatomy.Skin(x + e * n, m_Soft) - f) / e;
    double       step = std::abs(df) > 0.05 ? -f / df : -f;
    step = Clamp(step, -1.5, 1.5);
    t += step;
  }
  return x0 + t * n;
}

HeadPhantomSubject::Vec3
HeadPhantomSubject::MapSkin(const Vec3 & x) const
{
  return this->Map(this->JawWarp(this->ProjectOntoSkin(HeadAnatomy::Instance().FaceWarp(x, m_Soft))));
}

HeadPhantomSubject::Vec3
HeadPhantomSubject::MapSkin(const Vec3 & x, const Vec3 & direction) const
{
  return this->Map(this->JawWarp(this->ProjectOntoSkin(HeadAnatomy::Instance().FaceWarp(x, m_Soft), direction)));
}

void
HeadPhantomSubject::PrepareInverse()
{
  if (!m_Grid.empty())
  {
    return;
  }
  const int          nx = m_GridSize[0], ny = m_GridSize[1], nz = m_GridSize[2];
  std::vector<float> grid(static_cast<size_t>(nx) * ny * nz * 3);
  // Each node is independent: parallel and deterministic.
  itk::MultiThreaderBase::New()->ParallelizeArray(
    0,
    static_cast<itk::SizeValueType>(nz),
    [&](itk::SizeValueType k) {
      for (int j = 0; j < ny; ++j)
      {
        for (int i = 0; i < nx; ++i)
        {
          const Vec3 z = m_GridOrigin + m_GridSpacing * Vec3(i, j, static_cast<double>(k));
          // Newton on x + u(x) = z, with the Jacobian of the first step kept (chord method): 3-4 cheap steps
          // where the fixed-point iteration x <- z - u(x), contracting only by |grad u| ~ 0.4, needs 12.
          Eigen::Matrix3d J;
          Vec3            x = z;
          Vec3            F = this->Displacement(x, J);
          J.diagonal().array() += 1.0;
          const Eigen::Matrix3d Jinv = J.inverse();
          for (int it = 0; it < 12; ++it)
          {
            const Vec3 step = Jinv * F;
            x -= step;
            if (step.squaredNorm() < 1e-12)
            {
              break;
            }
            F = x + this->Displacement(x) - z;
          }
          const size_t o = 3 * (static_cast<size_t>(i) + static_cast<size_t>(nx) * (j + static_cast<size_t>(ny) * k));
          grid[o] = static_cast<float>(x.x() - z.x());
          grid[o + 1] = static_cast<float>(x.y() - z.y());
          grid[o + 2] = static_cast<float>(x.z() - z.z());
        }
      }
    },
    nullptr);
  m_Grid.swap(grid);
}

bool
HeadPhantomSubject::InverseMap(const Vec3 & y, Vec3 & x) const
{
  const Vec3 z = y.cwiseQuotient(m_Scale);
  Vec3       g = (z - m_GridOrigin) / m_GridSpacing;
  if (g.x() < 0.0 || g.y() < 0.0 || g.x() > m_GridSize[0] - 1 || g.y() > m_GridSize[1] - 1 || g.z() > m_GridSize[2] - 1)
  {
    x = z;
    return false;
  }
  // Below the grid (neck): the displacement of the lowest layer is continued downward.
  g.z() = std::max(g.z(), 0.0);
  const int     i = std::min(static_cast<int>(g.x()), m_GridSize[0] - 2);
  const int     j = std::min(static_cast<int>(g.y()), m_GridSize[1] - 2);
  const int     k = std::min(static_cast<int>(g.z()), m_GridSize[2] - 2);
  const double  fx = g.x() - i, fy = g.y() - j, fz = g.z() - k;
  const size_t  sx = 3, sy = 3 * static_cast<size_t>(m_GridSize[0]), sz = sy * m_GridSize[1];
  const float * p = m_Grid.data() + i * sx + j * sy + k * sz;
  for (int c = 0; c < 3; ++c)
  {
    const double c00 = p[c] + fx * (p[c + sx] - p[c]);
    const double c10 = p[c + sy] + fx * (p[c + sy + sx] - p[c + sy]);
    const double c01 = p[c + sz] + fx * (p[c + sz + sx] - p[c + sz]);
    const double c11 = p[c + sz + sy] + fx * (p[c + sz + sy + sx] - p[c + sz + sy]);
    const double c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
    x[c] = z[c] + c0 + fz * (c1 - c0);
  }
  return true;
}

double
HeadPhantomSubject::CraniumField(const Vec3 & y) const
{
  Vec3 x;
  this->InverseMap(y, x);
  return HeadAnatomy::Instance().Cranium(x);
}

double
HeadPhantomSubject::MandibleField(const Vec3 & y) const
{
  Vec3 x;
  this->InverseMap(y, x);
  return HeadAnatomy::Instance().Mandible(this->CloseJaw(x));
}

double
HeadPhantomSubject::SkinField(const Vec3 & y) const
{
  Vec3 x;
  this->InverseMap(y, x);
  return HeadAnatomy::Instance().Skin(this->JawUnwarp(x), m_Soft);
}

double
HeadPhantomSubject::Value(const Vec3 & y, double width, double * skinDistance) const
{
  return this->Evaluate(y, width, false, false, skinDistance);
}

double
HeadPhantomSubject::Value(const Vec3 & y, double width, bool skinInside, bool boneFar) const
{
  return this->Evaluate(y, width, skinInside, boneFar, nullptr);
}

bool
HeadPhantomSubject::ClassificationFields(const Vec3 & y, double * skin, double * bone) const
{
  const auto & anatomy = HeadAnatomy::Instance();
  Vec3         x;
  if (!this->InverseMap(y, x))
  {
    return false;
  }
  if (skin)
  {
    *skin = anatomy.Skin(this->JawUnwarp(x), m_Soft);
  }
  if (bone)
  {
    *bone = std::min(anatomy.Cranium(x), anatomy.Mandible(this->CloseJaw(x)));
    if (m_Spine)
    {
      *bone = std::min(*bone, m_Spine->Field(x));
    }
  }
  return true;
}

double
HeadPhantomSubject::Evaluate(const Vec3 & y, double width, bool skinInside, bool boneFar, double * skinDistance) const
{
  constexpr double Air = HeadAnatomy::AirHU;
  constexpr double Ts = HeadAnatomy::SkinThresholdHU;
  constexpr double Tb = HeadAnatomy::BoneThresholdHU;
  const auto &     anatomy = HeadAnatomy::Instance();
  Vec3             x;
  if (!this->InverseMap(y, x))
  {
    if (skinDistance)
    {
      *skinDistance = 0.0;
    }
    return Air;
  }
  const double h = width;
  double       v;
  if (skinInside)
  {
    // Known to be below -h and below the layers that follow the skin (HeadAnatomy::SkinLayerDepth): the branch the
    // full evaluation would take, with the same soft value.
    v = anatomy.SoftTissue(x, h);
  }
  else
  {
    const double ds = anatomy.Skin(this->JawUnwarp(x), m_Soft);
    if (skinDistance)
    {
      *skinDistance = ds;
    }
    if (ds > 1.5 * h + 0.5)
    {
      return Air;
    }
    // Skin: linear in the field over [-h, h] (slope set by the inner value, so that marching cubes
    // interpolates the crossing exactly), then saturating at air.
    const double inner = anatomy.SoftTissue(x, h, -ds);
    const double kin = std::max(inner - Ts, 100.0) / h;
    v = Ts - kin * ds;
    v = ds < 0.0 ? std::min(v, std::max(inner, Ts + 100.0)) : std::max(v, Air);
    if (ds < -h)
    {
      v = inner;
    }
  }
  if (boneFar)
  {
    return v;
  }
  // Bone over the soft value: linear over [-h, h] with the slope of the outside, then rising to the
  // interior value (cortical, diploe, enamel) within 0.5 mm.
  double       vc = 0.0, vm = 0.0;
  const double dc = anatomy.Cranium(x, &vc);
  const double dm = (x.z() < 0.0 && x.y() < 30.0) ? anatomy.Mandible(this->CloseJaw(x), &vm) : 1e9;
  double       d = std::min(dc, dm);
  double       vint = dc <= dm ? vc : vm;
  if (m_Spine)
  {
    double vv = 0.0;
    // The box bound beyond the ramp only: inside it the bone's ramp needs the true field.
    const double dv = m_Spine->Field(x, &vv, std::max(4.0, h + 0.5));
    if (dv < d)
    {
      d = dv;
      vint = vv;
    }
  }
  if (d >= h)
  {
    return v;
  }
  const double kb = std::max(Tb - v, 100.0) / h;
  if (d >= -h)
  {
    return Tb - kb * d;
  }
  const double v1 = Tb + kb * h;
  return v1 + (vint - v1) * Clamp((-d - h) / 0.5, 0.0, 1.0);
}
} // namespace cf
