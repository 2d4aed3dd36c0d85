#ifndef cfOuterSkinGreyImageFilter_hxx
#define cfOuterSkinGreyImageFilter_hxx

#include "cfOuterSkinGreyImageFilter.h"

#include "cfMacro.h"
#include "cfVoxelConnectivity.h"

#include "itkSignedMaurerDistanceMapImageFilter.h"

#include <functional>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace cf
{
template <typename TInputImage>
OuterSkinGreyImageFilter<TInputImage>::OuterSkinGreyImageFilter()
{
  this->SetNumberOfRequiredInputs(1);
  // Overwriting the caller's CT must be asked for.
  this->InPlaceOff();
}

template <typename TInputImage>
void
OuterSkinGreyImageFilter<TInputImage>::GenerateInputRequestedRegion()
{
  Superclass::GenerateInputRequestedRegion();
  if (auto * input = const_cast<TInputImage *>(this->GetInput()))
  {
    input->SetRequestedRegionToLargestPossibleRegion();
  }
}

template <typename TInputImage>
void
OuterSkinGreyImageFilter<TInputImage>::EnlargeOutputRequestedRegion(itk::DataObject * output)
{
  // Connectivity is global: the whole volume is always produced.
  output->SetRequestedRegionToLargestPossibleRegion();
}

template <typename TInputImage>
void
OuterSkinGreyImageFilter<TInputImage>::GenerateData()
{
  static_assert(sizeof(PixelType) >= sizeof(std::uint8_t), "the mask must fit in the output's buffer");
  const double t = m_SkinThreshold;
  if (!std::isfinite(t))
  {
    cfThrowMacro("skin threshold: not a finite number");
  }
  if (!(m_OpeningRadius >= 0.0) || !std::isfinite(m_OpeningRadius))
  {
    cfThrowMacro("skin opening radius: " << m_OpeningRadius << " mm; must be zero or positive");
  }
  if (!(m_MaximumThinPartExtent >= 0.0))
  {
    cfThrowMacro("skin thin-part extent: " << m_MaximumThinPartExtent << " mm; must be zero or positive");
  }
  if (!(m_MaximumDistanceFromBone >= 0.0))
  {
    cfThrowMacro("skin reach from the bone: " << m_MaximumDistanceFromBone << " mm; must be zero or positive");
  }
  const TInputImage * input = this->GetInput();
  const auto          size = input->GetBufferedRegion().GetSize();
  const std::int64_t  n = static_cast<std::int64_t>(input->GetBufferedRegion().GetNumberOfPixels());
  // In place, the output shares the input's buffer: the mask needs its own bytes, and every input value is
  // read before its voxel is written. Otherwise the mask lives in the first bytes of the output's buffer.
  this->AllocateOutputs();
  OutputImageType *         output = this->GetOutput();
  const bool                inPlace = this->GetRunningInPlace();
  const PixelType *         in = input->GetBufferPointer();
  PixelType *               out = output->GetBufferPointer();
  std::vector<std::uint8_t> separateMask;
  if (inPlace)
  {
    separateMask.resize(static_cast<size_t>(n));
  }
  // unsigned char may alias any object, so the byte view and the pixel view of one buffer can coexist.
  auto *      maskBytes = inPlace ? separateMask.data() : reinterpret_cast<std::uint8_t *>(out);
  VoxelVolume vol{
    maskBytes,
    { { static_cast<std::int64_t>(size[0]), static_cast<std::int64_t>(size[1]), static_cast<std::int64_t>(size[2]) } }
  };
  // The bone's reach on a coarse grid (only when the opening's thin parts are to be judged by it).
  constexpr double cell = 4.0;
  const auto &     spacing = input->GetSpacing();
  const bool   judgeByBone = m_OpeningRadius > 0.0 && std::isfinite(m_BoneThreshold) && m_MaximumDistanceFromBone > 0.0;
  const double bone = m_BoneThreshold;
  std::int64_t coarseSize[3] = { 1, 1, 1 };
  std::vector<std::int64_t> cellOf[3];
  for (unsigned a = 0; a < 3; ++a)
  {
    coarseSize[a] =
      std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(static_cast<double>(size[a]) * spacing[a] / cell)));
    cellOf[a].resize(size[a]);
    for (itk::SizeValueType i = 0; i < size[a]; ++i)
    {
      cellOf[a][i] = std::min<std::int64_t>(coarseSize[a] - 1,
                                            static_cast<std::int64_t>(static_cast<double>(i) * spacing[a] / cell));
    }
  }
  std::vector<std::uint8_t> boneCells(
    judgeByBone ? static_cast<size_t>(coarseSize[0] * coarseSize[1] * coarseSize[2]) : 0, 0);
  bool   anyBone = false;
  double lo = std::numeric_limits<double>::max(), hi = std::numeric_limits<double>::lowest();
  for (std::int64_t i = 0; i < n; ++i)
  {
    const double v = static_cast<double>(in[i]);
    lo = std::min(lo, v);
    hi = std::max(hi, v);
    maskBytes[i] = v >= t ? 1 : 0;
    if (judgeByBone && v >= bone)
    {
      const std::int64_t x = i % vol.Size[0], y = (i / vol.Size[0]) % vol.Size[1], z = i / (vol.Size[0] * vol.Size[1]);
      boneCells[static_cast<size_t>(cellOf[0][x] + coarseSize[0] * (cellOf[1][y] + coarseSize[1] * cellOf[2][z]))] = 1;
      anyBone = true;
    }
  }
  ThinPartRule thinParts;
  if (m_OpeningRadius > 0.0 && m_MaximumThinPartExtent > 0.0 && m_MaximumDistanceFromBone > 0.0)
  {
    thinParts.TooLarge = [&spacing, limit = m_MaximumThinPartExtent](const VoxelComponent & c) {
      double d2 = 0.0;
      for (unsigned a = 0; a < 3; ++a)
      {
        const double e = static_cast<double>(c.Bounds[2 * a + 1] - c.Bounds[2 * a] + 1) * spacing[a];
        d2 += e * e;
      }
      return d2 > limit * limit;
    };
  }
  std::vector<float> cellDistance;
  if (anyBone)
  {
    using CoarseType = itk::Image<std::uint8_t, 3>;
    auto                 coarse = CoarseType::New();
    CoarseType::SizeType cs;
    for (unsigned a = 0; a < 3; ++a)
    {
      cs[a] = static_cast<itk::SizeValueType>(coarseSize[a]);
    }
    coarse->SetRegions(cs);
    coarse->SetSpacing(cell);
    coarse->Allocate();
    std::copy(boneCells.begin(), boneCells.end(), coarse->GetBufferPointer());
    auto distance = itk::SignedMaurerDistanceMapImageFilter<CoarseType, itk::Image<float, 3>>::New();
    distance->SetInput(coarse);
    distance->SetUseImageSpacing(true);
    distance->SetSquaredDistance(false);
    distance->SetInsideIsPositive(false);
    distance->Update();
    const float * dm = distance->GetOutput()->GetBufferPointer();
    cellDistance.assign(dm, dm + boneCells.size());
    // A voxel is anywhere in its cell: half the cell's diagonal is the typical error of the cell's distance.
    const double limit = m_MaximumDistanceFromBone + 0.5 * std::sqrt(3.0) * cell;
    // Near the volume's border the bone may lie outside the field of view: such voxels are never far.
    const std::array<double, 3> span{ { static_cast<double>(size[0] - 1) * spacing[0],
                                        static_cast<double>(size[1] - 1) * spacing[1],
                                        static_cast<double>(size[2] - 1) * spacing[2] } };
    thinParts.FarFromHead =
      [&cellDistance, &cellOf, coarseSize, limit, span, spacing, nx = vol.Size[0], ny = vol.Size[1]](std::int64_t i) {
        const std::int64_t ijk[3] = { i % nx, (i / nx) % ny, i / (nx * ny) };
        for (unsigned a = 0; a < 3; ++a)
        {
          const double p = static_cast<double>(ijk[a]) * spacing[a];
          if (std::min(p, span[a] - p) <= limit)
          {
            return false;
          }
        }
        return cellDistance[static_cast<size_t>(
                 cellOf[0][ijk[0]] + coarseSize[0] * (cellOf[1][ijk[1]] + coarseSize[1] * cellOf[2][ijk[2]]))] > limit;
      };
  }
  m_InputMinimum = lo;
  m_InputMaximum = hi;
  this->UpdateProgress(0.1f);
  m_NumberOfTissueVoxels = OuterSkinMaskInPlace(
    vol,
    VoxelRadii(m_OpeningRadius, input->GetSpacing().GetDataPointer()),
    true,
    [this](float f) { this->UpdateProgress(0.1f + 0.8f * f); },
    thinParts);

  // Replacement values strictly below the threshold outside and at or above it inside, within the pixel range.
  const double    pixelLowest = static_cast<double>(std::numeric_limits<PixelType>::lowest());
  const double    pixelMax = static_cast<double>(std::numeric_limits<PixelType>::max());
  const PixelType below = static_cast<PixelType>(std::max(pixelLowest, std::min(lo, std::floor(t) - 1.0)));
  const PixelType above = static_cast<PixelType>(std::min(pixelMax, std::max(hi, std::ceil(t) + 1.0)));
  auto            masked = [t, below, above](std::uint8_t inside, PixelType v) -> PixelType {
    const bool reaches = static_cast<double>(v) >= t;
    return inside ? (reaches ? v : above) : (reaches ? below : v);
  };
  if (inPlace)
  {
    for (std::int64_t i = 0; i < n; ++i)
    {
      out[i] = masked(maskBytes[i], in[i]);
    }
  }
  else
  {
    // Backwards: pixel i covers mask bytes i·s … i·s+s−1 (s = sizeof(PixelType)), all ≥ i, whose voxels
    // have been expanded already; mask byte i itself is read before pixel i is written.
    for (std::int64_t i = n - 1; i >= 0; --i)
    {
      const std::uint8_t inside = maskBytes[i];
      out[i] = masked(inside, in[i]);
    }
  }
  this->UpdateProgress(1.0f);
}

template <typename TInputImage>
void
OuterSkinGreyImageFilter<TInputImage>::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "SkinThreshold: " << m_SkinThreshold << '\n';
  os << indent << "OpeningRadius: " << m_OpeningRadius << '\n';
  os << indent << "BoneThreshold: " << m_BoneThreshold << '\n';
  os << indent << "MaximumDistanceFromBone: " << m_MaximumDistanceFromBone << '\n';
  os << indent << "MaximumThinPartExtent: " << m_MaximumThinPartExtent << '\n';
  os << indent << "NumberOfTissueVoxels: " << m_NumberOfTissueVoxels << '\n';
  os << indent << "InputMinimum: " << m_InputMinimum << '\n';
  os << indent << "InputMaximum: " << m_InputMaximum << '\n';
}
} // namespace cf

#endif
