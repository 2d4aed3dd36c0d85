#ifndef cfOuterSkinGreyImageFilter_hxx
#define cfOuterSkinGreyImageFilter_hxx

#include "cfOuterSkinGreyImageFilter.h"

#include "cfMacro.h"
#include "cfVoxelConnectivity.h"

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
  double lo = std::numeric_limits<double>::max(), hi = std::numeric_limits<double>::lowest();
  for (std::int64_t i = 0; i < n; ++i)
  {
    const double v = static_cast<double>(in[i]);
    lo = std::min(lo, v);
    hi = std::max(hi, v);
    maskBytes[i] = v >= t ? 1 : 0;
  }
  m_InputMinimum = lo;
  m_InputMaximum = hi;
  this->UpdateProgress(0.1f);
  m_NumberOfTissueVoxels =
    OuterSkinMaskInPlace(vol, m_OpeningRadius, true, [this](float f) { this->UpdateProgress(0.1f + 0.8f * f); });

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
  os << indent << "NumberOfTissueVoxels: " << m_NumberOfTissueVoxels << '\n';
  os << indent << "InputMinimum: " << m_InputMinimum << '\n';
  os << indent << "InputMaximum: " << m_InputMaximum << '\n';
}
} // namespace cf

#endif
