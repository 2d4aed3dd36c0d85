#ifndef cfCraniofacialSurfacesFittingFilter_h
#define cfCraniofacialSurfacesFittingFilter_h

// cfTriangleMesh.h first: it includes the system Eigen before any ITK header (Documentation/Architecture.md).
#include "cfTriangleMesh.h"

#include "cfCraniofacialTemplates.h"
#include "cfMeshToMeshRegistrationFilter.h"

#include "itkProcessObject.h"

#include <array>
#include <string>

namespace cf
{
/** \class CraniofacialSurfacesFittingFilter
 * \brief A subject's surfaces of some parts (cranium, mandible, skin) → those parts in dense correspondence with
 * the templates: fitted cranium (output 0), mandible (1), face (2).
 *
 * The surface-input counterpart of CraniofacialTemplateFittingFilter (which starts from the CT). Each part is given
 * as a mesh that is either already fitted — it has the part's fitted vertex count (SetFittedNumberOfPoints; by
 * default the template's): it passes through unchanged — or a raw surface (another vertex count, e.g. from
 * CraniofacialSurfaces or another program), onto which the part's template is fitted. The cranium's fit starts by
 * the pose search (or three paired landmarks), the mandible's from the cranium's fitted pose when the cranium was
 * fitted here, the face's from the face template carried by the cranium and the mandible (fitted here or given
 * fitted; CarryWithFits, FaceStartsFromBones) when both are there, else from the cranium's pose. Subject landmarks
 * (optional, any labels) are split by the templates as in CraniofacialTemplateFittingFilter. Templates are needed only
 * for raw surfaces; a part that is not given has an empty output.
 *
 * GetRegistrationFilter(part) sets each fit's options; GetFitted(part) says whether the last Update() fitted the part
 * (false: passed through, or not given). \ingroup CranioFacePipeline */
class CraniofacialSurfacesFittingFilter : public itk::ProcessObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(CraniofacialSurfacesFittingFilter);

  using Self = CraniofacialSurfacesFittingFilter;
  using Superclass = itk::ProcessObject;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;
  itkNewMacro(Self);
  itkTypeMacro(CraniofacialSurfacesFittingFilter, ProcessObject);

  using RegistrationFilterType = MeshToMeshRegistrationFilter;

  /** The generic templates and their landmarks (needed when a surface is raw). */
  void
  SetTemplates(const CraniofacialTemplates & templates);
  const CraniofacialTemplates &
  GetTemplates() const
  {
    return m_Templates;
  }
  /** How the templates are named in the error a raw surface without them gives (a CLI names its option). */
  itkSetStringMacro(TemplatesName);
  itkGetStringMacro(TemplatesName);

  /** The subject's landmarks (LPS), any labels; those the templates do not have are ignored. */
  void
  SetSubjectLandmarks(const LandmarkList & landmarks);

  /** The subject's surface of a part (null: the part is not given), and its name in messages (e.g. the file). */
  void
  SetSurface(CraniofacialPart part, const TriangleMesh * surface, const std::string & name = "");
  const TriangleMesh *
  GetSurface(CraniofacialPart part) const;

  /** The vertex count of a part's mesh that is already in correspondence with the template (e.g. a model's template
   * vertex count, when the templates are not at hand); 0 (default): the template's. With templates set, the two
   * must agree: otherwise the templates are not the ones the count stands for, and Update() throws. */
  void
  SetFittedNumberOfPoints(CraniofacialPart part, TriangleMesh::IndexType count);

  /** The face's fit starts from the face template carried by the cranium and the mandible when both are given and can
   * carry it (CanCarry; as CraniofacialTemplateFittingFilter's; default FaceStartsFromBonesByDefault). */
  itkSetMacro(FaceStartsFromBones, bool);
  itkGetConstMacro(FaceStartsFromBones, bool);
  itkBooleanMacro(FaceStartsFromBones);
  /** After Update(): whether the face's fit started from the carried template (else from the cranium's pose or its
   * own pose search; false when the face was not fitted). */
  itkGetConstMacro(FaceStartedFromBones, bool);

  /** Whether the last Update() fitted the part's template (false: the mesh was already fitted, or not given). */
  bool
  GetFitted(CraniofacialPart part) const
  {
    return m_Fitted[static_cast<unsigned int>(part)];
  }

  RegistrationFilterType *
  GetRegistrationFilter(CraniofacialPart part)
  {
    return m_Registration[static_cast<unsigned int>(part)];
  }

  TriangleMesh *
  GetOutput(CraniofacialPart part)
  {
    return static_cast<TriangleMesh *>(this->itk::ProcessObject::GetOutput(static_cast<unsigned int>(part)));
  }

  itk::ModifiedTimeType
  GetMTime() const override;

protected:
  CraniofacialSurfacesFittingFilter();
  ~CraniofacialSurfacesFittingFilter() override = default;
  itk::DataObject::Pointer
  MakeOutput(DataObjectPointerArraySizeType idx) override;
  void
  GenerateOutputInformation() override
  {}
  void
  GenerateData() override;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  /** Whether the part's surface needs the template fitted onto it; throws when it does and there is no template, or
   * when the templates disagree with the fitted vertex count. */
  bool
  NeedsFit(unsigned int part) const;

  CraniofacialTemplates                                          m_Templates;
  std::string                                                    m_TemplatesName{ "the templates" };
  LandmarkList                                                   m_SubjectLandmarks;
  std::array<std::string, NumberOfCraniofacialParts>             m_SurfaceNames;
  std::array<TriangleMesh::IndexType, NumberOfCraniofacialParts> m_FittedNumberOfPoints{};
  std::array<bool, NumberOfCraniofacialParts>                    m_Fitted{};
  bool                                                           m_FaceStartsFromBones{ FaceStartsFromBonesByDefault };
  bool                                                           m_FaceStartedFromBones{ false };
  std::array<LandmarkList, NumberOfCraniofacialParts> m_PairedTemplateLandmarks; // template positions, per part
  std::array<RegistrationFilterType::Pointer, NumberOfCraniofacialParts> m_Registration;
};
} // namespace cf

#endif
