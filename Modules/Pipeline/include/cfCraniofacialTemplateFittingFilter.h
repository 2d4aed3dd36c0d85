#ifndef cfCraniofacialTemplateFittingFilter_h
#define cfCraniofacialTemplateFittingFilter_h

// cfTriangleMesh.h first: it includes the system Eigen before any ITK header (Documentation/Architecture.md).
#include "cfTriangleMesh.h"

#include "cfCraniofacialSurfacesFilter.h"
#include "cfCraniofacialTemplates.h"
#include "cfMeshToMeshRegistrationFilter.h"
#include "cfTemplateBoneSplitFilter.h"

#include "itkImageToMeshFilter.h"

#include <array>

namespace cf
{
/** \class CraniofacialTemplateFittingFilter
 * \brief From a head CT to the generic templates fitted onto it: fitted cranium (output 0), mandible (1), face (2).
 *
 * The fitting step of the method (paper §2.2) for one subject, as a mini-pipeline:
 *
 *   CT → CraniofacialSurfacesFilter → cranium, mandible, skin surfaces
 *        → MeshToMeshRegistrationFilter × 3 (cranium template → cranium, mandible → mandible, face → skin)
 *
 * Each output has the template's vertices and triangles (dense correspondence) plus the point arrays "Distance"
 * and "Valid" of the registration. Subject landmarks (optional, paired by label) are split by the templates: a
 * cranium landmark guides only the cranium fit, a soft-tissue one only the face fit. Every inner filter re-runs
 * only when its own inputs or parameters change: GetSurfacesFilter() and GetRegistrationFilter(part) set their
 * options, and a change of, e.g., the face fit's landmark weight re-runs the face fit alone (GetMTime() includes
 * the inner filters').
 *
 * Every fit starts by itself from any scanner frame: the cranium's by the pose search (cf::TemplatePoseSearch), the
 * mandible's from the cranium's fitted pose (StartFromCraniumPose), the face's from the face template carried by the
 * cranium's and the mandible's fits when they can carry it (CarryWithFits, CanCarry; FaceStartsFromBones), else from
 * the cranium's pose; three
 * paired landmarks start a fit instead of the pose. A mandible that the surface stage cannot separate from the cranium
 * (teeth in occlusion, condyles in their fossae), or whose separated part is not where the cranium's fit puts the
 * mandible template, is split from it by the cranium and mandible templates fitted together
 * (cf::TemplateBoneSplitFilter, GetBoneSplitFilter(); GetMandibleSplitByTemplates() says when). Explicitly instantiated
 * for 3D short and float images. \ingroup CranioFacePipeline
 */
template <typename TInputImage>
class CraniofacialTemplateFittingFilter : public itk::ImageToMeshFilter<TInputImage, TriangleMesh>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(CraniofacialTemplateFittingFilter);

  using Self = CraniofacialTemplateFittingFilter;
  using Superclass = itk::ImageToMeshFilter<TInputImage, TriangleMesh>;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(CraniofacialTemplateFittingFilter, ImageToMeshFilter);

  using InputImageType = TInputImage;
  using SurfacesFilterType = CraniofacialSurfacesFilter<TInputImage>;
  using RegistrationFilterType = MeshToMeshRegistrationFilter;

  /** Name of the input in error messages (the CLI passes the file name); "CT image" by default. */
  itkSetStringMacro(InputName);
  itkGetStringMacro(InputName);

  /** The generic templates and their landmarks. */
  void
  SetTemplates(const CraniofacialTemplates & templates);
  const CraniofacialTemplates &
  GetTemplates() const
  {
    return m_Templates;
  }

  /** The subject's landmarks (LPS), any labels; those the templates do not have are ignored. Empty = none. */
  void
  SetSubjectLandmarks(const LandmarkList & landmarks);
  const LandmarkList &
  GetSubjectLandmarks() const
  {
    return m_SubjectLandmarks;
  }

  /** Is there a head in the scan? The first fit that looks for the skull (the cranium's, or the cranium and mandible
   * templates' together for a closed bite) must, when it starts from the pose search, put at least this fraction of
   * the template near bone (RegistrationSummary::PoseSearchScore; the scores of a chest, a partial and a whole head
   * are in Documentation/FitCraniofacialCohort.md). Default 0.25; 0 turns the check off. */
  itkSetClampMacro(MinimumPoseSearchScore, double, 0.0, 1.0);
  itkGetConstMacro(MinimumPoseSearchScore, double);
  /** Is the jaw in the scan? At least this fraction of the mandible template, placed by that fit, must lie inside the
   * image's field of view (a scan of the vault only has none of it there). Default 0.5; 0 turns the check off. */
  itkSetClampMacro(MinimumMandibleInFieldOfView, double, 0.0, 1.0);
  itkGetConstMacro(MinimumMandibleInFieldOfView, double);

  /** The face's fit starts from the face template carried by the bones' fits (CarryWithFits: soft tissue follows
   * bone, so the face starts in the skull's correspondence) rather than from the cranium's pose, from which the
   * distance terms let the template slide along the skin, when those fits can carry it (CanCarry: they cover their
   * templates and lie on the bone). Default on; Modules/Pipeline/README.md compares the two. */
  itkSetMacro(FaceStartsFromBones, bool);
  itkGetConstMacro(FaceStartsFromBones, bool);
  itkBooleanMacro(FaceStartsFromBones);
  /** After Update(): whether the face's fit started from the carried template (FaceStartsFromBones, and the bones'
   * fits could carry it: CanCarry), or from the cranium's pose. */
  itkGetConstMacro(FaceStartedFromBones, bool);

  /** Threads of the registrations (0 = ITK's default); results do not depend on it. */
  itkSetMacro(NumberOfThreads, unsigned int);
  itkGetConstMacro(NumberOfThreads, unsigned int);

  /** The inner filters, to set their options and read their results. */
  SurfacesFilterType *
  GetSurfacesFilter()
  {
    return m_Surfaces;
  }
  RegistrationFilterType *
  GetRegistrationFilter(CraniofacialPart part)
  {
    return m_Registration[static_cast<unsigned int>(part)];
  }
  const RegistrationFilterType *
  GetRegistrationFilter(CraniofacialPart part) const
  {
    return m_Registration[static_cast<unsigned int>(part)];
  }
  /** Figures of the last fit of a part. */
  const RegistrationSummary &
  GetSummary(CraniofacialPart part) const
  {
    return this->GetRegistrationFilter(part)->GetSummary();
  }
  /** The split of a closed bite, used when the surface stage finds no mandible of its own. */
  TemplateBoneSplitFilter *
  GetBoneSplitFilter()
  {
    return m_BoneSplit;
  }
  /** Whether the last Update() split cranium and mandible by the templates (the image could not). */
  itkGetConstMacro(MandibleSplitByTemplates, bool);
  /** Wall-clock seconds of the surface stage in the last Update() (0 when it did not re-run). */
  itkGetConstMacro(SurfaceSeconds, double);

  TriangleMesh *
  GetOutput(CraniofacialPart part)
  {
    return static_cast<TriangleMesh *>(this->itk::ProcessObject::GetOutput(static_cast<unsigned int>(part)));
  }

  itk::ModifiedTimeType
  GetMTime() const override;

protected:
  CraniofacialTemplateFittingFilter();
  ~CraniofacialTemplateFittingFilter() override = default;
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
  /** With FaceStartsFromBones, when the cranium's and the mandible's fits can carry the face template (CanCarry): the
   * face's fit given the carried template, its landmarks and the cranium's similarity as its start (the same carried
   * template again does not re-run it). Returns whether it did. */
  bool
  StartFaceFromBones();
  TriangleMesh::IndexType
  NumberOfCraniumTemplatePoints() const;
  /** The mandible template placed where `headFit` (the cranium's fit, or the joint fit's mandible part) put it. */
  TriangleMesh::Pointer
  PlacedMandibleTemplate(const RegistrationFilterType & headFit) const;
  /** Throws, naming the input, when the fit that looked for the skull did not find one (MinimumPoseSearchScore) or
   * puts the jaw outside the scan (MinimumMandibleInFieldOfView). */
  void
  CheckTheHeadIsInTheScan(const RegistrationFilterType & headFit) const;
  /** Of the image's mandible and other bone, the pieces that lie where the cranium's fit puts the mandible template,
   * if they cover it; null otherwise. */
  TriangleMesh::Pointer
  FindMandibleWhereTheCraniumPutsIt(const TriangleMesh & candidates) const;

  std::string           m_InputName{ "CT image" };
  CraniofacialTemplates m_Templates;
  LandmarkList          m_SubjectLandmarks;
  unsigned int          m_NumberOfThreads{ 0 };
  double                m_MinimumPoseSearchScore{ 0.25 };
  double                m_MinimumMandibleInFieldOfView{ 0.5 };
  double                m_SurfaceSeconds{ 0.0 };
  bool                  m_MandibleSplitByTemplates{ false };
  bool                  m_FaceStartsFromBones{ FaceStartsFromBonesByDefault };
  bool                  m_FaceStartedFromBones{ false };
  /** Per part, the template's landmarks paired with the subject's (template positions). */
  std::array<LandmarkList, NumberOfCraniofacialParts> m_PairedTemplateLandmarks;

  typename SurfacesFilterType::Pointer                                   m_Surfaces;
  TemplateBoneSplitFilter::Pointer                                       m_BoneSplit;
  std::array<RegistrationFilterType::Pointer, NumberOfCraniofacialParts> m_Registration;
};

extern template class CraniofacialTemplateFittingFilter<itk::Image<short, 3>>;
extern template class CraniofacialTemplateFittingFilter<itk::Image<float, 3>>;
} // namespace cf

#endif
