#ifndef cfMandibleSeparationImageFilter_hxx
#define cfMandibleSeparationImageFilter_hxx

#include "cfMandibleSeparationImageFilter.h"

#include "cfMacro.h"
#include "cfVoxelConnectivity.h"

#include "itkBinaryBallStructuringElement.h"
#include "itkBinaryErodeImageFilter.h"

#include <Eigen/Core>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace cf
{
namespace detail
{
/** Index-space (relative to a corner voxel) to physical-space map of an image. */
struct VoxelToPhysical
{
  Eigen::Matrix3d Matrix;
  Eigen::Vector3d Origin;
  Eigen::Vector3d
  operator()(double i, double j, double k) const
  {
    return Origin + Matrix * Eigen::Vector3d(i, j, k);
  }
};

template <typename TImage>
VoxelToPhysical
MakeVoxelToPhysical(const TImage * image, const typename TImage::IndexType & corner)
{
  VoxelToPhysical m;
  for (unsigned r = 0; r < 3; ++r)
  {
    for (unsigned c = 0; c < 3; ++c)
    {
      m.Matrix(r, c) = image->GetDirection()(r, c) * image->GetSpacing()[c];
    }
  }
  typename TImage::PointType p;
  image->TransformIndexToPhysicalPoint(corner, p);
  m.Origin = Eigen::Vector3d(p[0], p[1], p[2]);
  return m;
}
} // namespace detail

template <typename TInputImage>
MandibleSeparationImageFilter<TInputImage>::MandibleSeparationImageFilter()
{
  this->SetNumberOfRequiredInputs(1);
  m_PlaneOrigin.Fill(0.0);
  m_PlaneNormal.Fill(0.0);
  m_PlaneNormal[2] = -1.0;
}

template <typename TInputImage>
void
MandibleSeparationImageFilter<TInputImage>::SetMandibleSeeds(const PointListType & seeds)
{
  if (seeds != m_MandibleSeeds)
  {
    m_MandibleSeeds = seeds;
    this->Modified();
  }
}

template <typename TInputImage>
const char *
MandibleSeparationImageFilter<TInputImage>::SeparationTypeName(SeparationType t)
{
  switch (t)
  {
    case SeparationType::NoBone:
      return "no bone";
    case SeparationType::Disconnected:
      return "disconnected at the bone threshold";
    case SeparationType::Eroded:
      return "separated after erosion";
    case SeparationType::CuttingPlane:
      return "cutting plane";
    case SeparationType::NotSeparated:
    default:
      return "not separated";
  }
}

template <typename TInputImage>
void
MandibleSeparationImageFilter<TInputImage>::GenerateInputRequestedRegion()
{
  Superclass::GenerateInputRequestedRegion();
  if (auto * input = const_cast<TInputImage *>(this->GetInput()))
  {
    input->SetRequestedRegionToLargestPossibleRegion();
  }
}

template <typename TInputImage>
void
MandibleSeparationImageFilter<TInputImage>::EnlargeOutputRequestedRegion(itk::DataObject * output)
{
  output->SetRequestedRegionToLargestPossibleRegion();
}

template <typename TInputImage>
void
MandibleSeparationImageFilter<TInputImage>::GenerateData()
{
  const TInputImage * input = this->GetInput();
  if (!std::isfinite(m_BoneThreshold))
  {
    cfThrowMacro("bone threshold: not a finite number");
  }
  if (m_Method == MethodType::CuttingPlane && !(m_PlaneNormal.GetNorm() > 0.0))
  {
    cfThrowMacro("mandible cutting plane: the normal " << m_PlaneNormal << " has no direction");
  }
  OutputImageType * output = this->GetOutput();
  output->SetBufferedRegion(output->GetRequestedRegion());
  output->Allocate();
  const auto  region = output->GetBufferedRegion();
  const auto  size = region.GetSize();
  VoxelVolume vol{
    output->GetBufferPointer(),
    { { static_cast<std::int64_t>(size[0]), static_cast<std::int64_t>(size[1]), static_cast<std::int64_t>(size[2]) } }
  };
  const auto   n = vol.NumberOfVoxels();
  const auto * in = input->GetBufferPointer();
  auto *       d = vol.Data;
  for (std::int64_t i = 0; i < n; ++i)
  {
    d[i] = static_cast<double>(in[i]) >= m_BoneThreshold ? 1 : 0;
  }
  m_ErosionRadiusUsed = 0;
  m_NumberOfCraniumVoxels = 0;
  m_NumberOfMandibleVoxels = 0;
  m_NumberOfOtherBoneVoxels = 0;
  this->UpdateProgress(0.05f);

  // States in the output buffer: 0 none, 1 cranium, 2 mandible, 4 bone not yet assigned, 5 largest component.
  auto components = FindComponents(vol, 1, 4, VoxelConnectivity::Full);
  this->UpdateProgress(0.3f);
  const auto toPhysical = detail::MakeVoxelToPhysical(input, region.GetIndex());

  auto finish = [&](SeparationType how) {
    m_SeparationMethod = how;
    // The other large components stay, as other bone: a pipeline that knows the head's shape may find the jaw (or a
    // vertebra to leave out) among them.
    for (size_t c = 1; c < components.size(); ++c)
    {
      const auto & part = components[c];
      if (static_cast<double>(part.Size) < m_MinimumOtherBoneFraction * static_cast<double>(components.front().Size))
      {
        break; // sorted by size
      }
      if (d[part.Seed] == 4)
      {
        FloodFill(vol, { part.Seed }, 4, OtherBoneLabel, VoxelConnectivity::Full);
      }
    }
    for (std::int64_t i = 0; i < n; ++i)
    {
      d[i] = d[i] == 5 ? CraniumLabel : (d[i] == 4 ? 0 : d[i]);
      m_NumberOfCraniumVoxels += d[i] == CraniumLabel;
      m_NumberOfMandibleVoxels += d[i] == MandibleLabel;
      m_NumberOfOtherBoneVoxels += d[i] == OtherBoneLabel;
    }
    this->UpdateProgress(1.0f);
  };
  if (components.empty())
  {
    finish(SeparationType::NoBone);
    return;
  }

  // Picks the mandible among `parts` (of `v`, whose voxel (0,0,0) maps by `map`), or returns -1.
  auto chooseMandible =
    [this](VoxelVolume & v, const std::vector<VoxelComponent> & parts, const detail::VoxelToPhysical & map) -> int {
    const auto & main = parts.front();
    const auto   c0 = map(main.Centroid[0], main.Centroid[1], main.Centroid[2]);
    for (size_t c = 1; c < parts.size(); ++c)
    {
      const auto & part = parts[c];
      if (static_cast<double>(part.Size) < m_MinimumMandibleFraction * static_cast<double>(main.Size))
      {
        break; // sorted by size: the rest are smaller
      }
      if (m_MandibleSeeds.empty())
      {
        const auto ci = map(part.Centroid[0], part.Centroid[1], part.Centroid[2]);
        if (ci[2] < c0[2] && ci[1] < c0[1]) // inferior (−S) and anterior (−P) in LPS
        {
          return static_cast<int>(c);
        }
        continue;
      }
      // A seed within one voxel of the component selects it.
      FloodFill(v, { part.Seed }, 4, 6, VoxelConnectivity::Full);
      const Eigen::Matrix3d inverse = map.Matrix.inverse();
      bool                  hit = false;
      for (const auto & s : m_MandibleSeeds)
      {
        const Eigen::Vector3d ijk = inverse * (Eigen::Vector3d(s[0], s[1], s[2]) - map.Origin);
        for (int dk = -1; dk <= 1 && !hit; ++dk)
          for (int dj = -1; dj <= 1 && !hit; ++dj)
            for (int di = -1; di <= 1 && !hit; ++di)
            {
              const std::int64_t i = std::lround(ijk[0]) + di, j = std::lround(ijk[1]) + dj,
                                 k = std::lround(ijk[2]) + dk;
              hit = i >= 0 && j >= 0 && k >= 0 && i < v.Size[0] && j < v.Size[1] && k < v.Size[2] &&
                    v.Data[VoxelIndex(v, i, j, k)] == 6;
            }
      }
      FloodFill(v, { part.Seed }, 6, 4, VoxelConnectivity::Full);
      if (hit)
      {
        return static_cast<int>(c);
      }
    }
    return -1;
  };

  if (m_Method == MethodType::CuttingPlane)
  {
    FloodFill(vol, { components.front().Seed }, 4, 5, VoxelConnectivity::Full);
    const Eigen::Vector3d o(m_PlaneOrigin[0], m_PlaneOrigin[1], m_PlaneOrigin[2]);
    const Eigen::Vector3d normal(m_PlaneNormal[0], m_PlaneNormal[1], m_PlaneNormal[2]);
    for (std::int64_t k = 0; k < vol.Size[2]; ++k)
      for (std::int64_t j = 0; j < vol.Size[1]; ++j)
        for (std::int64_t i = 0; i < vol.Size[0]; ++i)
        {
          auto & v = d[VoxelIndex(vol, i, j, k)];
          if (v == 5 && (toPhysical(i, j, k) - o).dot(normal) > 0)
          {
            v = MandibleLabel;
          }
        }
    finish(SeparationType::CuttingPlane);
    return;
  }

  const int direct = chooseMandible(vol, components, toPhysical);
  if (direct > 0)
  {
    FloodFill(vol, { components.front().Seed }, 4, 5, VoxelConnectivity::Full);
    FloodFill(vol, { components[direct].Seed }, 4, MandibleLabel, VoxelConnectivity::Full);
    finish(SeparationType::Disconnected);
    return;
  }

  // Erosion on the largest component's bounding box only (plus a margin), to spare time and memory.
  const auto & main = components.front();
  FloodFill(vol, { main.Seed }, 4, 5, VoxelConnectivity::Full);
  const std::int64_t          margin = static_cast<std::int64_t>(m_MaximumErosionRadius) + 1;
  std::array<std::int64_t, 3> lo, hi;
  OutputImageType::RegionType cropRegion;
  for (int a = 0; a < 3; ++a)
  {
    lo[a] = std::max<std::int64_t>(0, main.Bounds[2 * a] - margin);
    hi[a] = std::min<std::int64_t>(vol.Size[a] - 1, main.Bounds[2 * a + 1] + margin);
    cropRegion.SetIndex(a, region.GetIndex(a) + lo[a]);
    cropRegion.SetSize(a, static_cast<itk::SizeValueType>(hi[a] - lo[a] + 1));
  }
  auto crop = OutputImageType::New();
  crop->CopyInformation(output);
  crop->SetRegions(cropRegion);
  crop->Allocate();
  VoxelVolume cv{ crop->GetBufferPointer(), { { hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1 } } };
  for (std::int64_t k = 0; k < cv.Size[2]; ++k)
    for (std::int64_t j = 0; j < cv.Size[1]; ++j)
      for (std::int64_t i = 0; i < cv.Size[0]; ++i)
      {
        cv.Data[VoxelIndex(cv, i, j, k)] = d[VoxelIndex(vol, i + lo[0], j + lo[1], k + lo[2])] == 5 ? 1 : 0;
      }
  const auto cropToPhysical = detail::MakeVoxelToPhysical(input, cropRegion.GetIndex());

  using BallType = itk::BinaryBallStructuringElement<unsigned char, 3>;
  // With the position rule first; then, without seeds, the largest eroded-off part of mandible size is kept as other
  // bone (the rule assumes the head upright in the scanner's axes; a pipeline that knows the head's shape may find the
  // jaw in it).
  auto erodeAndSplit = [&](unsigned int r, bool byRule) -> bool {
    BallType ball;
    ball.SetRadius(r);
    ball.CreateStructuringElement();
    auto erode = itk::BinaryErodeImageFilter<OutputImageType, OutputImageType, BallType>::New();
    erode->SetInput(crop);
    erode->SetKernel(ball);
    erode->SetForegroundValue(1);
    erode->SetBackgroundValue(0);
    erode->Update();
    auto        eroded = erode->GetOutput();
    VoxelVolume ev{ eroded->GetBufferPointer(), cv.Size };
    auto        parts = FindComponents(ev, 1, 4, VoxelConnectivity::Full);
    if (parts.size() < 2)
    {
      return false;
    }
    const int m =
      byRule
        ? chooseMandible(ev, parts, cropToPhysical)
        : (static_cast<double>(parts[1].Size) >= m_MinimumMandibleFraction * static_cast<double>(parts[0].Size) ? 1
                                                                                                                : -1);
    if (m < 0)
    {
      return false;
    }
    // Cores 1 and 2; the rest of the original component (3) is grown into from the cores.
    FloodFill(ev, { parts.front().Seed }, 4, CraniumLabel, VoxelConnectivity::Full);
    FloodFill(ev, { parts[m].Seed }, 4, MandibleLabel, VoxelConnectivity::Full);
    const std::int64_t cn = cv.NumberOfVoxels();
    for (std::int64_t i = 0; i < cn; ++i)
    {
      auto & e = ev.Data[i];
      e = (cv.Data[i] == 1 && e != CraniumLabel && e != MandibleLabel) ? 3 : (cv.Data[i] == 1 ? e : 0);
    }
    GrowLabels(ev, { CraniumLabel, MandibleLabel }, 3, VoxelConnectivity::Full);
    // Grown back, a true mandible stays well below the cranium's size; a fragment that took over most of
    // the bone means the erosion cut the skull itself, not the jaw joint.
    std::int64_t grownCranium = 0, grownMandible = 0;
    for (std::int64_t i = 0; i < cn; ++i)
    {
      grownCranium += ev.Data[i] == CraniumLabel || ev.Data[i] == 3;
      grownMandible += ev.Data[i] == MandibleLabel;
    }
    if (static_cast<double>(grownMandible) > m_MaximumMandibleFraction * static_cast<double>(grownCranium))
    {
      return false;
    }
    for (std::int64_t k = 0; k < cv.Size[2]; ++k)
      for (std::int64_t j = 0; j < cv.Size[1]; ++j)
        for (std::int64_t i = 0; i < cv.Size[0]; ++i)
        {
          const auto e = ev.Data[VoxelIndex(cv, i, j, k)];
          if (e != 0)
          {
            d[VoxelIndex(vol, i + lo[0], j + lo[1], k + lo[2])] =
              e == 3 ? CraniumLabel : (e == MandibleLabel && !byRule ? OtherBoneLabel : e);
          }
        }
    m_ErosionRadiusUsed = r;
    return true;
  };
  for (unsigned int r = 1; r <= m_MaximumErosionRadius; ++r)
  {
    this->UpdateProgress(0.3f + 0.5f * static_cast<float>(r) / static_cast<float>(m_MaximumErosionRadius));
    if (erodeAndSplit(r, true))
    {
      finish(SeparationType::Eroded);
      return;
    }
  }
  for (unsigned int r = 1; r <= m_MaximumErosionRadius && m_MandibleSeeds.empty(); ++r)
  {
    if (erodeAndSplit(r, false))
    {
      break;
    }
  }
  finish(SeparationType::NotSeparated);
}

template <typename TInputImage>
void
MandibleSeparationImageFilter<TInputImage>::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "BoneThreshold: " << m_BoneThreshold << '\n';
  os << indent << "Method: " << (m_Method == MethodType::Automatic ? "Automatic" : "CuttingPlane") << '\n';
  os << indent << "MaximumErosionRadius: " << m_MaximumErosionRadius << '\n';
  os << indent << "MinimumMandibleFraction: " << m_MinimumMandibleFraction << '\n';
  os << indent << "MaximumMandibleFraction: " << m_MaximumMandibleFraction << '\n';
  os << indent << "MinimumOtherBoneFraction: " << m_MinimumOtherBoneFraction << '\n';
  os << indent << "MandibleSeeds: " << m_MandibleSeeds.size() << '\n';
  for (const auto & s : m_MandibleSeeds)
  {
    os << indent.GetNextIndent() << s << '\n';
  }
  os << indent << "PlaneOrigin: " << m_PlaneOrigin << '\n';
  os << indent << "PlaneNormal: " << m_PlaneNormal << '\n';
  os << indent << "SeparationMethod: " << SeparationTypeName(m_SeparationMethod) << '\n';
  os << indent << "ErosionRadiusUsed: " << m_ErosionRadiusUsed << '\n';
  os << indent << "NumberOfCraniumVoxels: " << m_NumberOfCraniumVoxels << '\n';
  os << indent << "NumberOfMandibleVoxels: " << m_NumberOfMandibleVoxels << '\n';
  os << indent << "NumberOfOtherBoneVoxels: " << m_NumberOfOtherBoneVoxels << '\n';
}
} // namespace cf

#endif
