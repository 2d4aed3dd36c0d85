#ifndef cfCraniofacialSurfacesFilter_h
#define cfCraniofacialSurfacesFilter_h

#include "cfCTDefaultThresholds.h"
#include "cfCTThresholdsCalculator.h"
#include "cfCraniofacialPart.h"
#include "cfDecimateMeshFilter.h"
#include "cfIsoSurfaceMeshFilter.h"
#include "cfLabelIsoSurfaceMeshFilter.h"
#include "cfMandibleSeparationImageFilter.h"
#include "cfMetalArtifactRegions.h"
#include "cfMeshConnectivityFilter.h"
#include "cfOuterSkinGreyImageFilter.h"
#include "cfPlaneClipMeshFilter.h"
#include "cfWindowedSincSmoothMeshFilter.h"

#include "itkImageToMeshFilter.h"

namespace cf
{
/** \class CraniofacialSurfacesFilter
 * \brief From a head CT to three surfaces: cranium (output 0), mandible (1) and outer skin (2), and the other bone
 * (3: the bone components the separation gave to neither part, e.g. vertebrae, or a jaw it did not recognise).
 *
 * A mini-pipeline of the Surface module's filters, each re-running only when its own inputs or parameters
 * changed (changing the skin threshold re-runs the skin branch only; a second Update() runs nothing):
 *
 *   thresholds:  CTThresholdsCalculator (image statistics; skipped in Fixed mode)
 *   bone:        MandibleSeparationImageFilter → LabelIsoSurfaceMeshFilter (labels 1, 2, 3) →
 *                cranium, mandible: MeshConnectivityFilter (largest) → WindowedSincSmoothMeshFilter →
 * DecimateMeshFilter other bone: WindowedSincSmoothMeshFilter → DecimateMeshFilter (every piece) skin:
 * OuterSkinGreyImageFilter → IsoSurfaceMeshFilter → MeshConnectivityFilter (largest) → [PlaneClipMeshFilter] →
 * WindowedSincSmoothMeshFilter → DecimateMeshFilter
 *
 * The bone label volume and the skin's masked grey volume are released once contoured (they are the largest
 * intermediates; see the memory figures in Testing/Benchmarks/Surface). No bone or no skin surface at the chosen
 * threshold is an error naming InputName and the threshold; a mandible that cannot be separated is not: the mandible
 * output is then empty, GetSeparationMethod() says NotSeparated and the cranium holds the whole skull. Explicitly
 * instantiated for 3D short, unsigned short and float images. \ingroup CranioFaceSurface
 */
template <typename TInputImage>
class CraniofacialSurfacesFilter : public itk::ImageToMeshFilter<TInputImage, TriangleMesh>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(CraniofacialSurfacesFilter);

  using Self = CraniofacialSurfacesFilter;
  using Superclass = itk::ImageToMeshFilter<TInputImage, TriangleMesh>;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(CraniofacialSurfacesFilter, ImageToMeshFilter);

  using InputImageType = TInputImage;
  using ThresholdsCalculatorType = CTThresholdsCalculator<TInputImage>;
  using ThresholdModeType = typename ThresholdsCalculatorType::ModeType;
  using MandibleFilterType = MandibleSeparationImageFilter<TInputImage>;
  using MandibleMethodType = typename MandibleFilterType::MethodType;
  using SeparationType = typename MandibleFilterType::SeparationType;
  using SkinMaskFilterType = OuterSkinGreyImageFilter<TInputImage>;
  using SkinSurfaceFilterType = IsoSurfaceMeshFilter<TInputImage>;
  using LabelSurfaceFilterType = LabelIsoSurfaceMeshFilter<TInputImage>;
  using PointType = itk::Point<double, 3>;
  using VectorType = itk::Vector<double, 3>;
  using PointListType = std::vector<PointType>;

  /** Output indices: the surface of each CraniofacialPart (the face's is the whole skin), then the other bone. */
  enum : unsigned int
  {
    Cranium = static_cast<unsigned int>(CraniofacialPart::Cranium),
    Mandible = static_cast<unsigned int>(CraniofacialPart::Mandible),
    Skin = static_cast<unsigned int>(CraniofacialPart::Face),
    OtherBone = NumberOfCraniofacialParts
  };

  /** Name of the input in error messages (the CLI passes the file name); "CT image" by default. */
  itkSetStringMacro(InputName);
  itkGetStringMacro(InputName);

  // Thresholds
  itkSetEnumMacro(ThresholdMode, ThresholdModeType);
  itkGetEnumMacro(ThresholdMode, ThresholdModeType);
  itkSetMacro(BoneThreshold, double);
  itkGetConstMacro(BoneThreshold, double);
  itkSetMacro(SkinThreshold, double);
  itkGetConstMacro(SkinThreshold, double);

  // Mandible
  itkSetEnumMacro(MandibleMethod, MandibleMethodType);
  itkGetEnumMacro(MandibleMethod, MandibleMethodType);
  itkSetMacro(MaximumErosionRadius, unsigned int);
  itkGetConstMacro(MaximumErosionRadius, unsigned int);
  void
  SetMandibleSeeds(const PointListType & seeds);
  const PointListType &
  GetMandibleSeeds() const
  {
    return m_MandibleSeeds;
  }
  itkSetMacro(MandiblePlaneOrigin, PointType);
  itkGetConstMacro(MandiblePlaneOrigin, PointType);
  itkSetMacro(MandiblePlaneNormal, VectorType);
  itkGetConstMacro(MandiblePlaneNormal, VectorType);

  // Skin
  /** Opening (mm) before the largest tissue part is kept: detaches what touches the head through parts thinner than
   * twice this (head-rest shells, couch pads, tubes, wires); what it shaved off within this distance of the head is put
   * back. 0 = none. Default 2.5 mm (Documentation/CraniofacialSurfaces.md, "Only the head"). */
  itkSetMacro(SkinOpeningRadius, double);
  itkGetConstMacro(SkinOpeningRadius, double);
  /** The thin parts the opening detaches go only when they reach farther than this (mm) from the bone
   * (OuterSkinGreyImageFilter::SetMaximumDistanceFromBone; 0 = all of them go). */
  void
  SetSkinMaximumDistanceFromBone(double millimetres)
  {
    if (millimetres != m_SkinMask->GetMaximumDistanceFromBone())
    {
      m_SkinMask->SetMaximumDistanceFromBone(millimetres);
      this->Modified();
    }
  }
  double
  GetSkinMaximumDistanceFromBone() const
  {
    return m_SkinMask->GetMaximumDistanceFromBone();
  }
  /** Keep only the skin on the side of the plane its normal points to (off by default). */
  itkSetMacro(ClipSkin, bool);
  itkGetConstMacro(ClipSkin, bool);
  itkBooleanMacro(ClipSkin);
  itkSetMacro(SkinPlaneOrigin, PointType);
  itkGetConstMacro(SkinPlaneOrigin, PointType);
  itkSetMacro(SkinPlaneNormal, VectorType);
  itkGetConstMacro(SkinPlaneNormal, VectorType);

  // Metal
  /** Voxels at or above this (HU, mapped like the bone and skin thresholds; not used in Otsu mode) are metal; around
   * each piece, MetalArtifactRadius mm within its slices and MetalArtifactSliceMargin mm across them, streaks may
   * spoil the surfaces, which are cut out of all outputs there (the fits then treat the region as not scanned, like
   * the uncovered part of a partial scan). Default 2800 HU (enamel is about 2000 to 2600 HU; amalgam saturates the
   * scale); +infinity turns it off. */
  itkSetMacro(MetalThreshold, double);
  itkGetConstMacro(MetalThreshold, double);
  itkSetMacro(MetalArtifactRadius, double);
  itkGetConstMacro(MetalArtifactRadius, double);
  itkSetMacro(MetalArtifactSliceMargin, double);
  itkGetConstMacro(MetalArtifactSliceMargin, double);
  /** The metal found by the last update and the regions cut out around it. */
  const std::vector<MetalArtifactRegion> &
  GetMetalArtifactRegions() const
  {
    return m_MetalRegions;
  }

  // Is it a head CT?
  /** The least median depth (mm) of the bone under the skin (cf::MedianSoftTissueDepth) a head CT may have: a head has
   * soft tissue between skin and bone everywhere, an MR image's brightest tissue (fat) lies right under the skin, and
   * so does "bone" when the thresholds take soft tissue for it. Below it the update fails, naming the depth. Default
   * 1.5 mm; 0 turns the check off. */
  itkSetMacro(MinimumSoftTissueDepth, double);
  itkGetConstMacro(MinimumSoftTissueDepth, double);

  /** Free every intermediate result once used (off by default). Keeps the peak memory of a one-shot run
   * (the CLI) near the CT's size plus the meshes, at the cost of laziness: any later change re-runs the
   * whole branch it affects. */
  itkSetMacro(ReleaseIntermediateData, bool);
  itkGetConstMacro(ReleaseIntermediateData, bool);
  itkBooleanMacro(ReleaseIntermediateData);

  /** Let the skin stage, the last to read the CT, overwrite the input image's voxels and release it (off by
   * default). Saves one CT-sized buffer in a one-shot run (the CLI); the input holds no voxels afterwards,
   * so a later Update() needs the input set again. */
  itkSetMacro(ReleaseInputData, bool);
  itkGetConstMacro(ReleaseInputData, bool);
  itkBooleanMacro(ReleaseInputData);

  // Clean-up
  itkSetMacro(SmoothingIterations, unsigned int);
  itkGetConstMacro(SmoothingIterations, unsigned int);
  itkSetMacro(SmoothingPassBand, double);
  itkGetConstMacro(SmoothingPassBand, double);
  /** Target vertex counts; 0 (default) keeps the full resolution. */
  itkSetMacro(CraniumTargetNumberOfPoints, TriangleMesh::IndexType);
  itkGetConstMacro(CraniumTargetNumberOfPoints, TriangleMesh::IndexType);
  itkSetMacro(MandibleTargetNumberOfPoints, TriangleMesh::IndexType);
  itkGetConstMacro(MandibleTargetNumberOfPoints, TriangleMesh::IndexType);
  itkSetMacro(SkinTargetNumberOfPoints, TriangleMesh::IndexType);
  itkGetConstMacro(SkinTargetNumberOfPoints, TriangleMesh::IndexType);

  TriangleMesh *
  GetCraniumOutput()
  {
    return this->GetOutput(Cranium);
  }
  TriangleMesh *
  GetMandibleOutput()
  {
    return this->GetOutput(Mandible);
  }
  TriangleMesh *
  GetSkinOutput()
  {
    return this->GetOutput(Skin);
  }
  /** Bone components assigned to neither part (empty when there are none). */
  TriangleMesh *
  GetOtherBoneOutput()
  {
    return this->GetOutput(OtherBone);
  }
  TriangleMesh *
  GetOutput(unsigned int i)
  {
    return static_cast<TriangleMesh *>(this->itk::ProcessObject::GetOutput(i));
  }

  /** Results of the last update. */
  itkGetConstMacro(ChosenBoneThreshold, double);
  itkGetConstMacro(ChosenSkinThreshold, double);
  itkGetConstMacro(UsedOtsu, bool);
  /** The median depth of the bone under the skin found by the last update (mm; not computed, 0, when the check is
   * off). */
  itkGetConstMacro(SoftTissueDepth, double);
  SeparationType
  GetSeparationMethod() const
  {
    return m_MandibleFilter->GetSeparationMethod();
  }

  /** The inner filters, for observers (progress, execution counts) and inspection. */
  const ThresholdsCalculatorType *
  GetThresholdsCalculator() const
  {
    return m_Thresholds;
  }
  const MandibleFilterType *
  GetMandibleSeparationFilter() const
  {
    return m_MandibleFilter;
  }
  const LabelSurfaceFilterType *
  GetBoneSurfaceFilter() const
  {
    return m_BoneSurface;
  }
  const SkinMaskFilterType *
  GetSkinMaskFilter() const
  {
    return m_SkinMask;
  }
  const SkinSurfaceFilterType *
  GetSkinSurfaceFilter() const
  {
    return m_SkinSurface;
  }
  /** Clean-up chains, indexed by output (Cranium, Mandible, Skin; smoothing and decimation also OtherBone). */
  const MeshConnectivityFilter *
  GetConnectivityFilter(unsigned int i) const
  {
    return m_Connectivity[i];
  }
  const WindowedSincSmoothMeshFilter *
  GetSmoothingFilter(unsigned int i) const
  {
    return m_Smoothing[i];
  }
  const DecimateMeshFilter *
  GetDecimationFilter(unsigned int i) const
  {
    return m_Decimation[i];
  }

protected:
  CraniofacialSurfacesFilter();
  ~CraniofacialSurfacesFilter() override = default;
  void
  GenerateOutputInformation() override
  {}
  void
  GenerateInputRequestedRegion() override;
  void
  GenerateData() override;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  std::string             m_InputName{ "CT image" };
  ThresholdModeType       m_ThresholdMode{ ThresholdModeType::Automatic };
  double                  m_BoneThreshold{ DefaultBoneThresholdHU };
  double                  m_SkinThreshold{ DefaultSkinThresholdHU };
  MandibleMethodType      m_MandibleMethod{ MandibleMethodType::Automatic };
  unsigned int            m_MaximumErosionRadius{ 2 };
  PointListType           m_MandibleSeeds;
  PointType               m_MandiblePlaneOrigin;
  VectorType              m_MandiblePlaneNormal;
  double                  m_SkinOpeningRadius{ 2.5 };
  bool                    m_ClipSkin{ false };
  PointType               m_SkinPlaneOrigin;
  VectorType              m_SkinPlaneNormal;
  bool                    m_ReleaseIntermediateData{ false };
  bool                    m_ReleaseInputData{ false };
  unsigned int            m_SmoothingIterations{ 15 };
  double                  m_SmoothingPassBand{ 0.1 };
  TriangleMesh::IndexType m_CraniumTargetNumberOfPoints{ 0 };
  TriangleMesh::IndexType m_MandibleTargetNumberOfPoints{ 0 };
  TriangleMesh::IndexType m_SkinTargetNumberOfPoints{ 0 };

  double                           m_MetalThreshold{ 2800.0 };
  double                           m_MetalArtifactRadius{ 40.0 };
  double                           m_MetalArtifactSliceMargin{ 4.0 };
  double                           m_MinimumSoftTissueDepth{ 1.5 };
  std::vector<MetalArtifactRegion> m_MetalRegions;

  double m_ChosenBoneThreshold{ 0.0 };
  double m_ChosenSkinThreshold{ 0.0 };
  bool   m_UsedOtsu{ false };
  double m_SoftTissueDepth{ 0.0 };

  typename ThresholdsCalculatorType::Pointer           m_Thresholds;
  typename MandibleFilterType::Pointer                 m_MandibleFilter;
  typename LabelSurfaceFilterType::Pointer             m_BoneSurface;
  typename SkinMaskFilterType::Pointer                 m_SkinMask;
  typename SkinSurfaceFilterType::Pointer              m_SkinSurface;
  PlaneClipMeshFilter::Pointer                         m_SkinClip;
  std::array<MeshConnectivityFilter::Pointer, 3>       m_Connectivity;
  std::array<WindowedSincSmoothMeshFilter::Pointer, 4> m_Smoothing;
  std::array<DecimateMeshFilter::Pointer, 4>           m_Decimation;
};

extern template class CraniofacialSurfacesFilter<itk::Image<short, 3>>;
extern template class CraniofacialSurfacesFilter<itk::Image<unsigned short, 3>>;
extern template class CraniofacialSurfacesFilter<itk::Image<float, 3>>;
} // namespace cf

#endif
