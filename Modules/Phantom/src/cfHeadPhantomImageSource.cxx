#include "cfHeadPhantomImageSource.h"

#include "cfMacro.h"
#include "cfPhantomMath.h"

#include "itkMultiThreaderBase.h"
#include "itkTotalProgressReporter.h"

#include <cmath>
#include <vector>

namespace cf
{
using namespace phantom;

HeadPhantomImageSource::HeadPhantomImageSource()
{
  m_Spacing.Fill(1.0);
  m_Size.Fill(0);
  m_Origin.Fill(0.0);
  m_Direction.SetIdentity();
}

void
HeadPhantomImageSource::SetLatentVector(const LatentVectorType & z)
{
  m_LatentVector = HeadPhantomLatentModel::Validate(z);
  m_HasLatentVector = true;
  this->Modified();
}

void
HeadPhantomImageSource::ClearLatentVector()
{
  if (m_HasLatentVector)
  {
    m_HasLatentVector = false;
    this->Modified();
  }
}

HeadPhantomSubject
HeadPhantomImageSource::MakeSubject() const
{
  HeadPhantomSubject subject =
    m_HasLatentVector ? HeadPhantomSubject(m_LatentVector) : HeadPhantomSubject(m_Seed, m_SubjectIndex);
  if (!std::isnan(m_MouthOpeningDegrees))
  {
    subject.SetMouthOpeningDegrees(m_MouthOpeningDegrees);
  }
  subject.SetVertebrae(m_Vertebrae);
  return subject;
}

void
HeadPhantomImageSource::SetHeadPose(const HeadPhantomScannerPose & pose)
{
  if (pose != m_HeadPose)
  {
    m_HeadPose = pose;
    this->Modified();
  }
}

void
HeadPhantomImageSource::SetHeadRotationDegrees(const itk::Vector<double, 3> & degrees)
{
  HeadPhantomScannerPose pose = m_HeadPose;
  pose.RotationDegrees = Eigen::Vector3d(degrees[0], degrees[1], degrees[2]);
  this->SetHeadPose(pose);
}

itk::Vector<double, 3>
HeadPhantomImageSource::GetHeadRotationDegrees() const
{
  itk::Vector<double, 3> v;
  for (unsigned int i = 0; i < 3; ++i)
  {
    v[i] = m_HeadPose.RotationDegrees[i];
  }
  return v;
}

void
HeadPhantomImageSource::SetHeadTranslation(const itk::Vector<double, 3> & millimetres)
{
  HeadPhantomScannerPose pose = m_HeadPose;
  pose.Translation = Eigen::Vector3d(millimetres[0], millimetres[1], millimetres[2]);
  this->SetHeadPose(pose);
}

itk::Vector<double, 3>
HeadPhantomImageSource::GetHeadTranslation() const
{
  itk::Vector<double, 3> v;
  for (unsigned int i = 0; i < 3; ++i)
  {
    v[i] = m_HeadPose.Translation[i];
  }
  return v;
}

void
HeadPhantomImageSource::HeadBox(const Eigen::Vector3d & scale, Eigen::Vector3d & lo, Eigen::Vector3d & hi)
{
  // The whole head of this subject with a 4 mm margin; the neck is cut at a fixed height.
  const double l[3] = { -98.0, -134.0, -150.0 }, h[3] = { 98.0, 124.0, 124.0 };
  for (int i = 0; i < 3; ++i)
  {
    lo[i] = i == 2 ? l[i] : l[i] * scale[i] - 4.0;
    hi[i] = h[i] * scale[i] + 4.0;
  }
}

double
HeadPhantomImageSource::HeadRestGeometry::HeadRestDistance(const Eigen::Vector3d & y) const
{
  // A stroked arc (exact signed distance): the arc of radius InnerRadius + Thickness / 2 within HalfAngle of +y,
  // thickened by Thickness / 2, with round ends.
  const double qx = y.x() - AxisX, qy = y.y() - AxisY;
  const double mid = InnerRadius + 0.5 * Thickness;
  if (std::atan2(std::abs(qx), qy) <= HalfAngle)
  {
    return std::abs(std::hypot(qx, qy) - mid) - 0.5 * Thickness;
  }
  const double ex = (qx < 0.0 ? -mid : mid) * std::sin(HalfAngle), ey = mid * std::cos(HalfAngle);
  return std::hypot(qx - ex, qy - ey) - 0.5 * Thickness;
}

double
HeadPhantomImageSource::HeadRestGeometry::CouchDistance(const Eigen::Vector3d & y) const
{
  // A sandwich panel, as couch tops are: two carbon-fibre skins on a foam core that reads as air.
  const double s = HeadPhantomImageSource::CouchSkinThickness;
  return std::min(std::abs(y.y() - CouchTop - 0.5 * s), std::abs(y.y() - CouchTop - CouchThickness + 0.5 * s)) -
         0.5 * s;
}

bool
HeadPhantomImageSource::HeadRestGeometry::Clipped(const Eigen::Vector3d & y) const
{
  const double qx = y.x() - AxisX, qy = y.y() - AxisY;
  const double r = std::hypot(qx, qy);
  return y.y() > CouchTop || (r > InnerRadius + HeadRestPressDepth && qy >= r * std::cos(HalfAngle));
}

double
HeadPhantomImageSource::HeadRestGeometry::Apply(const Eigen::Vector3d & y, double v, double width) const
{
  if (this->Clipped(y))
  {
    v = HeadAnatomy::AirHU;
  }
  auto ramp = [width](double d, double inside) {
    return HeadAnatomy::AirHU + (inside - HeadAnatomy::AirHU) * Clamp(0.5 - 0.5 * d / width, 0.0, 1.0);
  };
  v = std::max(v, ramp(this->HeadRestDistance(y), HeadRestHU));
  return std::max(v, ramp(this->CouchDistance(y), CouchHU));
}

bool
HeadPhantomImageSource::HeadRestGeometry::ClipFree(const Eigen::Vector3d & c, double radius) const
{
  if (c.y() + radius > CouchTop)
  {
    return false;
  }
  const double qx = c.x() - AxisX, qy = c.y() - AxisY;
  const double r = std::hypot(qx, qy);
  // Inside the trough's inner surface, or outside its arc (qy - r cos(HalfAngle) is 2-Lipschitz).
  return r + radius < InnerRadius + HeadRestPressDepth || qy - r * std::cos(HalfAngle) + 2.0 * radius < 0.0;
}

void
HeadPhantomImageSource::VerifyPreconditions() ITKv5_CONST
{
  for (unsigned int i = 0; i < 3; ++i)
  {
    if (!(m_Spacing[i] > 0.0) || !std::isfinite(m_Spacing[i]))
    {
      cfThrowMacro("spacing: " << m_Spacing[i] << " mm along axis " << i << "; must be positive");
    }
    if (!m_AutomaticFieldOfView && m_Size[i] == 0)
    {
      cfThrowMacro("size: zero voxels along axis " << i);
    }
  }
  if (m_Spacing[0] * m_Spacing[1] * m_Spacing[2] < 0.01)
  {
    cfThrowMacro("spacing: below 0.2 mm the whole-head volume would not fit in memory");
  }
  if (!(m_NoiseSigma >= 0.0) || !std::isfinite(m_NoiseSigma))
  {
    cfThrowMacro("noise sigma: " << m_NoiseSigma << " HU; must be zero or positive");
  }
  if (!(m_PartialVolumeWidth >= 0.0) || !std::isfinite(m_PartialVolumeWidth))
  {
    cfThrowMacro("partial-volume width: " << m_PartialVolumeWidth << " mm; must be zero or positive");
  }
  if (std::isnan(m_VaultCutHeight))
  {
    cfThrowMacro("vault cut height: NaN");
  }
  if (!m_HeadPose.IsFinite())
  {
    cfThrowMacro("head pose: rotation " << m_HeadPose.RotationDegrees.transpose() << " degrees, translation "
                                        << m_HeadPose.Translation.transpose() << " mm; must be finite");
  }
  if (std::abs(vnl_determinant(m_Direction.GetVnlMatrix()) - 1.0) > 1e-3 &&
      std::abs(vnl_determinant(m_Direction.GetVnlMatrix()) + 1.0) > 1e-3)
  {
    cfThrowMacro("direction: not an orthonormal matrix");
  }
}

void
HeadPhantomImageSource::GenerateOutputInformation()
{
  OutputImageType * out = this->GetOutput();
  SizeType          size = m_Size;
  PointType         origin = m_Origin;
  DirectionType     direction = m_Direction;
  m_Subject.reset();
  m_HeadRestGeometry = HeadRestGeometry();
  if (m_HeadRest)
  {
    // The trough is placed against the posed skin: the subject's fields are needed now (and kept for the rendering).
    m_Subject = std::make_unique<HeadPhantomSubject>(this->MakeSubject());
    m_Subject->PrepareInverse();
    m_HeadRestGeometry = this->PlaceHeadRest(*m_Subject);
  }
  if (m_AutomaticFieldOfView)
  {
    // The whole head of this subject, with a margin, axial; posed, the bounding box of the posed head box.
    const Eigen::Vector3d s = this->MakeSubject().GetScale();
    Eigen::Vector3d       lo, hi;
    HeadBox(s, lo, hi);
    if (!m_HeadPose.IsIdentity())
    {
      Eigen::Vector3d plo = Eigen::Vector3d::Constant(1e300), phi = Eigen::Vector3d::Constant(-1e300);
      for (int c = 0; c < 8; ++c)
      {
        const Eigen::Vector3d corner((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
        const Eigen::Vector3d p = m_HeadPose.ToScanner(corner);
        plo = plo.cwiseMin(p);
        phi = phi.cwiseMax(p);
      }
      lo = plo;
      hi = phi;
    }
    if (m_HeadRest)
    {
      // A real CT sees the head-rest under the head and the couch under it.
      hi.y() = std::max(hi.y(), m_HeadRestGeometry.CouchTop + m_HeadRestGeometry.CouchThickness + 2.0);
    }
    direction.SetIdentity();
    for (unsigned int i = 0; i < 3; ++i)
    {
      const double a = lo[i];
      double       b = hi[i];
      if (i == 2)
      {
        b = std::min(b, m_VaultCutHeight);
        if (b <= a)
        {
          cfThrowMacro("vault cut height: " << m_VaultCutHeight << " mm leaves nothing of the head to scan");
        }
      }
      const double n = std::floor((b - a) / m_Spacing[i]) + 1.0;
      size[i] = static_cast<itk::SizeValueType>(n);
      origin[i] = 0.5 * (a + b) - 0.5 * (n - 1.0) * m_Spacing[i];
    }
  }
  else if (std::isfinite(m_VaultCutHeight))
  {
    // Axial (or nearly): the volume ends at the cut; oblique volumes are padded instead.
    for (unsigned int axis = 0; axis < 3; ++axis)
    {
      const double cz = direction(2, axis);
      if (std::abs(cz) > 0.999 && size[axis] > 0)
      {
        const double z0 = origin[2], dz = cz * m_Spacing[axis];
        if (dz > 0)
        {
          const double n = std::floor((m_VaultCutHeight - z0) / dz) + 1.0;
          size[axis] = static_cast<itk::SizeValueType>(Clamp(n, 0.0, static_cast<double>(size[axis])));
        }
        if (size[axis] == 0)
        {
          cfThrowMacro("vault cut height: " << m_VaultCutHeight << " mm is below the whole field of view");
        }
      }
    }
  }
  OutputImageRegionType region;
  region.SetSize(size);
  out->SetLargestPossibleRegion(region);
  out->SetSpacing(m_Spacing);
  out->SetOrigin(origin);
  out->SetDirection(direction);
}

void
HeadPhantomImageSource::BeforeThreadedGenerateData()
{
  if (!m_Subject)
  {
    m_Subject = std::make_unique<HeadPhantomSubject>(this->MakeSubject());
  }
  m_Subject->PrepareInverse();
  m_Fillings.clear();
  if (m_MetalArtifacts)
  {
    // Occlusal fillings in the upper left and lower right first molars.
    const auto & a = HeadAnatomy::Instance();
    for (const auto & t : a.GetUpperTeeth())
    {
      if (t.Semi.x() > 4.5 && t.Center.x() > 0.0)
      {
        m_Fillings.push_back(m_HeadPose.ToScanner(m_Subject->Map(t.Center + Eigen::Vector3d(0.0, 0.0, -2.5))));
      }
    }
    for (const auto & t : a.GetLowerTeeth())
    {
      if (t.Semi.x() > 4.5 && t.Center.x() < 0.0)
      {
        m_Fillings.push_back(m_HeadPose.ToScanner(m_Subject->MapMandible(t.Center + Eigen::Vector3d(0.0, 0.0, 2.5))));
      }
    }
  }
}

void
HeadPhantomImageSource::AfterThreadedGenerateData()
{
  m_Subject.reset();
}

namespace
{
// Voxels are filled in blocks aligned to the largest possible region (not to the requested piece), so that
// every voxel sees the same classification whatever the split into work units: the output is identical at
// any thread count. A block is classified once by the fields at its centre and a Lipschitz bound.
constexpr itk::IndexValueType kTopBlock = 16;
constexpr itk::IndexValueType kLeafBlock = 2;
// Bound on |grad| of the canonical fields with respect to subject millimetres, times the smallest scale:
// the fields are distance-like (|grad| <= ~1.3 with the thickness blend), phi^-1 stretches by at most
// 1 / (1 - 0.4). Checked against the voxel-by-voxel evaluation by the tests.
constexpr double kLipschitz = 2.5;
// The same for HeadAnatomy::SkinLayerDepth: HeadAnatomy::SkinLayerDepthSlope times phi^-1's stretch.
constexpr double kLayerLipschitz = HeadAnatomy::SkinLayerDepthSlope / (1.0 - 0.4);

struct BlockFiller
{
  using ImageType = HeadPhantomImageSource::OutputImageType;
  using RegionType = ImageType::RegionType;
  using IndexType = ImageType::IndexType;

  using HeadRestGeometry = HeadPhantomImageSource::HeadRestGeometry;

  const HeadPhantomSubject *           Subject;
  const std::vector<Eigen::Vector3d> * Fillings;
  Eigen::Matrix3d                      IndexToPoint; // anatomical frame: pose^-1 * direction * spacing
  Eigen::Vector3d                      Origin;
  // With a pose, the scanner frame's (the volume's) geometry; the cut, the fillings and the head-rest live there.
  bool                     Posed{ false };
  Eigen::Matrix3d          ScannerIndexToPoint;
  Eigen::Vector3d          ScannerOrigin;
  const HeadRestGeometry * Scene{ nullptr };  // head-rest and couch, when on
  double                   SceneWidth{ 1.0 }; // their ramp half-width, scanner mm
  double                   Width;
  double                   BoundPerMillimetre;      // canonical field change per subject mm
  double                   LayerBoundPerMillimetre; // the same for HeadAnatomy::SkinLayerDepth
  double                   NoiseSigma;
  std::uint64_t            NoiseKey;
  double                   Cut;
  IndexType                LargestIndex;
  itk::IndexValueType      LargestSize[3];
  IndexType                RegionLo, RegionHi; // requested piece, [lo, hi)
  short *                  Buffer;
  IndexType                BufferIndex;
  itk::OffsetValueType     BufferStride[3];

  Eigen::Vector3d
  Point(double i, double j, double k) const
  {
    return Origin + IndexToPoint * Eigen::Vector3d(i, j, k);
  }
  Eigen::Vector3d
  ScannerPoint(double i, double j, double k) const
  {
    return ScannerOrigin + ScannerIndexToPoint * Eigen::Vector3d(i, j, k);
  }

  // [lo, hi) in image indices, clipped to the largest region; flags inherited from the enclosing block.
  void
  Fill(const itk::IndexValueType lo[3], const itk::IndexValueType hi[3], bool air, bool skinInside, bool boneFar,
       bool sceneFar) const
  {
    for (int d = 0; d < 3; ++d)
    {
      if (hi[d] <= RegionLo[d] || lo[d] >= RegionHi[d])
      {
        return;
      }
    }
    if (!sceneFar)
    {
      // Head-rest and couch: exact distances (Lipschitz 1) in the scanner frame; a block that may meet their ramp
      // evaluates them at every voxel (cheap), whatever the head's classification.
      const Eigen::Vector3d cs =
        this->ScannerPoint(0.5 * (lo[0] + hi[0] - 1), 0.5 * (lo[1] + hi[1] - 1), 0.5 * (lo[2] + hi[2] - 1));
      const double radius =
        0.5 * (IndexToPoint * Eigen::Vector3d(hi[0] - lo[0] - 1, hi[1] - lo[1] - 1, hi[2] - lo[2] - 1)).norm();
      sceneFar = std::min(Scene->HeadRestDistance(cs), Scene->CouchDistance(cs)) - radius > SceneWidth &&
                 Scene->ClipFree(cs, radius);
    }
    if (!air && !(skinInside && boneFar))
    {
      const Eigen::Vector3d c =
        this->Point(0.5 * (lo[0] + hi[0] - 1), 0.5 * (lo[1] + hi[1] - 1), 0.5 * (lo[2] + hi[2] - 1));
      const double radius =
        0.5 * (IndexToPoint * Eigen::Vector3d(hi[0] - lo[0] - 1, hi[1] - lo[1] - 1, hi[2] - lo[2] - 1)).norm();
      const double margin = BoundPerMillimetre * radius;
      double       ds = 0.0, db = 0.0;
      if (Subject->ClassificationFields(c, skinInside ? nullptr : &ds, boneFar ? nullptr : &db))
      {
        air = !skinInside && ds > 1.5 * Width + 0.5 + margin;
        // Deep enough that neither the skin's ramp nor the layers under the skin (fat, cartilage) depend on the skin
        // field: the layers' depth at the centre, with its own bound.
        if (!skinInside && ds < -Width - margin)
        {
          Eigen::Vector3d x;
          skinInside = Subject->InverseMap(c, x) && ds + HeadAnatomy::Instance().SkinLayerDepth(x, Width) <
                                                      -margin - LayerBoundPerMillimetre * radius;
        }
        boneFar = boneFar || db > Width + margin;
      }
    }
    const bool leaf = air || (skinInside && boneFar) ||
                      (hi[0] - lo[0] <= kLeafBlock && hi[1] - lo[1] <= kLeafBlock && hi[2] - lo[2] <= kLeafBlock);
    if (!leaf)
    {
      itk::IndexValueType mid[3];
      for (int d = 0; d < 3; ++d)
      {
        mid[d] = hi[d] - lo[d] > kLeafBlock ? lo[d] + (hi[d] - lo[d] + 1) / 2 : hi[d];
      }
      for (int c = 0; c < 8; ++c)
      {
        itk::IndexValueType l[3], h[3];
        bool                empty = false;
        for (int d = 0; d < 3; ++d)
        {
          const bool upper = (c >> d) & 1;
          l[d] = upper ? mid[d] : lo[d];
          h[d] = upper ? hi[d] : mid[d];
          empty = empty || l[d] >= h[d];
        }
        if (!empty)
        {
          this->Fill(l, h, false, skinInside, boneFar, sceneFar);
        }
      }
      return;
    }
    for (itk::IndexValueType k = std::max(lo[2], RegionLo[2]); k < std::min(hi[2], RegionHi[2]); ++k)
    {
      for (itk::IndexValueType j = std::max(lo[1], RegionLo[1]); j < std::min(hi[1], RegionHi[1]); ++j)
      {
        const itk::IndexValueType i0 = std::max(lo[0], RegionLo[0]), i1 = std::min(hi[0], RegionHi[0]);
        short * out = Buffer + (i0 - BufferIndex[0]) * BufferStride[0] + (j - BufferIndex[1]) * BufferStride[1] +
                      (k - BufferIndex[2]) * BufferStride[2];
        const std::uint64_t base =
          static_cast<std::uint64_t>((j - LargestIndex[1]) * LargestSize[0] +
                                     (k - LargestIndex[2]) * LargestSize[0] * LargestSize[1] - LargestIndex[0]);
        // Box-Muller gives two independent normals per pair of uniforms: voxels 2m and 2m+1 (linear index in
        // the largest region) share one pair, which halves the cost of the noise.
        std::uint64_t pair = ~std::uint64_t{ 0 };
        double        normal[2] = { 0.0, 0.0 };
        for (itk::IndexValueType i = i0; i < i1; ++i, ++out)
        {
          const double          fi = static_cast<double>(i), fj = static_cast<double>(j), fk = static_cast<double>(k);
          const Eigen::Vector3d y = this->Point(fi, fj, fk);
          const Eigen::Vector3d ys = Posed ? this->ScannerPoint(fi, fj, fk) : y;
          if (ys.z() > Cut)
          {
            *out = HeadPhantomImageSource::PaddingValue;
            continue;
          }
          double v = air ? HeadAnatomy::AirHU : Subject->Value(y, Width, skinInside, boneFar);
          if (!sceneFar)
          {
            v = Scene->Apply(ys, v, SceneWidth);
          }
          this->Artifacts(ys, v);
          if (NoiseSigma > 0.0)
          {
            const std::uint64_t linear = base + static_cast<std::uint64_t>(i);
            if ((linear >> 1) != pair)
            {
              pair = linear >> 1;
              const double r = std::sqrt(-2.0 * std::log(Uniform(Hash(NoiseKey, pair, 0))));
              const double a = 6.283185307179586 * Uniform(Hash(NoiseKey, pair, 1));
              normal[0] = r * std::cos(a);
              normal[1] = r * std::sin(a);
            }
            v += NoiseSigma * normal[linear & 1];
          }
          // std::lround (half away from zero) without the library call.
          const double c = Clamp(v, -1024.0, 3071.0);
          *out = static_cast<short>(c >= 0.0 ? static_cast<int>(c + 0.5) : -static_cast<int>(0.5 - c));
        }
      }
    }
  }

  void
  Artifacts(const Eigen::Vector3d & y, double & v) const
  {
    for (const auto & f : *Fillings)
    {
      const Eigen::Vector3d d = y - f;
      const double          r = d.norm();
      if (r < 3.0)
      {
        // Amalgam attenuates far beyond the scale: all but the filling's partial-volume rim saturates at MetalHU.
        v = std::max(v, Mix(v, 4.0 * HeadAnatomy::MetalHU, Clamp(0.5 - (r - 2.2) / (2.0 * Width), 0.0, 1.0)));
      }
      if (std::abs(d.z()) < 8.0)
      {
        const double rp = std::hypot(d.x(), d.y());
        const double ang = std::atan2(d.y(), d.x());
        v += 700.0 * (1.0 - SmoothStep(2.0, 8.0, std::abs(d.z()))) * std::exp(-rp / 70.0) * std::cos(14.0 * ang) *
             SmoothStep(2.5, 6.0, rp);
      }
    }
    if (Fillings->size() == 2)
    {
      // Beam hardening: a dark band between the two fillings.
      const Eigen::Vector3d a = (*Fillings)[0], b = (*Fillings)[1];
      const Eigen::Vector3d ab = b - a;
      const double          t = Clamp((y - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      const double          dl = (y - a - t * ab).norm();
      if (dl < 12.0)
      {
        v -= 500.0 * std::exp(-dl * dl / 18.0);
      }
    }
  }
};
} // namespace

void
HeadPhantomImageSource::DynamicThreadedGenerateData(const OutputImageRegionType & region)
{
  OutputImageType *             out = this->GetOutput();
  const OutputImageRegionType & largest = out->GetLargestPossibleRegion();
  const OutputImageRegionType & buffered = out->GetBufferedRegion();
  itk::TotalProgressReporter    progress(this, largest.GetNumberOfPixels());
  const HeadPhantomSubject &    subject = *m_Subject;

  const double maxSpacing = std::max({ m_Spacing[0], m_Spacing[1], m_Spacing[2] });
  const double minScale = subject.GetScale().minCoeff();
  BlockFiller  f;
  f.Subject = &subject;
  f.Fillings = &m_Fillings;
  // The ramp is defined in canonical millimetres; one subject voxel must fit in it.
  f.Width = (m_PartialVolumeWidth > 0.0 ? m_PartialVolumeWidth : maxSpacing) / minScale;
  f.BoundPerMillimetre = kLipschitz / minScale;
  f.LayerBoundPerMillimetre = kLayerLipschitz / minScale;
  f.NoiseSigma = m_NoiseSigma;
  f.NoiseKey =
    m_NoiseSeed != 0 ? m_NoiseSeed : Hash(m_Seed + 0x5eedULL, m_HasLatentVector ? 0xFFFFFFFFULL : m_SubjectIndex, 7);
  f.Cut = m_VaultCutHeight;
  const auto & D = out->GetDirection();
  const auto   o = out->GetOrigin();
  for (int r = 0; r < 3; ++r)
  {
    f.Origin[r] = o[r];
    for (int c = 0; c < 3; ++c)
    {
      f.IndexToPoint(r, c) = D(r, c) * m_Spacing[c];
    }
  }
  if (!m_HeadPose.IsIdentity())
  {
    // Each voxel's scanner point is mapped back to the anatomical frame: anatomical = R^T (scanner - t).
    const Eigen::Matrix3d Rt = m_HeadPose.Rotation().transpose();
    f.Posed = true;
    f.ScannerOrigin = f.Origin;
    f.ScannerIndexToPoint = f.IndexToPoint;
    f.Origin = Rt * (f.ScannerOrigin - m_HeadPose.Translation);
    f.IndexToPoint = Rt * f.ScannerIndexToPoint;
  }
  else
  {
    f.ScannerOrigin = f.Origin;
    f.ScannerIndexToPoint = f.IndexToPoint;
  }
  if (m_HeadRest)
  {
    f.Scene = &m_HeadRestGeometry;
    f.SceneWidth = m_PartialVolumeWidth > 0.0 ? m_PartialVolumeWidth : maxSpacing;
  }
  f.LargestIndex = largest.GetIndex();
  f.Buffer = out->GetBufferPointer();
  f.BufferIndex = buffered.GetIndex();
  f.BufferStride[0] = 1;
  f.BufferStride[1] = static_cast<itk::OffsetValueType>(buffered.GetSize(0));
  f.BufferStride[2] = f.BufferStride[1] * static_cast<itk::OffsetValueType>(buffered.GetSize(1));
  for (int d = 0; d < 3; ++d)
  {
    f.LargestSize[d] = static_cast<itk::IndexValueType>(largest.GetSize(d));
    f.RegionLo[d] = region.GetIndex(d);
    f.RegionHi[d] = region.GetIndex(d) + static_cast<itk::IndexValueType>(region.GetSize(d));
  }
  // The linear index in the largest region keys the noise (independent of the split).
  f.LargestIndex[0] = largest.GetIndex(0);

  // Top-level blocks on the grid of the largest region that meet the requested piece.
  itk::IndexValueType first[3], last[3];
  for (int d = 0; d < 3; ++d)
  {
    first[d] = largest.GetIndex(d) + (f.RegionLo[d] - largest.GetIndex(d)) / kTopBlock * kTopBlock;
    last[d] = f.RegionHi[d];
  }
  const itk::IndexValueType end[3] = { largest.GetIndex(0) + f.LargestSize[0],
                                       largest.GetIndex(1) + f.LargestSize[1],
                                       largest.GetIndex(2) + f.LargestSize[2] };
  for (itk::IndexValueType k = first[2]; k < last[2]; k += kTopBlock)
  {
    for (itk::IndexValueType j = first[1]; j < last[1]; j += kTopBlock)
    {
      for (itk::IndexValueType i = first[0]; i < last[0]; i += kTopBlock)
      {
        const itk::IndexValueType lo[3] = { i, j, k };
        const itk::IndexValueType hi[3] = { std::min(i + kTopBlock, end[0]),
                                            std::min(j + kTopBlock, end[1]),
                                            std::min(k + kTopBlock, end[2]) };
        f.Fill(lo, hi, false, false, false, f.Scene == nullptr);
        itk::SizeValueType n = 1;
        for (int d = 0; d < 3; ++d)
        {
          n *= static_cast<itk::SizeValueType>(std::min(hi[d], f.RegionHi[d]) - std::max(lo[d], f.RegionLo[d]));
        }
        progress.Completed(n);
      }
    }
  }
}

HeadPhantomImageSource::HeadRestGeometry
HeadPhantomImageSource::PlaceHeadRest(const HeadPhantomSubject & subject) const
{
  // The posterior profile of the posed head: for the columns (x, z) of the field of view, the largest y where the skin
  // of the head (above HeadRestSupportLevel in the anatomical frame: the occiput, not the neck) is; the patient lies
  // supine, +y down. Sphere tracing along -y with the skin field's Lipschitz bound, then bisection. The neck, rigid
  // with the head, may reach beyond the trough with a large forward tilt: the rendering clips it there.
  Eigen::Vector3d lo, hi;
  HeadBox(subject.GetScale(), lo, hi);
  Eigen::Vector3d slo = Eigen::Vector3d::Constant(1e300), shi = Eigen::Vector3d::Constant(-1e300);
  for (int c = 0; c < 8; ++c)
  {
    const Eigen::Vector3d p = m_HeadPose.ToScanner(
      Eigen::Vector3d((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z()));
    slo = slo.cwiseMin(p);
    shi = shi.cwiseMax(p);
  }
  const double    start = shi.y();
  const double    lipschitz = kLipschitz / subject.GetScale().minCoeff();
  Eigen::Vector3d headLo = lo;
  headLo.z() = HeadRestSupportLevel * subject.GetScale().z();
  auto field = [&](double x, double y, double z) {
    const Eigen::Vector3d a = m_HeadPose.ToAnatomical(Eigen::Vector3d(x, y, z));
    const double          outside = BoxLowerBound(a, headLo, hi);
    return outside > 0.0 ? lipschitz * outside + 1.0 : subject.SkinField(a);
  };
  auto profile = [&](double x, double z) {
    double y = start, previous = y;
    while (y > slo.y())
    {
      const double f = field(x, y, z);
      if (f < 0.0)
      {
        double a = previous, b = y; // outside at a, inside at b
        for (int it = 0; it < 16; ++it)
        {
          const double m = 0.5 * (a + b);
          (field(x, m, z) < 0.0 ? b : a) = m;
        }
        return b;
      }
      previous = y;
      y -= std::max(0.5, f / lipschitz);
    }
    return -1e300;
  };
  // Coarse columns every 4 mm (in parallel; each column is independent, so the result does not depend on threads),
  // then the deepest one refined every 0.5 mm.
  constexpr double    coarse = 4.0, fine = 0.5;
  const int           nx = static_cast<int>(std::floor((shi.x() - slo.x()) / coarse)) + 1;
  const int           nz = static_cast<int>(std::floor((shi.z() - slo.z()) / coarse)) + 1;
  std::vector<double> depth(static_cast<size_t>(nx) * nz);
  itk::MultiThreaderBase::New()->ParallelizeArray(
    0,
    static_cast<itk::SizeValueType>(nz),
    [&](itk::SizeValueType k) {
      for (int i = 0; i < nx; ++i)
      {
        depth[i + static_cast<size_t>(nx) * k] = profile(slo.x() + coarse * i, slo.z() + coarse * k);
      }
    },
    nullptr);
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < nz; ++k)
  {
    for (int i = 0; i < nx; ++i)
    {
      const double y = depth[i + static_cast<size_t>(nx) * k];
      if (y > -1e299)
      {
        points.emplace_back(slo.x() + coarse * i, y, slo.z() + coarse * k);
      }
    }
  }
  if (points.empty())
  {
    cfThrowMacro("head-rest: no skin found in the field of view");
  }
  auto deepest = [&points]() {
    return *std::max_element(
      points.begin(), points.end(), [](const Eigen::Vector3d & a, const Eigen::Vector3d & b) { return a.y() < b.y(); });
  };
  const Eigen::Vector3d c0 = deepest();
  for (double dz = -coarse; dz <= coarse; dz += fine)
  {
    for (double dx = -coarse; dx <= coarse; dx += fine)
    {
      const double y = profile(c0.x() + dx, c0.z() + dz);
      if (y > -1e299)
      {
        points.emplace_back(c0.x() + dx, y, c0.z() + dz);
      }
    }
  }
  HeadRestGeometry g;
  g.Contact = deepest();
  g.InnerRadius = HeadRestInnerRadius;
  g.Thickness = HeadRestThickness;
  g.HalfAngle = HeadRestHalfAngleDegrees * 3.14159265358979323846 / 180.0;
  g.CouchThickness = CouchThickness;
  g.AxisX = g.Contact.x();
  // The axis as low (large y) as the skin allows: every profile point within the trough's arc ends at most
  // HeadRestPressDepth outside the inner surface, the deepest ones exactly.
  const double reach = HeadRestInnerRadius + HeadRestPressDepth;
  g.AxisY = -1e300;
  for (const auto & p : points)
  {
    const double dx = p.x() - g.AxisX;
    if (std::abs(dx) <= reach * std::sin(g.HalfAngle))
    {
      g.AxisY = std::max(g.AxisY, p.y() - std::sqrt(reach * reach - dx * dx));
    }
  }
  g.CouchTop = g.AxisY + HeadRestInnerRadius + HeadRestThickness + HeadRestCouchGap;
  return g;
}

void
HeadPhantomImageSource::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Seed: " << m_Seed << '\n';
  os << indent << "SubjectIndex: " << m_SubjectIndex << '\n';
  os << indent << "HasLatentVector: " << m_HasLatentVector << '\n';
  if (m_HasLatentVector)
  {
    os << indent << "LatentVector: " << m_LatentVector.transpose() << '\n';
  }
  os << indent << "Spacing: " << m_Spacing << '\n';
  os << indent << "AutomaticFieldOfView: " << m_AutomaticFieldOfView << '\n';
  os << indent << "Size: " << m_Size << '\n';
  os << indent << "Origin: " << m_Origin << '\n';
  os << indent << "Direction: " << m_Direction << '\n';
  os << indent << "PartialVolumeWidth: " << m_PartialVolumeWidth << '\n';
  os << indent << "NoiseSigma: " << m_NoiseSigma << '\n';
  os << indent << "NoiseSeed: " << m_NoiseSeed << '\n';
  os << indent << "VaultCutHeight: " << m_VaultCutHeight << '\n';
  os << indent << "MetalArtifacts: " << m_MetalArtifacts << '\n';
  os << indent << "HeadRotationDegrees: " << m_HeadPose.RotationDegrees.transpose() << '\n';
  os << indent << "HeadTranslation: " << m_HeadPose.Translation.transpose() << '\n';
  os << indent << "Vertebrae: " << m_Vertebrae << '\n';
  os << indent << "HeadRest: " << m_HeadRest << '\n';
}
} // namespace cf
