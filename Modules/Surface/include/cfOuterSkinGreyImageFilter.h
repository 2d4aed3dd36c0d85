#ifndef cfOuterSkinGreyImageFilter_h
#define cfOuterSkinGreyImageFilter_h

#include "itkImage.h"
#include "itkInPlaceImageFilter.h"

#include <cstdint>

namespace cf
{
/** \class OuterSkinGreyImageFilter
 * \brief The CT's grey values edited so that their iso-surface at SkinThreshold is the outer skin alone.
 *
 * Computes the outer-skin mask of OuterSkinMaskImageFilter (largest 26-connected tissue part, optional
 * opening of OpeningRadius voxels against a touching head-rest, cavities not reached from the volume border
 * count as inside) and writes the grey values masked by it: outside the skin, voxels that reach the
 * threshold (table, head-rest, debris) are set below it (to the data minimum); inside, voxels below it
 * (airways, sinuses) are set above it (to the data maximum); all others keep their value. Contouring the
 * result at SkinThreshold (IsoSurfaceMeshFilter) gives the outer skin with the sub-voxel accuracy of the
 * CT values, closed where the body does not touch the volume border.
 *
 * Why one filter rather than a mask and a masking step: memory. The 8-bit mask is built inside the output's
 * own buffer (it needs one byte of the two or four each output voxel has) and expanded into grey values in
 * place, so the filter needs no memory beyond its output. With InPlaceOn() (off by default) the output
 * takes over the input's buffer instead, the mask then being the only extra memory, and the input image is
 * released afterwards: for one-shot runs (the CraniofacialSurfaces CLI) that no longer need the CT.
 *
 * Explicitly instantiated for 3D short, unsigned short and float images.
 * \ingroup CranioFaceSurface
 */
template <typename TInputImage>
class OuterSkinGreyImageFilter : public itk::InPlaceImageFilter<TInputImage, TInputImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(OuterSkinGreyImageFilter);

  using Self = OuterSkinGreyImageFilter;
  using Superclass = itk::InPlaceImageFilter<TInputImage, TInputImage>;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(OuterSkinGreyImageFilter, InPlaceImageFilter);

  using InputImageType = TInputImage;
  using OutputImageType = TInputImage;
  using PixelType = typename TInputImage::PixelType;

  /** Voxels at or above this value are tissue; the iso-value at which to contour the output. */
  itkSetMacro(SkinThreshold, double);
  itkGetConstMacro(SkinThreshold, double);

  /** Radius (voxels) of the opening applied before choosing the largest component; 0 (default) = none. */
  itkSetMacro(OpeningRadius, unsigned int);
  itkGetConstMacro(OpeningRadius, unsigned int);

  /** Voxels of the kept tissue part (before cavity filling) after the last update. */
  itkGetConstMacro(NumberOfTissueVoxels, std::int64_t);
  /** The input's value range, recorded by the last update (the input may be gone after an in-place run). */
  itkGetConstMacro(InputMinimum, double);
  itkGetConstMacro(InputMaximum, double);

protected:
  OuterSkinGreyImageFilter();
  ~OuterSkinGreyImageFilter() override = default;
  void
  GenerateInputRequestedRegion() override;
  void
  EnlargeOutputRequestedRegion(itk::DataObject * output) override;
  void
  GenerateData() override;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  double       m_SkinThreshold{ -500.0 };
  unsigned int m_OpeningRadius{ 0 };
  std::int64_t m_NumberOfTissueVoxels{ 0 };
  double       m_InputMinimum{ 0.0 };
  double       m_InputMaximum{ 0.0 };
};

extern template class OuterSkinGreyImageFilter<itk::Image<short, 3>>;
extern template class OuterSkinGreyImageFilter<itk::Image<unsigned short, 3>>;
extern template class OuterSkinGreyImageFilter<itk::Image<float, 3>>;
} // namespace cf

#endif
