#ifndef cfIsoSurfaceMeshFilter_hxx
#define cfIsoSurfaceMeshFilter_hxx

#include "cfIsoSurfaceMeshFilter.h"

#include "cfIsoSurfaceExtraction.h"
#include "cfMacro.h"

#include <vtkAOSDataArrayTemplate.h>
#include <vtkImageData.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>

#include <cmath>

namespace cf
{
template <typename TInputImage>
IsoSurfaceMeshFilter<TInputImage>::IsoSurfaceMeshFilter()
{
  this->SetNumberOfRequiredInputs(1);
}

template <typename TInputImage>
void
IsoSurfaceMeshFilter<TInputImage>::GenerateInputRequestedRegion()
{
  // The whole volume is contoured: request the largest possible region.
  auto * input = const_cast<TInputImage *>(this->GetInput());
  if (input != nullptr)
  {
    input->SetRequestedRegionToLargestPossibleRegion();
  }
}

template <typename TInputImage>
void
IsoSurfaceMeshFilter<TInputImage>::GenerateData()
{
  const TInputImage * image = this->GetInput();
  if (image == nullptr)
  {
    cfThrowMacro(m_InputName << ": no image");
  }
  if (!std::isfinite(m_IsoValue))
  {
    cfThrowMacro(m_InputName << ": the iso-value is not a finite number");
  }
  const auto region = image->GetBufferedRegion();
  const auto size = region.GetSize();
  for (unsigned d = 0; d < 3; ++d)
  {
    if (size[d] < 2)
    {
      cfThrowMacro(m_InputName << ": " << size[0] << "x" << size[1] << "x" << size[2]
                               << " voxels; an iso-surface needs at least 2 voxels along each axis");
    }
  }
  this->UpdateProgress(0.0f);

  auto wrapped = vtkSmartPointer<vtkImageData>::New();
  wrapped->SetDimensions(static_cast<int>(size[0]), static_cast<int>(size[1]), static_cast<int>(size[2]));
  auto scalars = vtkSmartPointer<vtkAOSDataArrayTemplate<InputPixelType>>::New();
  // save = 1: the buffer stays owned by the ITK image, which outlives this function.
  scalars->SetArray(
    const_cast<InputPixelType *>(image->GetBufferPointer()), static_cast<vtkIdType>(region.GetNumberOfPixels()), 1);
  scalars->SetName("scalars");
  wrapped->GetPointData()->SetScalars(scalars);

  // ITK's index-to-physical matrix is direction · diag(spacing).
  Eigen::Matrix3d m;
  for (unsigned r = 0; r < 3; ++r)
  {
    for (unsigned c = 0; c < 3; ++c)
    {
      m(r, c) = image->GetDirection()(r, c) * image->GetSpacing()[c];
    }
  }
  typename TInputImage::PointType first;
  image->TransformIndexToPhysicalPoint(region.GetIndex(), first);
  const Eigen::Vector3d origin(first[0], first[1], first[2]);

  ExtractIsoSurface(wrapped, m_IsoValue, m, origin, *this->GetOutput(), [this](double f) {
    this->UpdateProgress(static_cast<float>(0.95 * f));
  });
  this->UpdateProgress(1.0f);
}

template <typename TInputImage>
void
IsoSurfaceMeshFilter<TInputImage>::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "IsoValue: " << m_IsoValue << '\n';
  os << indent << "InputName: " << m_InputName << '\n';
}
} // namespace cf

#endif
