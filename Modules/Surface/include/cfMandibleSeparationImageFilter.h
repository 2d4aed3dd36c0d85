#ifndef cfMandibleSeparationImageFilter_h
#define cfMandibleSeparationImageFilter_h

#include "cfCTDefaultThresholds.h"
#include "itkImage.h"
#include "itkImageToImageFilter.h"
#include "itkPoint.h"
#include "itkVector.h"

#include <vector>

namespace cf
{
/** \class MandibleSeparationImageFilter
 * \brief Labels the bone of a head CT: 1 = cranium, 2 = mandible, 3 = other bone (the other components of at
 * least MinimumOtherBoneFraction of the cranium's voxels: vertebrae, hyoid, a jaw the position rule did not
 * recognise), 0 = everything else (soft tissue, air, small debris).
 *
 * Automatic method (default):
 *  1. Bone = voxels ≥ BoneThreshold; its 26-connected components, largest first. The largest is the
 *     cranium (with the mandible when they touch).
 *  2. If another component holds at least MinimumMandibleFraction of the cranium's voxels and its centroid
 *     lies inferior (−z in LPS) and anterior (−y) of the cranium's, the largest such one is the mandible
 *     (the usual case with teeth apart or mouth open). Components behind or above (vertebrae, hyoid,
 *     debris) are other bone.
 *  3. Otherwise the cranium component is eroded with a ball of radius 1, 2, … MaximumErosionRadius voxels
 *     until step 2 finds a mandible among the eroded parts; the eroded cranium and mandible cores are then
 *     grown back, breadth-first inside the original bone, so every bone voxel of the touching component
 *     goes to the nearer core (a geodesic split along the contact). A split whose mandible grows back to
 *     more than MaximumMandibleFraction of the cranium is rejected (the erosion broke the skull, not the
 *     jaw joint) and the next radius is tried.
 *  4. If nothing separates, the mandible label is empty and GetSeparationMethod() returns NotSeparated; the manual
 *     fallbacks below then apply. Without seeds, the largest part an erosion cuts off that is of mandible size
 *     (and grows back to no more than MaximumMandibleFraction) is then other bone: the position rule assumes the
 *     head upright in the scanner's axes, and a pipeline that knows the head's shape may find the jaw in it. The rest
 *     of the largest component is the cranium.
 * MandibleSeeds (physical points on the mandible, e.g. Slicer landmarks) replace the position rule of step 2:
 * the mandible is the component holding (or nearest to) a seed, again trying erosions in turn.
 * CuttingPlane method (manual fallback when the jaws touch too broadly): voxels of the largest bone component
 * on the side the plane normal points to are mandible, the others cranium.
 *
 * Explicitly instantiated for 3D short, unsigned short and float images.
 * \ingroup CranioFaceSurface
 */
template <typename TInputImage>
class MandibleSeparationImageFilter : public itk::ImageToImageFilter<TInputImage, itk::Image<unsigned char, 3>>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(MandibleSeparationImageFilter);

  using Self = MandibleSeparationImageFilter;
  using Superclass = itk::ImageToImageFilter<TInputImage, itk::Image<unsigned char, 3>>;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(MandibleSeparationImageFilter, ImageToImageFilter);

  using InputImageType = TInputImage;
  using OutputImageType = itk::Image<unsigned char, 3>;
  using PointType = itk::Point<double, 3>;
  using VectorType = itk::Vector<double, 3>;
  using PointListType = std::vector<PointType>;

  static constexpr unsigned char CraniumLabel = 1;
  static constexpr unsigned char MandibleLabel = 2;
  static constexpr unsigned char OtherBoneLabel = 3;

  enum class MethodType
  {
    Automatic,
    CuttingPlane
  };
  /** What the last update did. */
  enum class SeparationType
  {
    NoBone,       ///< no voxel reached the bone threshold
    Disconnected, ///< the mandible was a separate component at the threshold
    Eroded,       ///< separated after an erosion of GetErosionRadiusUsed() voxels
    CuttingPlane, ///< split by the cutting plane
    NotSeparated  ///< no mandible found; the cranium label holds the whole largest bone component
  };

  itkSetMacro(BoneThreshold, double);
  itkGetConstMacro(BoneThreshold, double);

  itkSetEnumMacro(Method, MethodType);
  itkGetEnumMacro(Method, MethodType);

  /** Largest erosion tried (voxels); 2 by default, 0 disables erosion. */
  itkSetMacro(MaximumErosionRadius, unsigned int);
  itkGetConstMacro(MaximumErosionRadius, unsigned int);

  /** Smallest mandible candidate as a fraction of the cranium's voxels; 0.03 by default. */
  itkSetMacro(MinimumMandibleFraction, double);
  itkGetConstMacro(MinimumMandibleFraction, double);

  /** Smallest other-bone component kept (label 3), as a fraction of the cranium's voxels; 0.005 by default. */
  itkSetMacro(MinimumOtherBoneFraction, double);
  itkGetConstMacro(MinimumOtherBoneFraction, double);

  /** Largest mandible accepted after an erosion, as a fraction of the grown-back cranium; 0.5 by default. */
  itkSetMacro(MaximumMandibleFraction, double);
  itkGetConstMacro(MaximumMandibleFraction, double);

  /** Physical points on the mandible; empty (default) = use the position rule. */
  void
  SetMandibleSeeds(const PointListType & seeds);
  const PointListType &
  GetMandibleSeeds() const
  {
    return m_MandibleSeeds;
  }

  /** The cutting plane of the CuttingPlane method; the normal points toward the mandible. */
  itkSetMacro(PlaneOrigin, PointType);
  itkGetConstMacro(PlaneOrigin, PointType);
  itkSetMacro(PlaneNormal, VectorType);
  itkGetConstMacro(PlaneNormal, VectorType);

  itkGetEnumMacro(SeparationMethod, SeparationType);
  itkGetConstMacro(ErosionRadiusUsed, unsigned int);
  /** Voxel counts of the two labels after the last update. */
  itkGetConstMacro(NumberOfCraniumVoxels, std::int64_t);
  itkGetConstMacro(NumberOfMandibleVoxels, std::int64_t);
  itkGetConstMacro(NumberOfOtherBoneVoxels, std::int64_t);

  static const char *
  SeparationTypeName(SeparationType t);

protected:
  MandibleSeparationImageFilter();
  ~MandibleSeparationImageFilter() override = default;
  void
  GenerateInputRequestedRegion() override;
  void
  EnlargeOutputRequestedRegion(itk::DataObject * output) override;
  void
  GenerateData() override;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  double         m_BoneThreshold{ DefaultBoneThresholdHU };
  MethodType     m_Method{ MethodType::Automatic };
  unsigned int   m_MaximumErosionRadius{ 2 };
  double         m_MinimumMandibleFraction{ 0.03 };
  double         m_MaximumMandibleFraction{ 0.5 };
  double         m_MinimumOtherBoneFraction{ 0.005 };
  PointListType  m_MandibleSeeds;
  PointType      m_PlaneOrigin;
  VectorType     m_PlaneNormal;
  SeparationType m_SeparationMethod{ SeparationType::NoBone };
  unsigned int   m_ErosionRadiusUsed{ 0 };
  std::int64_t   m_NumberOfCraniumVoxels{ 0 };
  std::int64_t   m_NumberOfMandibleVoxels{ 0 };
  std::int64_t   m_NumberOfOtherBoneVoxels{ 0 };
};

extern template class MandibleSeparationImageFilter<itk::Image<short, 3>>;
extern template class MandibleSeparationImageFilter<itk::Image<unsigned short, 3>>;
extern template class MandibleSeparationImageFilter<itk::Image<float, 3>>;
} // namespace cf

#endif
