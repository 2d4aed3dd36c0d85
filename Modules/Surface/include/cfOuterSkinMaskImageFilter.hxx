#ifndef cfOuterSkinMaskImageFilter_hxx
#define cfOuterSkinMaskImageFilter_hxx

#include "cfOuterSkinMaskImageFilter.h"

#include "cfMacro.h"
#include "cfVoxelConnectivity.h"

#include "itkBinaryBallStructuringElement.h"
#include "itkBinaryDilateImageFilter.h"
#include "itkBinaryMorphologicalOpeningImageFilter.h"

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

  // States: 0 background, 1 tissue, 2 kept component, 3 reached from outside, 4 other tissue.
  std::vector<std::int64_t> keptSeeds;
  if (m_OpeningRadius > 0)
  {
    using BallType = itk::BinaryBallStructuringElement<unsigned char, 3>;
    BallType ball;
    ball.SetRadius(m_OpeningRadius);
    ball.CreateStructuringElement();
    auto opening = itk::BinaryMorphologicalOpeningImageFilter<OutputImageType, OutputImageType, BallType>::New();
    opening->SetInput(output);
    opening->SetKernel(ball);
    opening->SetForegroundValue(1);
    opening->SetBackgroundValue(0);
    opening->Update();
    auto        opened = opening->GetOutput();
    VoxelVolume ov{ opened->GetBufferPointer(), vol.Size };
    auto        parts = FindComponents(ov, 1, 4, VoxelConnectivity::Full);
    if (!parts.empty())
    {
      FloodFill(ov, { parts.front().Seed }, 4, 1, VoxelConnectivity::Full);
      for (std::int64_t i = 0; i < n; ++i)
      {
        ov.Data[i] = ov.Data[i] == 1 ? 1 : 0;
      }
      // Put back what the opening shaved off within its radius of the kept part.
      auto dilate = itk::BinaryDilateImageFilter<OutputImageType, OutputImageType, BallType>::New();
      dilate->SetInput(opened);
      dilate->SetKernel(ball);
      dilate->SetForegroundValue(1);
      dilate->Update();
      const std::uint8_t * grown = dilate->GetOutput()->GetBufferPointer();
      for (std::int64_t i = 0; i < n; ++i)
      {
        d[i] = (d[i] == 1 && grown[i] == 1) ? 1 : 0;
      }
    }
  }
  this->UpdateProgress(0.3f);
  auto components = FindComponents(vol, 1, 4, VoxelConnectivity::Full);
  this->UpdateProgress(0.5f);
  m_NumberOfTissueVoxels = components.empty() ? 0 : components.front().Size;
  if (!components.empty())
  {
    FloodFill(vol, { components.front().Seed }, 4, 2, VoxelConnectivity::Full);
  }
  for (std::int64_t i = 0; i < n; ++i)
  {
    d[i] = d[i] == 4 ? 0 : d[i];
  }
  if (m_FillCavities)
  {
    // Face connectivity for the background is the complement of the component's full connectivity: the
    // background cannot leak between two diagonally touching tissue voxels.
    std::vector<std::int64_t> border;
    const auto                nx = vol.Size[0], ny = vol.Size[1], nz = vol.Size[2];
    for (std::int64_t k = 0; k < nz; ++k)
    {
      for (std::int64_t j = 0; j < ny; ++j)
      {
        for (std::int64_t i = 0; i < nx; ++i)
        {
          if (i == 0 || j == 0 || k == 0 || i == nx - 1 || j == ny - 1 || k == nz - 1)
          {
            border.push_back(VoxelIndex(vol, i, j, k));
          }
          else if (i == 1 && nx > 2)
          {
            i = nx - 2; // skip the interior of the row
          }
        }
      }
    }
    FloodFill(vol, border, 0, 3, VoxelConnectivity::Face);
    this->UpdateProgress(0.9f);
    for (std::int64_t i = 0; i < n; ++i)
    {
      d[i] = d[i] == 3 ? 0 : 1;
    }
  }
  else
  {
    for (std::int64_t i = 0; i < n; ++i)
    {
      d[i] = d[i] == 2 ? 1 : 0;
    }
  }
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
