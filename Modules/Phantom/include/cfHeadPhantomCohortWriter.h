#ifndef cfHeadPhantomCohortWriter_h
#define cfHeadPhantomCohortWriter_h

#include "cfHeadPhantomGroundTruth.h"
#include "cfHeadPhantomScannerPose.h"
#include "cfHeadPhantomSubject.h"

#include "itkImage.h"
#include "itkProcessObject.h"
#include "itkVector.h"

#include <array>
#include <cstdint>
#include <limits>
#include <string>

namespace cf
{
/** The files of one phantom subject to write; an empty path is not written. \ingroup CranioFacePhantom */
struct HeadPhantomSubjectFiles
{
  std::string Volume;                  ///< the CT in HU (short), by extension (.nrrd, .nhdr, .mha, .mhd, .nii.gz, .nii)
  std::string DICOMFolder;             ///< the CT as a DICOM series (one file per slice) in a new or empty folder
  std::string Cranium, Mandible, Skin; ///< full-resolution ground truth
  std::string CraniumTemplate, MandibleTemplate, FaceTemplate; ///< template resolution, dense correspondence
  std::string Landmarks;                                       ///< the landmarks (.mrk.json or .fcsv, LPS)
  std::string Description;                                     ///< subject.json

  /** Whether any file needs the CT rendered (the volume, or the description, which records its geometry). */
  bool
  NeedsVolume() const
  {
    return !Volume.empty() || !DICOMFolder.empty() || !Description.empty();
  }
  /** Whether any file needs the full-resolution ground truth. */
  bool
  NeedsFullResolution() const
  {
    return !Cranium.empty() || !Mandible.empty() || !Skin.empty();
  }
  /** Whether any file needs the ground truth. */
  bool
  NeedsGroundTruth() const
  {
    return this->NeedsFullResolution() || !CraniumTemplate.empty() || !MandibleTemplate.empty() ||
           !FaceTemplate.empty() || !Landmarks.empty() || !Description.empty();
  }
};

/** \class HeadPhantomCohortWriter
 * \brief Writes phantom subjects (CT volume and ground truth) as one folder each, and the generic templates.
 *
 * Update() writes subjects FirstIndex .. FirstIndex + NumberOfSubjects - 1 of the cohort Seed into
 * OutputDirectory (created when missing; its parent must exist), one folder per subject named
 * SubjectFolderName(index):
 *
 * | file | content |
 * |---|---|
 * | `ct.nrrd` or `ct_dicom/` | CT volume in HU (VolumeFormat), LPS geometry |
 * | `cranium.vtk`, `mandible.vtk`, `skin.vtk` | full-resolution ground truth (unless FullResolutionMeshes is off) |
 * | `cranium_template.vtk`, `mandible_template.vtk`, `face_template.vtk` | template resolution, dense correspondence;
 * point data `region` on the face | | `landmarks.mrk.json` | the 36 landmarks, Slicer markups (LPS) | | `subject.json`
 * | seed, index, sex, latent vector with factor names, measures, scanner, volume geometry, files |
 *
 * (mesh extension: MeshExtension). Each folder is written under a hidden temporary name beside it and
 * renamed when complete, so a folder with the final name is always complete; a later run with the same
 * parameters skips it (resume), and a folder written with other parameters (seed, scanner) is an error rather
 * than a silently mixed cohort. Hidden temporary folders of interrupted runs are removed.
 *
 * The scanner parameters are those of HeadPhantomImageSource, plus BlurSigma: a Gaussian point-spread
 * function (mm) applied to the noise-free volume before the noise, as in a real scanner (blurring after the
 * noise would shrink it). The output is identical at any thread count.
 *
 * Scanning conditions (all off by default, when the cohort is what it was before they existed): each subject's head
 * pose (HeadRotationDegrees and HeadTranslation plus, per subject, angles uniform in +-MaximumRotationDegrees about
 * each axis and offsets uniform in +-MaximumTranslation along each), a closed bite (mouth opening
 * ClosedBiteMouthOpeningDegrees) for ClosedJawFraction of the subjects, fillings with streaks (MetalArtifacts) for
 * FillingFraction of them, Vertebrae, HeadRest (see HeadPhantomImageSource) and SliceSpacing (the z spacing). The
 * per-subject draws (GetScanningConditions) are pure functions of Seed and the subject index: the same whatever
 * FirstIndex, the count or the threads. The fractions use a low-discrepancy sequence (frac(u + index * alpha) <
 * fraction, u drawn from the seed, alpha an irrational number per condition), so that any run of n consecutive
 * subjects has the fraction's count to within about 2. With a pose every file of a subject folder describes its
 * volume, in the scanner frame: meshes and landmarks are posed, and subject.json records the pose
 * (`scanningConditions`: angles, translation, the 4x4 anatomical-to-scanner matrix, and the other conditions).
 *
 * WriteTemplates() writes the generic templates: the mean subject's template-resolution meshes, their
 * landmarks (with the template vertex ids in `template.json`) and the face region labels.
 *
 * Progress: one share per subject; the CT rendering is observed within it.
 * \ingroup CranioFacePhantom
 */
class HeadPhantomCohortWriter : public itk::ProcessObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(HeadPhantomCohortWriter);

  using Self = HeadPhantomCohortWriter;
  using Superclass = itk::ProcessObject;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;
  using ImageType = itk::Image<short, 3>;
  using VectorType = itk::Vector<double, 3>;

  itkNewMacro(Self);
  itkTypeMacro(HeadPhantomCohortWriter, ProcessObject);

  enum class VolumeFormatEnum
  {
    NRRD,
    DICOM
  };

  /** Folder receiving the subject folders. */
  itkSetStringMacro(OutputDirectory);
  itkGetStringMacro(OutputDirectory);
  itkSetMacro(Seed, std::uint64_t);
  itkGetConstMacro(Seed, std::uint64_t);
  itkSetMacro(FirstIndex, std::uint64_t);
  itkGetConstMacro(FirstIndex, std::uint64_t);
  /** At least 1. */
  itkSetMacro(NumberOfSubjects, std::uint64_t);
  itkGetConstMacro(NumberOfSubjects, std::uint64_t);

  /** How every CT of the cohort is acquired: the scanner (HeadPhantomImageSource's parameters plus BlurSigma) and
   * the scanning conditions (SliceSpacing onwards; all off by default). One struct so that a caller (the HeadPhantom
   * CLI) declares, defaults and applies them together; the setters below set one field each. */
  struct AcquisitionSettings
  {
    double Spacing{ 1.0 };            ///< isotropic voxel spacing (mm, > 0)
    double NoiseSigma{ 0.0 };         ///< Gaussian noise (HU, >= 0)
    double BlurSigma{ 0.0 };          ///< standard deviation (mm, >= 0; 0 = none) of the Gaussian point-spread function
    double PartialVolumeWidth{ 0.0 }; ///< partial-volume ramp width (mm, >= 0; 0 = the spacing)
    /** Nothing above this height (z, mm) is scanned; +infinity = whole head. */
    double VaultCutHeight{ std::numeric_limits<double>::infinity() };
    /** Every subject's mouth opening in degrees instead of its own (HeadPhantomSubject::SetMouthOpeningDegrees; 0 or
     * less: a closed bite); NaN keeps each subject's. */
    double MouthOpeningDegrees{ std::numeric_limits<double>::quiet_NaN() };
    bool   MetalArtifacts{ false };
    /** Slice spacing (mm along z; > 0, or 0 for Spacing): anisotropic voxels Spacing x Spacing x SliceSpacing, as
     * clinical CTs have. */
    double SliceSpacing{ 0.0 };
    /** The head pose every subject starts from (degrees about x, y, z, HeadPhantomScannerPose; mm). */
    VectorType HeadRotationDegrees{ 0.0 };
    VectorType HeadTranslation{ 0.0 };
    double     MaximumRotationDegrees{ 0.0 }; ///< per subject, each angle is drawn uniform in +- this (0-180)
    double     MaximumTranslation{ 0.0 };     ///< per subject, each offset is drawn uniform in +- this (mm, >= 0)
    /** The fraction of subjects (0-1) rendered with a closed bite, ClosedBiteMouthOpeningDegrees. */
    double ClosedJawFraction{ 0.0 };
    /** The fraction of subjects (0-1) with two amalgam fillings and their streaks (all with MetalArtifacts on). */
    double FillingFraction{ 0.0 };
    bool   Vertebrae{ false }; ///< cervical vertebrae C1-C3 in every volume
    bool   HeadRest{ false };  ///< head-rest and couch in every volume
  };
  /** All the acquisition settings at once (checked by CheckParameters, as the single setters). */
  void
  SetAcquisition(const AcquisitionSettings & settings);
  const AcquisitionSettings &
  GetAcquisition() const
  {
    return m_Acquisition;
  }

// One acquisition field: Set (Modified() when it changes) and Get.
#define cfAcquisitionSetGetMacro(name, type)                                                                           \
  void Set##name(type value)                                                                                           \
  {                                                                                                                    \
    if (!(m_Acquisition.name == value))                                                                                \
    {                                                                                                                  \
      m_Acquisition.name = value;                                                                                      \
      this->Modified();                                                                                                \
    }                                                                                                                  \
  }                                                                                                                    \
  type Get##name() const                                                                                               \
  {                                                                                                                    \
    return m_Acquisition.name;                                                                                         \
  }
  cfAcquisitionSetGetMacro(Spacing, double);
  cfAcquisitionSetGetMacro(NoiseSigma, double);
  cfAcquisitionSetGetMacro(BlurSigma, double);
  cfAcquisitionSetGetMacro(PartialVolumeWidth, double);
  cfAcquisitionSetGetMacro(VaultCutHeight, double);
  cfAcquisitionSetGetMacro(MetalArtifacts, bool);
  itkBooleanMacro(MetalArtifacts);
  cfAcquisitionSetGetMacro(MouthOpeningDegrees, double);
  cfAcquisitionSetGetMacro(SliceSpacing, double);
  cfAcquisitionSetGetMacro(HeadRotationDegrees, VectorType);
  cfAcquisitionSetGetMacro(HeadTranslation, VectorType);
  cfAcquisitionSetGetMacro(MaximumRotationDegrees, double);
  cfAcquisitionSetGetMacro(MaximumTranslation, double);
  cfAcquisitionSetGetMacro(ClosedJawFraction, double);
  cfAcquisitionSetGetMacro(FillingFraction, double);
  cfAcquisitionSetGetMacro(Vertebrae, bool);
  itkBooleanMacro(Vertebrae);
  cfAcquisitionSetGetMacro(HeadRest, bool);
  itkBooleanMacro(HeadRest);
#undef cfAcquisitionSetGetMacro

  /** Subject `index` of the seed as the writer renders it (with the mouth opening override, if any, or its closed
   * bite, and its vertebrae). */
  HeadPhantomSubject
  MakeSubject(std::uint64_t index) const;

  /** The mouth opening of a closed bite (HeadPhantomSubject::SetMouthOpeningDegrees: teeth pressed together). */
  static constexpr double ClosedBiteMouthOpeningDegrees = -2.0;
  /** The "clinical" conditions (SetClinicalScanningConditions): what a clinical head CT database must show. */
  static constexpr double ClinicalMaximumRotationDegrees = 45.0;
  static constexpr double ClinicalMaximumTranslation = 150.0;
  static constexpr double ClinicalClosedJawFraction = 0.5;
  static constexpr double ClinicalFillingFraction = 1.0 / 3.0;
  /** Rotations up to ClinicalMaximumRotationDegrees, translations up to ClinicalMaximumTranslation, closed jaws in
   * ClinicalClosedJawFraction and fillings in ClinicalFillingFraction of the subjects, head-rest and couch,
   * vertebrae. */
  void
  SetClinicalScanningConditions();

  /** What one subject is scanned with. */
  struct ScanningConditions
  {
    HeadPhantomScannerPose Pose;
    bool                   ClosedBite{ false };
    bool                   Fillings{ false };
    bool                   Vertebrae{ false };
    bool                   HeadRest{ false };
  };
  /** The conditions of subject `index` (drawn from Seed and index only). */
  ScanningConditions
  GetScanningConditions(std::uint64_t index) const;
  /** True when any scanning condition is asked for (then subject.json has `scanningConditions`). */
  bool
  HasScanningConditions() const;
  /** The ground truth of subject `index` in the frame of its volume (posed when it has a pose). */
  HeadPhantomGroundTruth
  ComputeGroundTruth(std::uint64_t index, bool fullResolution) const;

  itkSetEnumMacro(VolumeFormat, VolumeFormatEnum);
  itkGetEnumMacro(VolumeFormat, VolumeFormatEnum);
  /** Also write cranium, mandible and skin at full resolution (default on; ~480k vertices in all). */
  itkSetMacro(FullResolutionMeshes, bool);
  itkGetConstMacro(FullResolutionMeshes, bool);
  itkBooleanMacro(FullResolutionMeshes);
  /** Mesh file extension: .vtk (default), .vtp, .stl, .ply or .obj (the last three drop the region array). */
  itkSetStringMacro(MeshExtension);
  itkGetStringMacro(MeshExtension);

  /** After Update(): subjects written and subjects skipped because their folder was complete. */
  itkGetConstMacro(NumberOfSubjectsWritten, std::uint64_t);
  itkGetConstMacro(NumberOfSubjectsSkipped, std::uint64_t);
  /** Size (voxels) of the last volume rendered; zeros before. */
  const std::array<std::size_t, 3> &
  GetLastVolumeSize() const
  {
    return m_LastVolumeSize;
  }

  /** `subject_00042`. */
  static std::string
  SubjectFolderName(std::uint64_t index);

  /** Throws naming the parameter when one is impossible (spacing, noise, blur, count, extension). */
  void
  CheckParameters() const;

  /** The CT volume of subject `index` of cohort Seed with the scanner parameters; progress is reported as
   * this object's progress between `progressStart` and `progressEnd`. */
  ImageType::Pointer
  RenderVolume(std::uint64_t index, float progressStart = 0.0f, float progressEnd = 1.0f);

  /** The landmarks of a ground truth as a Slicer markups file (.mrk.json) or .fcsv, LPS. */
  static void
  WriteLandmarks(const HeadPhantomGroundTruth & truth, const std::string & path);

  /** subject.json: seed, index, sex, latent vector with factor names and descriptions, measures, scanner
   * parameters; `volume` (may be null) adds its geometry, `files` lists the files of the folder. */
  void
  WriteSubjectDescription(const HeadPhantomSubject & subject, std::uint64_t index, const HeadPhantomGroundTruth & truth,
                          const ImageType * volume, const std::string & path) const;

  /** Writes the files of subject `index` that `files` names, and no more: the CT is rendered only when a volume or the
   * description is asked for, the ground truth only when a mesh, the landmarks or the description is (full resolution
   * only for full-resolution meshes). The description is written last. Progress between `progressStart` and
   * `progressEnd`. GetLastVolumeSize() gives the rendered volume's size. */
  void
  WriteSubjectFiles(std::uint64_t index, const HeadPhantomSubjectFiles & files, float progressStart = 0.0f,
                    float progressEnd = 1.0f);

  /** The generic templates (mean subject) into `folder` (created; must not exist or be empty), written under
   * a temporary name and renamed when complete: cranium_template, mandible_template, face_template (with
   * `region`), landmarks.mrk.json, template.json (landmark parts and template vertex ids, region names). */
  static void
  WriteTemplates(const std::string & folder, const std::string & meshExtension = ".vtk");

  void
  Update() override;

protected:
  HeadPhantomCohortWriter();
  ~HeadPhantomCohortWriter() override = default;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;
  void
  GenerateData() override;

private:
  /** True when `folder` holds this subject written with these parameters; throws when it holds another. */
  bool
  IsComplete(const std::string & folder, std::uint64_t index) const;
  void
  WriteSubject(std::uint64_t index, const std::string & folder, float progressStart, float progressEnd);
  std::string
  ScannerDescription() const;
  static bool
  MeshFileWriterExtensionIsKnown(const std::string & extension);

  std::string                m_OutputDirectory;
  std::uint64_t              m_Seed{ 0 };
  std::uint64_t              m_FirstIndex{ 0 };
  std::uint64_t              m_NumberOfSubjects{ 1 };
  AcquisitionSettings        m_Acquisition;
  VolumeFormatEnum           m_VolumeFormat{ VolumeFormatEnum::NRRD };
  bool                       m_FullResolutionMeshes{ true };
  std::string                m_MeshExtension{ ".vtk" };
  std::uint64_t              m_NumberOfSubjectsWritten{ 0 };
  std::uint64_t              m_NumberOfSubjectsSkipped{ 0 };
  std::array<std::size_t, 3> m_LastVolumeSize{ { 0, 0, 0 } };
};
} // namespace cf

#endif
