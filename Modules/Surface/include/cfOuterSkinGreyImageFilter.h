#ifndef cfOuterSkinGreyImageFilter_h
#define cfOuterSkinGreyImageFilter_h

#include "cfCTDefaultThresholds.h"
#include "itkImage.h"
#include "itkInPlaceImageFilter.h"

#include <limits>

#include <cstdint>

namespace cf
{
/** \class OuterSkinGreyImageFilter
 * \brief The CT's grey values edited so that their iso-surface at SkinThreshold is the outer skin alone.
 *
 * Computes the outer-skin mask of OuterSkinMaskImageFilter (largest 26-connected tissue part, optional
 * opening of OpeningRadius mm against a touching head-rest, cavities not reached from the volume border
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

  /** Radius (mm) of the opening applied before choosing the largest component (whole voxels along each axis,
   * VoxelRadii); 0 (default) = none. */
  itkSetMacro(OpeningRadius, double);
  itkGetConstMacro(OpeningRadius, double);

  /** With an opening: the bone (voxels at or above BoneThreshold) and the reach of the head from it. A thin part the
   * opening detached is removed only if some of it lies farther than MaximumDistanceFromBone (mm, measured on a
   * 4 mm grid, so to within about 3 mm) from any bone: a head-rest, a tube out of the mouth, a wire; ears and
   * nostril rims come back. A distance of 0 removes every thin part the opening detached; with no bone threshold (NaN,
   * the default) only the size test below applies. */
  itkSetMacro(BoneThreshold, double);
  itkGetConstMacro(BoneThreshold, double);
  itkSetMacro(MaximumDistanceFromBone, double);
  itkGetConstMacro(MaximumDistanceFromBone, double);

  /** With an opening: a thin part the opening detached whose bounding box has a larger diagonal than this (mm) is
   * removed whatever its distance from the bone (a head-rest cradling the head, a couch pad); an ear is about
   * 60–75 mm long. 0 = no size test. Default 100 mm. */
  itkSetMacro(MaximumThinPartExtent, double);
  itkGetConstMacro(MaximumThinPartExtent, double);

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
  double       m_SkinThreshold{ DefaultSkinThresholdHU };
  double       m_OpeningRadius{ 0.0 };
  double       m_BoneThreshold{ std::numeric_limits<double>::quiet_NaN() };
  double       m_MaximumDistanceFromBone{ 40.0 };
  double       m_MaximumThinPartExtent{ 100.0 };
  std::int64_t m_NumberOfTissueVoxels{ 0 };
  double       m_InputMinimum{ 0.0 };
  double       m_InputMaximum{ 0.0 };
};

extern template class OuterSkinGreyImageFilter<itk::Image<short, 3>>;
extern template class OuterSkinGreyImageFilter<itk::Image<unsigned short, 3>>;
extern template class OuterSkinGreyImageFilter<itk::Image<float, 3>>;
} // namespace cf

#endif
