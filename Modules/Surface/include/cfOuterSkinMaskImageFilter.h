#ifndef cfOuterSkinMaskImageFilter_h
#define cfOuterSkinMaskImageFilter_h

#include "cfCTDefaultThresholds.h"
#include "itkImage.h"
#include "itkImageToImageFilter.h"

namespace cf
{
/** \class OuterSkinMaskImageFilter
 * \brief Marks the body as seen from outside: 1 inside the outer skin (airways, sinuses and other cavities
 * included), 0 outside; the CT table, head-rest and debris are outside.
 *
 * Thresholds at SkinThreshold (voxels ≥ threshold are tissue), keeps the largest 26-connected tissue
 * component (after an optional opening of OpeningRadius mm that detaches a head-rest touching the head;
 * what the opening removed within that radius of the head is put back), then flood-fills the background
 * from the volume border through face-connected voxels: whatever the flood does not reach is inside.
 * Cavities open to the outside through passages the flood can enter (nostrils at fine resolution) stay
 * outside. Iso-surfacing the grey values masked by this label (LabelIsoSurfaceMeshFilter) gives the outer
 * skin with sub-voxel accuracy.
 *
 * Works in one 8-bit volume (see cfVoxelConnectivity.h for why not ITK's connected-component filter).
 * Explicitly instantiated for 3D short, unsigned short and float images.
 * \ingroup CranioFaceSurface
 */
template <typename TInputImage>
class OuterSkinMaskImageFilter : public itk::ImageToImageFilter<TInputImage, itk::Image<unsigned char, 3>>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(OuterSkinMaskImageFilter);

  using Self = OuterSkinMaskImageFilter;
  using Superclass = itk::ImageToImageFilter<TInputImage, itk::Image<unsigned char, 3>>;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(OuterSkinMaskImageFilter, ImageToImageFilter);

  using InputImageType = TInputImage;
  using OutputImageType = itk::Image<unsigned char, 3>;

  /** Voxels at or above this value are tissue. */
  itkSetMacro(SkinThreshold, double);
  itkGetConstMacro(SkinThreshold, double);

  /** Radius (mm) of the opening applied before choosing the largest component (whole voxels along each axis,
   * VoxelRadii); 0 (default) = none. */
  itkSetMacro(OpeningRadius, double);
  itkGetConstMacro(OpeningRadius, double);

  /** Whether cavities not reached from outside count as inside (default on). */
  itkSetMacro(FillCavities, bool);
  itkGetConstMacro(FillCavities, bool);
  itkBooleanMacro(FillCavities);

  /** Voxels of the kept component (before cavity filling) after the last update. */
  itkGetConstMacro(NumberOfTissueVoxels, std::int64_t);

protected:
  OuterSkinMaskImageFilter();
  ~OuterSkinMaskImageFilter() override = default;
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
  bool         m_FillCavities{ true };
  std::int64_t m_NumberOfTissueVoxels{ 0 };
};

extern template class OuterSkinMaskImageFilter<itk::Image<short, 3>>;
extern template class OuterSkinMaskImageFilter<itk::Image<unsigned short, 3>>;
extern template class OuterSkinMaskImageFilter<itk::Image<float, 3>>;
} // namespace cf

#endif
