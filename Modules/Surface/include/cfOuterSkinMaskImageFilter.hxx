#ifndef cfOuterSkinMaskImageFilter_hxx
#define cfOuterSkinMaskImageFilter_hxx

#include "cfOuterSkinMaskImageFilter.h"

#include "cfMacro.h"
#include "cfVoxelConnectivity.h"

#include <cmath>

namespace cf
{
template <typename TInputImage>
OuterSkinMaskImageFilter<TInputImage>::OuterSkinMaskImageFilter()
{
  this->SetNumberOfRequiredInputs(1);
}

template <typename TInputImage>
void
OuterSkinMaskImageFilter<TInputImage>::GenerateInputRequestedRegion()
{
  Superclass::GenerateInputRequestedRegion();
  if (auto * input = const_cast<TInputImage *>(this->GetInput()))
  {
    input->SetRequestedRegionToLargestPossibleRegion();
  }
}

template <typename TInputImage>
void
OuterSkinMaskImageFilter<TInputImage>::EnlargeOutputRequestedRegion(itk::DataObject * output)
{
  // Connectivity is global: the whole volume is always produced.
  output->SetRequestedRegionToLargestPossibleRegion();
}

template <typename TInputImage>
void
OuterSkinMaskImageFilter<TInputImage>::GenerateData()
{
  const TInputImage * input = this->GetInput();
  if (!std::isfinite(m_SkinThreshold))
  {
    cfThrowMacro("skin threshold: not a finite number");
  }
  if (!(m_OpeningRadius >= 0.0) || !std::isfinite(m_OpeningRadius))
  {
    cfThrowMacro("skin opening radius: " << m_OpeningRadius << " mm; must be zero or positive");
  }
  OutputImageType * output = this->GetOutput();
  output->SetBufferedRegion(output->GetRequestedRegion());
  output->Allocate();
  const auto  size = output->GetBufferedRegion().GetSize();
  VoxelVolume vol{
    output->GetBufferPointer(),
    { { static_cast<std::int64_t>(size[0]), static_cast<std::int64_t>(size[1]), static_cast<std::int64_t>(size[2]) } }
  };
  const std::int64_t n = vol.NumberOfVoxels();
  const auto *       in = input->GetBufferPointer();
  std::uint8_t *     d = vol.Data;
  for (std::int64_t i = 0; i < n; ++i)
  {
    d[i] = static_cast<double>(in[i]) >= m_SkinThreshold ? 1 : 0;
  }
  this->UpdateProgress(0.1f);
  m_NumberOfTissueVoxels = OuterSkinMaskInPlace(vol,
                                                VoxelRadii(m_OpeningRadius, input->GetSpacing().GetDataPointer()),
                                                m_FillCavities,
                                                [this](float f) { this->UpdateProgress(0.1f + 0.9f * f); });
  this->UpdateProgress(1.0f);
}

template <typename TInputImage>
void
OuterSkinMaskImageFilter<TInputImage>::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "SkinThreshold: " << m_SkinThreshold << '\n';
  os << indent << "OpeningRadius: " << m_OpeningRadius << '\n';
  os << indent << "FillCavities: " << m_FillCavities << '\n';
  os << indent << "NumberOfTissueVoxels: " << m_NumberOfTissueVoxels << '\n';
}
} // namespace cf

#endif
