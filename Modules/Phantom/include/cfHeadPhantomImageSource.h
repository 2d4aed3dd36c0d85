#ifndef cfHeadPhantomImageSource_h
#define cfHeadPhantomImageSource_h

#include "cfHeadPhantomSubject.h"

#include "itkImage.h"
#include "itkImageSource.h"

#include <limits>
#include <memory>

namespace cf
{
/** \class HeadPhantomImageSource
 * \brief Renders the CT volume (Hounsfield units) of one phantom head subject.
 *
 * The subject is subject `SubjectIndex` of the cohort `Seed`, or an explicit latent vector
 * (SetLatentVector). Geometry: Spacing, and either the automatic field of view (the whole head, axial,
 * the default) or explicit Size, Origin and Direction (oblique scans are possible; physical positions are
 * honoured exactly). Scanner effects: partial-volume ramp width (PartialVolumeWidth, mm; 0 = the largest
 * spacing), Gaussian noise (NoiseSigma, HU), partial coverage (VaultCutHeight: nothing above this z in mm
 * is scanned; axial volumes end there, oblique ones are padded with -1024) and metal streaks from two
 * amalgam fillings (MetalArtifacts).
 *
 * Without noise and metal, the volume crosses HeadAnatomy::BoneThresholdHU exactly on the ground-truth
 * cranium and mandible surfaces and HeadAnatomy::SkinThresholdHU on the ground-truth skin, with a profile
 * that is linear across one ramp width, so marching cubes recovers them to a fraction of a voxel.
 *
 * Each voxel is a pure function of the parameters and its index (noise from a counter-based generator keyed
 * by NoiseSeed and the voxel's index in the largest possible region), so the output is identical at any
 * thread count. Multithreaded with DynamicThreadedGenerateData; reports progress.
 * \ingroup CranioFacePhantom
 */
class HeadPhantomImageSource : public itk::ImageSource<itk::Image<short, 3>>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(HeadPhantomImageSource);

  using Self = HeadPhantomImageSource;
  using OutputImageType = itk::Image<short, 3>;
  using Superclass = itk::ImageSource<OutputImageType>;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;
  using OutputImageRegionType = OutputImageType::RegionType;
  using SpacingType = OutputImageType::SpacingType;
  using SizeType = OutputImageType::SizeType;
  using PointType = OutputImageType::PointType;
  using DirectionType = OutputImageType::DirectionType;
  using LatentVectorType = HeadPhantomLatentModel::VectorType;

  itkNewMacro(Self);
  itkTypeMacro(HeadPhantomImageSource, ImageSource);

  /** Cohort seed and subject index (ignored when a latent vector is set). */
  itkSetMacro(Seed, std::uint64_t);
  itkGetConstMacro(Seed, std::uint64_t);
  itkSetMacro(SubjectIndex, std::uint64_t);
  itkGetConstMacro(SubjectIndex, std::uint64_t);
  /** An explicit subject; throws when the vector has the wrong size or NaNs. */
  void
  SetLatentVector(const LatentVectorType & z);
  void
  ClearLatentVector();
  bool
  HasLatentVector() const
  {
    return m_HasLatentVector;
  }
  /** The subject's mouth opening in degrees instead of its own (HeadPhantomSubject::SetMouthOpeningDegrees: 0 or
   * less is a closed bite); NaN (default) keeps the subject's. */
  itkSetMacro(MouthOpeningDegrees, double);
  itkGetConstMacro(MouthOpeningDegrees, double);
  /** The subject that is (or will be) rendered. */
  HeadPhantomSubject
  MakeSubject() const;

  /** Voxel spacing in mm (default 1 mm); must be positive. */
  itkSetMacro(Spacing, SpacingType);
  itkGetConstReferenceMacro(Spacing, SpacingType);
  void
  SetSpacing(double s)
  {
    SpacingType sp;
    sp.Fill(s);
    this->SetSpacing(sp);
  }
  /** When on (default), Size/Origin/Direction are computed to cover the whole head axially. */
  itkSetMacro(AutomaticFieldOfView, bool);
  itkGetConstMacro(AutomaticFieldOfView, bool);
  itkBooleanMacro(AutomaticFieldOfView);
  itkSetMacro(Size, SizeType);
  itkGetConstReferenceMacro(Size, SizeType);
  itkSetMacro(Origin, PointType);
  itkGetConstReferenceMacro(Origin, PointType);
  itkSetMacro(Direction, DirectionType);
  itkGetConstReferenceMacro(Direction, DirectionType);

  /** Partial-volume ramp width in mm; 0 (default) uses the largest spacing. */
  itkSetMacro(PartialVolumeWidth, double);
  itkGetConstMacro(PartialVolumeWidth, double);
  /** Standard deviation of additive Gaussian noise (HU), default 0. */
  itkSetMacro(NoiseSigma, double);
  itkGetConstMacro(NoiseSigma, double);
  /** Key of the noise; default 0 means "derived from Seed and SubjectIndex". */
  itkSetMacro(NoiseSeed, std::uint64_t);
  itkGetConstMacro(NoiseSeed, std::uint64_t);
  /** Height (z, mm) above which the scan has no data; +infinity (default) covers the whole head. */
  itkSetMacro(VaultCutHeight, double);
  itkGetConstMacro(VaultCutHeight, double);
  /** Amalgam fillings in two molars with streak artifacts in the axial slices through them. */
  itkSetMacro(MetalArtifacts, bool);
  itkGetConstMacro(MetalArtifacts, bool);
  itkBooleanMacro(MetalArtifacts);

  /** Padding value for voxels outside the scanned range (oblique partial scans). */
  static constexpr short PaddingValue = -1024;

protected:
  HeadPhantomImageSource();
  ~HeadPhantomImageSource() override = default;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;
  void
  VerifyPreconditions() ITKv5_CONST override;
  void
  GenerateOutputInformation() override;
  void
  BeforeThreadedGenerateData() override;
  void
  DynamicThreadedGenerateData(const OutputImageRegionType & region) override;
  void
  AfterThreadedGenerateData() override;

private:
  std::uint64_t    m_Seed{ 0 };
  std::uint64_t    m_SubjectIndex{ 0 };
  bool             m_HasLatentVector{ false };
  LatentVectorType m_LatentVector;
  double           m_MouthOpeningDegrees{ std::numeric_limits<double>::quiet_NaN() };
  SpacingType      m_Spacing;
  bool             m_AutomaticFieldOfView{ true };
  SizeType         m_Size;
  PointType        m_Origin;
  DirectionType    m_Direction;
  double           m_PartialVolumeWidth{ 0.0 };
  double           m_NoiseSigma{ 0.0 };
  std::uint64_t    m_NoiseSeed{ 0 };
  double           m_VaultCutHeight{ std::numeric_limits<double>::infinity() };
  bool             m_MetalArtifacts{ false };

  // Valid during generation.
  std::unique_ptr<HeadPhantomSubject> m_Subject;
  std::vector<Eigen::Vector3d>        m_Fillings;
};
} // namespace cf

#endif
