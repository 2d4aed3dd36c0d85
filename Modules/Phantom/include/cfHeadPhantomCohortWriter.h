#ifndef cfHeadPhantomCohortWriter_h
#define cfHeadPhantomCohortWriter_h

#include "cfHeadPhantomGroundTruth.h"
#include "cfHeadPhantomSubject.h"

#include "itkImage.h"
#include "itkProcessObject.h"

#include <array>
#include <cstdint>
#include <limits>
#include <string>

namespace cf
{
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

  /** Isotropic voxel spacing (mm, > 0; default 1). */
  itkSetMacro(Spacing, double);
  itkGetConstMacro(Spacing, double);
  /** Gaussian noise (HU, >= 0; default 0). */
  itkSetMacro(NoiseSigma, double);
  itkGetConstMacro(NoiseSigma, double);
  /** Standard deviation (mm, >= 0; default 0 = none) of the Gaussian point-spread function. */
  itkSetMacro(BlurSigma, double);
  itkGetConstMacro(BlurSigma, double);
  /** Partial-volume ramp width (mm, >= 0; 0 = the spacing). */
  itkSetMacro(PartialVolumeWidth, double);
  itkGetConstMacro(PartialVolumeWidth, double);
  /** Nothing above this height (z, mm) is scanned; +infinity (default) = whole head. */
  itkSetMacro(VaultCutHeight, double);
  itkGetConstMacro(VaultCutHeight, double);
  itkSetMacro(MetalArtifacts, bool);
  itkGetConstMacro(MetalArtifacts, bool);
  itkBooleanMacro(MetalArtifacts);
  /** Subject `index` of the seed as the writer renders it (with the mouth opening override, if any). */
  HeadPhantomSubject
  MakeSubject(std::uint64_t index) const;
  /** Every subject's mouth opening in degrees instead of its own (HeadPhantomSubject::SetMouthOpeningDegrees; 0 or
   * less: a closed bite); NaN (default) keeps each subject's. */
  itkSetMacro(MouthOpeningDegrees, double);
  itkGetConstMacro(MouthOpeningDegrees, double);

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
  double                     m_Spacing{ 1.0 };
  double                     m_NoiseSigma{ 0.0 };
  double                     m_BlurSigma{ 0.0 };
  double                     m_PartialVolumeWidth{ 0.0 };
  double                     m_VaultCutHeight{ std::numeric_limits<double>::infinity() };
  double                     m_MouthOpeningDegrees{ std::numeric_limits<double>::quiet_NaN() };
  bool                       m_MetalArtifacts{ false };
  VolumeFormatEnum           m_VolumeFormat{ VolumeFormatEnum::NRRD };
  bool                       m_FullResolutionMeshes{ true };
  std::string                m_MeshExtension{ ".vtk" };
  std::uint64_t              m_NumberOfSubjectsWritten{ 0 };
  std::uint64_t              m_NumberOfSubjectsSkipped{ 0 };
  std::array<std::size_t, 3> m_LastVolumeSize{ { 0, 0, 0 } };
};
} // namespace cf

#endif
