#ifndef cfVTKImageBridge_h
#define cfVTKImageBridge_h

#include "itkImage.h"
#include "cfMacro.h"

#include <vtkAOSDataArrayTemplate.h>
#include <vtkImageData.h>
#include <vtkMatrix3x3.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>

#include <algorithm>

namespace cf
{
/** \brief Copies (or, with `shareBuffer`, wraps without copying) a scalar ITK image as vtkImageData with the
 * same origin, spacing and direction matrix (VTK 9 keeps direction cosines on vtkImageData).
 *
 * A shared buffer stays owned by the ITK image, which must outlive the returned object. ITK's VtkGlue is not
 * in Debian's ITK, hence this bridge.
 * \ingroup CranioFaceCore */
template <typename TImage>
vtkSmartPointer<vtkImageData>
ImageToVTKImageData(const TImage * image, bool shareBuffer = false)
{
  static_assert(TImage::ImageDimension == 3, "3D images only");
  using PixelType = typename TImage::PixelType;
  if (image == nullptr)
  {
    cfThrowMacro("no image to convert");
  }
  const auto region = image->GetBufferedRegion();
  const auto size = region.GetSize();
  auto       out = vtkSmartPointer<vtkImageData>::New();
  out->SetDimensions(static_cast<int>(size[0]), static_cast<int>(size[1]), static_cast<int>(size[2]));
  // vtkImageData's origin is the physical position of its first voxel; ITK's buffered region may not
  // start at index 0.
  typename TImage::PointType first;
  image->TransformIndexToPhysicalPoint(region.GetIndex(), first);
  out->SetOrigin(first[0], first[1], first[2]);
  out->SetSpacing(image->GetSpacing()[0], image->GetSpacing()[1], image->GetSpacing()[2]);
  double d[9];
  for (unsigned r = 0; r < 3; ++r)
  {
    for (unsigned c = 0; c < 3; ++c)
    {
      d[3 * r + c] = image->GetDirection()(r, c);
    }
  }
  out->SetDirectionMatrix(d);

  const vtkIdType n = static_cast<vtkIdType>(region.GetNumberOfPixels());
  auto            scalars = vtkSmartPointer<vtkAOSDataArrayTemplate<PixelType>>::New();
  scalars->SetName("scalars");
  if (shareBuffer)
  {
    // save = 1: VTK never frees the ITK buffer.
    scalars->SetArray(const_cast<PixelType *>(image->GetBufferPointer()), n, 1);
  }
  else
  {
    scalars->SetNumberOfValues(n);
    std::copy(image->GetBufferPointer(), image->GetBufferPointer() + n, scalars->GetPointer(0));
  }
  out->GetPointData()->SetScalars(scalars);
  return out;
}

/** \brief Copies the scalars of vtkImageData into a new ITK image with the same geometry (origin, spacing,
 * direction). Throws when the VTK image has several components or is not 3D. \ingroup CranioFaceCore */
template <typename TImage>
typename TImage::Pointer
VTKImageDataToImage(vtkImageData * input)
{
  static_assert(TImage::ImageDimension == 3, "3D images only");
  if (input == nullptr || input->GetPointData()->GetScalars() == nullptr)
  {
    cfThrowMacro("vtkImageData without scalars");
  }
  vtkDataArray * scalars = input->GetPointData()->GetScalars();
  if (scalars->GetNumberOfComponents() != 1)
  {
    cfThrowMacro("vtkImageData has " << scalars->GetNumberOfComponents() << " components per voxel; one was expected");
  }
  int dims[3];
  input->GetDimensions(dims);
  auto                        image = TImage::New();
  typename TImage::RegionType region;
  typename TImage::SizeType   size;
  for (unsigned i = 0; i < 3; ++i)
  {
    size[i] = static_cast<itk::SizeValueType>(dims[i]);
  }
  region.SetSize(size);
  image->SetRegions(region);
  image->SetOrigin(input->GetOrigin());
  image->SetSpacing(input->GetSpacing());
  typename TImage::DirectionType direction;
  for (unsigned r = 0; r < 3; ++r)
  {
    for (unsigned c = 0; c < 3; ++c)
    {
      direction(r, c) = input->GetDirectionMatrix()->GetElement(static_cast<int>(r), static_cast<int>(c));
    }
  }
  image->SetDirection(direction);
  image->Allocate();
  auto *          buffer = image->GetBufferPointer();
  const vtkIdType n = scalars->GetNumberOfTuples();
  for (vtkIdType i = 0; i < n; ++i)
  {
    buffer[i] = static_cast<typename TImage::PixelType>(scalars->GetTuple1(i));
  }
  return image;
}
} // namespace cf

#endif
