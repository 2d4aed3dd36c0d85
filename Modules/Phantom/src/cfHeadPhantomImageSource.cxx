#include "cfHeadPhantomImageSource.h"

#include "cfMacro.h"
#include "cfPhantomMath.h"

#include "itkImageScanlineIterator.h"
#include "itkTotalProgressReporter.h"

#include <cmath>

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
  return m_HasLatentVector ? HeadPhantomSubject(m_LatentVector) : HeadPhantomSubject(m_Seed, m_SubjectIndex);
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
  if (m_AutomaticFieldOfView)
  {
    // The whole head of this subject, with a margin, axial.
    const Eigen::Vector3d s = this->MakeSubject().GetScale();
    const double          lo[3] = { -98.0, -134.0, -150.0 }, hi[3] = { 98.0, 124.0, 124.0 };
    direction.SetIdentity();
    for (unsigned int i = 0; i < 3; ++i)
    {
      double a = lo[i] * s[i] - 4.0;
      double b = hi[i] * s[i] + 4.0;
      if (i == 2)
      {
        a = lo[i]; // the neck is cut at a fixed height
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
  m_Subject = std::make_unique<HeadPhantomSubject>(this->MakeSubject());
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
        m_Fillings.push_back(m_Subject->Map(t.Center + Eigen::Vector3d(0.0, 0.0, -2.5)));
      }
    }
    for (const auto & t : a.GetLowerTeeth())
    {
      if (t.Semi.x() > 4.5 && t.Center.x() < 0.0)
      {
        m_Fillings.push_back(m_Subject->MapMandible(t.Center + Eigen::Vector3d(0.0, 0.0, 2.5)));
      }
    }
  }
}

void
HeadPhantomImageSource::AfterThreadedGenerateData()
{
  m_Subject.reset();
}

void
HeadPhantomImageSource::DynamicThreadedGenerateData(const OutputImageRegionType & region)
{
  OutputImageType *             out = this->GetOutput();
  const OutputImageRegionType & largest = out->GetLargestPossibleRegion();
  itk::TotalProgressReporter    progress(this, largest.GetNumberOfPixels());
  const HeadPhantomSubject &    subject = *m_Subject;

  const double maxSpacing = std::max({ m_Spacing[0], m_Spacing[1], m_Spacing[2] });
  const double minScale = subject.GetScale().minCoeff();
  // The ramp is defined in canonical millimetres; one subject voxel must fit in it.
  const double        width = (m_PartialVolumeWidth > 0.0 ? m_PartialVolumeWidth : maxSpacing) / minScale;
  const std::uint64_t noiseKey =
    m_NoiseSeed != 0 ? m_NoiseSeed : Hash(m_Seed + 0x5eedULL, m_HasLatentVector ? 0xFFFFFFFFULL : m_SubjectIndex, 7);

  const auto &    D = out->GetDirection();
  Eigen::Vector3d step;
  for (int r = 0; r < 3; ++r)
  {
    step[r] = D(r, 0) * m_Spacing[0];
  }
  // Sphere tracing through air: the skin field is (roughly) 1-Lipschitz in canonical mm, so a voxel whose
  // skin distance is D is followed by D / (L * |step|) voxels of pure air.
  const double stepCanonical = step.norm() * 1.6 / minScale;
  const double cut = m_VaultCutHeight;
  const auto   sz0 = static_cast<std::uint64_t>(largest.GetSize(0));
  const auto   sz1 = static_cast<std::uint64_t>(largest.GetSize(1));

  itk::ImageScanlineIterator<OutputImageType> it(out, region);
  while (!it.IsAtEnd())
  {
    const auto index = it.GetIndex();
    PointType  p0;
    out->TransformIndexToPhysicalPoint(index, p0);
    const Eigen::Vector3d y0(p0[0], p0[1], p0[2]);
    const std::uint64_t   base = static_cast<std::uint64_t>(index[0] - largest.GetIndex(0)) +
                               sz0 * (static_cast<std::uint64_t>(index[1] - largest.GetIndex(1)) +
                                      sz1 * static_cast<std::uint64_t>(index[2] - largest.GetIndex(2)));
    const itk::SizeValueType n = region.GetSize(0);
    itk::SizeValueType       skipUntil = 0;
    for (itk::SizeValueType i = 0; i < n; ++i, ++it)
    {
      const Eigen::Vector3d y = y0 + static_cast<double>(i) * step;
      double                v;
      if (y.z() > cut)
      {
        it.Set(PaddingValue);
        continue;
      }
      if (i < skipUntil)
      {
        v = HeadAnatomy::AirHU;
      }
      else
      {
        double ds = 0.0;
        v = subject.Value(y, width, &ds);
        if (ds > 1.5 * width + 1.0)
        {
          const double k = std::floor((ds - 1.5 * width - 1.0) / stepCanonical);
          skipUntil = i + 1 + static_cast<itk::SizeValueType>(std::max(k, 0.0));
        }
      }
      for (const auto & f : m_Fillings)
      {
        const Eigen::Vector3d d = y - f;
        const double          r = d.norm();
        if (r < 3.0)
        {
          v = std::max(v, Mix(v, HeadAnatomy::MetalHU, Clamp(0.5 - (r - 2.2) / (2.0 * width), 0.0, 1.0)));
        }
        if (std::abs(d.z()) < 8.0)
        {
          const double rp = std::hypot(d.x(), d.y());
          const double ang = std::atan2(d.y(), d.x());
          v += 700.0 * (1.0 - SmoothStep(2.0, 8.0, std::abs(d.z()))) * std::exp(-rp / 70.0) * std::cos(14.0 * ang) *
               SmoothStep(2.5, 6.0, rp);
        }
      }
      if (m_Fillings.size() == 2)
      {
        // Beam hardening: a dark band between the two fillings.
        const Eigen::Vector3d a = m_Fillings[0], b = m_Fillings[1];
        const Eigen::Vector3d ab = b - a;
        const double          t = Clamp((y - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        const double          dl = (y - a - t * ab).norm();
        if (dl < 12.0)
        {
          v -= 500.0 * std::exp(-dl * dl / 18.0);
        }
      }
      if (m_NoiseSigma > 0.0)
      {
        v += m_NoiseSigma * Normal(noiseKey, base + i, 0);
      }
      it.Set(static_cast<short>(std::lround(Clamp(v, -1024.0, 3071.0))));
    }
    progress.Completed(n);
    it.NextLine();
  }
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
}
} // namespace cf
