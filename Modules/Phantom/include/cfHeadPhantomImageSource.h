#ifndef cfHeadPhantomImageSource_h
#define cfHeadPhantomImageSource_h

#include "cfHeadPhantomScannerPose.h"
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
 * Scanning conditions (each off by default; without them the output is what it was before they existed):
 * - **Head pose** (SetHeadPose, or SetHeadRotationDegrees and SetHeadTranslation): the rigid map from the subject's
 *   anatomical frame (the frame of the ground truth without a pose) to the scanner frame (the volume's), see
 *   HeadPhantomScannerPose for the order of the rotations. The volume is rendered in the scanner frame (each voxel's
 *   point is mapped back to the anatomical frame to evaluate the anatomy); the automatic field of view is axial and
 *   covers the posed head box; VaultCutHeight and the metal streaks stay in the scanner's axial planes.
 * - **Vertebrae** C1-C3 (HeadPhantomCervicalSpine): bone in the anatomical frame, moving with the head; at the bone
 *   threshold the atlas and the cranium are one connected bone. Not part of the ground truth.
 * - **Head-rest and couch** (HeadRest): fixed in the scanner frame under the head (+y, the patient supine): a
 *   cylindrical trough shell (axis along z, HeadRestInnerRadius, HeadRestThickness, HeadRestHU) placed under the
 *   most posterior point of the posed head's skin (above HeadRestSupportLevel) so that the skin presses
 *   HeadRestPressDepth into it (at the skin threshold head-rest and skin are one component), on a couch top
 *   (CouchThickness: two CouchSkinThickness skins at CouchHU on a foam core) spanning x and z. Both stay below
 * HeadAnatomy::BoneThresholdHU. Whatever of the body would pass through them (the neck, rigid with the head, under a
 * large forward tilt) is cut away. The automatic field of view reaches down to the couch's underside.
 *
 * Without noise and metal, the volume crosses HeadAnatomy::BoneThresholdHU exactly on the ground-truth
 * cranium and mandible surfaces and HeadAnatomy::SkinThresholdHU on the ground-truth skin, with a profile
 * that is linear across one ramp width, so marching cubes recovers them to a fraction of a voxel.
 *
 * Each voxel is a pure function of the parameters and its index (noise from a counter-based generator keyed
 * by NoiseSeed and the voxel's index in the largest possible region), so the output is identical at any
 * thread count. Multithreaded with DynamicThreadedGenerateData; reports progress. It honours a requested region
 * smaller than the largest possible one, so, as with any ITK source, re-rendering after a change of the field of
 * view (pose, spacing, subject) needs UpdateLargestPossibleRegion(): a plain Update() keeps the previous request.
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

  /** Pose of the head in the scanner (default: identity, the anatomical frame). */
  void
  SetHeadPose(const HeadPhantomScannerPose & pose);
  itkGetConstReferenceMacro(HeadPose, HeadPhantomScannerPose);
  /** Angles (degrees) about x, then y, then z (HeadPhantomScannerPose::RotationDegrees). */
  void
  SetHeadRotationDegrees(const itk::Vector<double, 3> & degrees);
  itk::Vector<double, 3>
  GetHeadRotationDegrees() const;
  /** Translation (mm) after the rotation. */
  void
  SetHeadTranslation(const itk::Vector<double, 3> & millimetres);
  itk::Vector<double, 3>
  GetHeadTranslation() const;
  /** Cervical vertebrae C1-C3 as bone (default off). */
  itkSetMacro(Vertebrae, bool);
  itkGetConstMacro(Vertebrae, bool);
  itkBooleanMacro(Vertebrae);
  /** Head-rest and couch under the head (default off). */
  itkSetMacro(HeadRest, bool);
  itkGetConstMacro(HeadRest, bool);
  itkBooleanMacro(HeadRest);

  /** Where the head-rest and the couch lie in the scanner frame (mm), computed by UpdateOutputInformation() when
   * HeadRest is on. The trough's shell is the set of points whose distance from the axis (AxisX, AxisY) along z lies
   * within [InnerRadius, InnerRadius + Thickness] and whose direction from the axis is within HalfAngle (radians) of
   * +y; the couch spans CouchTop <= y <= CouchTop + CouchThickness. */
  struct HeadRestGeometry
  {
    double AxisX{ 0.0 };
    double AxisY{ 0.0 };
    double InnerRadius{ 0.0 };
    double Thickness{ 0.0 };
    double HalfAngle{ 0.0 };
    double CouchTop{ 0.0 };
    double CouchThickness{ 0.0 };
    /** The posed skin point the trough was placed against (scanner frame). */
    Eigen::Vector3d Contact{ Eigen::Vector3d::Zero() };
    /** Signed distances (mm, negative inside) to the trough's shell and to the couch slab. */
    double
    HeadRestDistance(const Eigen::Vector3d & y) const;
    double
    CouchDistance(const Eigen::Vector3d & y) const;
    /** True where the body is cut away: below the couch's top, or beyond the trough's inner surface (plus the press
     * depth) within its arc (the neck, rigid with the head, would pass through them with a large forward tilt). */
    bool
    Clipped(const Eigen::Vector3d & y) const;
    /** True when no point within `radius` of c is Clipped (a conservative test). */
    bool
    ClipFree(const Eigen::Vector3d & c, double radius) const;
    /** The CT value at scanner point y given the body's value there (without them): the body cut where Clipped, then
     * the head-rest's and the couch's values over it, each linear in its distance across [-width, width] (width: the
     * ramp half-width in scanner mm) from air to its HU. */
    double
    Apply(const Eigen::Vector3d & y, double bodyValue, double width) const;
  };
  const HeadRestGeometry &
  GetHeadRestGeometry() const
  {
    return m_HeadRestGeometry;
  }

  /** The head-rest's trough (mm) and its CT value, between the skin and the bone thresholds. */
  static constexpr double HeadRestInnerRadius = 105.0;
  static constexpr double HeadRestThickness = 4.5;
  static constexpr double HeadRestHalfAngleDegrees = 60.0;
  static constexpr double HeadRestPressDepth = 1.5;
  /** The head-rest supports the skin above this height of the anatomical frame (mm, times the subject's vertical
   * scale; the nape is at about -30): the back of the head, not the neck. */
  static constexpr double HeadRestSupportLevel = -40.0;
  static constexpr double HeadRestHU = 150.0;
  /** The couch under the head-rest (carbon-fibre and foam: about +100 HU in CT). */
  static constexpr double CouchThickness = 10.0;
  /** The head-rest stands in its holder this far above the couch top (a trough lying along the couch would make one
   * thick body with it along its whole length). */
  static constexpr double HeadRestCouchGap = 3.0;
  /** Each of the couch top's two carbon-fibre skins (the core between them is foam, below the skin threshold). */
  static constexpr double CouchSkinThickness = 2.0;
  static constexpr double CouchHU = 100.0;

  /** The box (anatomical frame, mm) that the automatic field of view covers for a subject of scale `scale`
   * (HeadPhantomSubject::GetScale): the whole head with a margin, the neck cut at a fixed height. */
  static void
  HeadBox(const Eigen::Vector3d & scale, Eigen::Vector3d & lo, Eigen::Vector3d & hi);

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
  std::uint64_t          m_Seed{ 0 };
  std::uint64_t          m_SubjectIndex{ 0 };
  bool                   m_HasLatentVector{ false };
  LatentVectorType       m_LatentVector;
  double                 m_MouthOpeningDegrees{ std::numeric_limits<double>::quiet_NaN() };
  SpacingType            m_Spacing;
  bool                   m_AutomaticFieldOfView{ true };
  SizeType               m_Size;
  PointType              m_Origin;
  DirectionType          m_Direction;
  double                 m_PartialVolumeWidth{ 0.0 };
  double                 m_NoiseSigma{ 0.0 };
  std::uint64_t          m_NoiseSeed{ 0 };
  double                 m_VaultCutHeight{ std::numeric_limits<double>::infinity() };
  bool                   m_MetalArtifacts{ false };
  HeadPhantomScannerPose m_HeadPose;
  bool                   m_Vertebrae{ false };
  bool                   m_HeadRest{ false };
  HeadRestGeometry       m_HeadRestGeometry;

  /** Places the head-rest against the posed skin of `subject` (inverse prepared). */
  HeadRestGeometry
  PlaceHeadRest(const HeadPhantomSubject & subject) const;

  // Valid during generation (and from GenerateOutputInformation on when the head-rest needs the subject).
  std::unique_ptr<HeadPhantomSubject> m_Subject;
  std::vector<Eigen::Vector3d>        m_Fillings;
};
} // namespace cf

#endif
