#ifndef cfCraniofacialTemplateBuilder_h
#define cfCraniofacialTemplateBuilder_h

// cfTriangleMesh.h first: it includes the system Eigen before any ITK header (Documentation/Architecture.md).
#include "cfTriangleMesh.h"

#include "cfCraniofacialTemplateFittingFilter.h"
#include "cfCraniofacialTemplates.h"
#include "cfMeshToMeshRegistrationFilter.h"
#include "cfTemplateResolutionRemeshFilter.h"

#include "itkImage.h"
#include "itkProcessObject.h"

#include <array>
#include <string>

namespace cf
{
/** \class CraniofacialTemplateBuilder
 * \brief Builds a set of templates (cranium, mandible, face, with landmarks and face regions) from a reference
 * subject of the user's own: a CT volume, or its cranium, mandible and skin meshes.
 *
 * Each generic template is fitted onto the subject's part (CraniofacialTemplateFittingFilter for a CT,
 * MeshToMeshRegistrationFilter for meshes); the face is cut out of the skin where the fitted generic face covers it
 * (skin within FaceCutDistance of it, not next to its border, holes closed); each part is remeshed to template
 * resolution (TemplateResolutionRemeshFilter; by default the generic template's vertex count). Landmarks are
 * carried over by the fit: a generic landmark's point on its template (triangle and barycentric weights) is read on
 * the fitted template, or the subject's own landmark is used when given, and the closest new vertex is moved onto it.
 * Every point array of the generic face template (the face regions, "region") is carried over from the nearest fitted
 * generic face vertex.
 *
 * Outputs 0, 1, 2: the new cranium, mandible and face templates; GetTemplates() has them with their landmarks, ready
 * for CraniofacialTemplates::Write(). Re-runs only when an input or parameter changed.
 *
 * Bad input is an error naming the input: an empty mesh, a part whose size is more than MaximumSizeRatio times
 * larger or smaller than the generic template's (wrong units, or not a head), a part onto which the generic
 * template does not fit (fewer than MinimumValidFraction of its vertices valid, or a mean distance above
 * MaximumFitDistance: a plane, a sphere patch), a CT without a head (the surfaces filter's errors).
 * \ingroup CranioFacePipeline
 */
class CraniofacialTemplateBuilder : public itk::ProcessObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(CraniofacialTemplateBuilder);

  using Self = CraniofacialTemplateBuilder;
  using Superclass = itk::ProcessObject;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(CraniofacialTemplateBuilder, ProcessObject);

  using ImageType = itk::Image<short, 3>;
  using FittingFilterType = CraniofacialTemplateFittingFilter<ImageType>;
  using RegistrationFilterType = MeshToMeshRegistrationFilter;
  using RemeshFilterType = TemplateResolutionRemeshFilter;

  /** The reference subject as a CT (then the meshes are not used) ... */
  void
  SetInputVolume(const ImageType * image);
  const ImageType *
  GetInputVolume() const;
  /** ... or as its surfaces: part Cranium, Mandible, and Face for the skin (a whole-head skin or a face). */
  void
  SetInputMesh(CraniofacialPart part, const TriangleMesh * mesh);
  const TriangleMesh *
  GetInputMesh(CraniofacialPart part) const;

  /** Names of the inputs in error messages (a CLI passes file names). */
  void
  SetInputName(CraniofacialPart part, const std::string & name);
  const std::string &
  GetInputName(CraniofacialPart part) const
  {
    return m_InputNames[static_cast<unsigned int>(part)];
  }
  itkSetMacro(InputVolumeName, std::string);
  itkGetConstReferenceMacro(InputVolumeName, std::string);

  /** The generic templates (required). */
  void
  SetGenericTemplates(const CraniofacialTemplates & templates);
  const CraniofacialTemplates &
  GetGenericTemplates() const
  {
    return m_GenericTemplates;
  }

  /** The subject's own landmarks (optional, any labels): they guide the fits and, for the labels the generic
   * templates have, give the new templates' landmarks directly. */
  void
  SetSubjectLandmarks(const LandmarkList & landmarks);
  const LandmarkList &
  GetSubjectLandmarks() const
  {
    return m_SubjectLandmarks;
  }

  /** Vertex counts of the new templates; 0 (default) = the generic template's count. */
  itkSetMacro(CraniumNumberOfPoints, TriangleMesh::IndexType);
  itkGetConstMacro(CraniumNumberOfPoints, TriangleMesh::IndexType);
  itkSetMacro(MandibleNumberOfPoints, TriangleMesh::IndexType);
  itkGetConstMacro(MandibleNumberOfPoints, TriangleMesh::IndexType);
  itkSetMacro(FaceNumberOfPoints, TriangleMesh::IndexType);
  itkGetConstMacro(FaceNumberOfPoints, TriangleMesh::IndexType);
  /** The count a part is remeshed to: the one set, or the generic template's. */
  TriangleMesh::IndexType
  GetTargetNumberOfPoints(CraniofacialPart part) const;

  /** Skin within this distance (mm) of the fitted generic face, and not next to its border, becomes the face. */
  itkSetMacro(FaceCutDistance, double);
  itkGetConstMacro(FaceCutDistance, double);

  /** A part may be at most this many times larger or smaller (bounding-box diagonal) than the generic template. */
  itkSetMacro(MaximumSizeRatio, double);
  itkGetConstMacro(MaximumSizeRatio, double);
  /** The generic template must fit the part with at least this fraction of valid vertices ... */
  itkSetMacro(MinimumValidFraction, double);
  itkGetConstMacro(MinimumValidFraction, double);
  /** ... and at most this mean distance (mm). */
  itkSetMacro(MaximumFitDistance, double);
  itkGetConstMacro(MaximumFitDistance, double);

  /** How the generic cranium template's fit starts without landmarks (default: the pose search); the mandible and
   * face fits start from the cranium's pose (StartFromCraniumPose). For a CT as for meshes. */
  itkSetEnumMacro(Start, RegistrationStart);
  itkGetEnumMacro(Start, RegistrationStart);

  /** Threads of the fits (0 = ITK's default). */
  itkSetMacro(NumberOfThreads, unsigned int);
  itkGetConstMacro(NumberOfThreads, unsigned int);

  /** Inner filters, to set their options: the CT path's fitting filter (surface thresholds, fit options), the mesh
   * path's registrations, and the remeshers of the three parts. */
  FittingFilterType *
  GetFittingFilter()
  {
    return m_Fitting;
  }
  RegistrationFilterType *
  GetRegistrationFilter(CraniofacialPart part)
  {
    return m_Registration[static_cast<unsigned int>(part)];
  }
  RemeshFilterType *
  GetRemeshFilter(CraniofacialPart part)
  {
    return m_Remesh[static_cast<unsigned int>(part)];
  }
  const RemeshFilterType *
  GetRemeshFilter(CraniofacialPart part) const
  {
    return m_Remesh[static_cast<unsigned int>(part)];
  }

  TriangleMesh *
  GetOutput(CraniofacialPart part)
  {
    return static_cast<TriangleMesh *>(this->itk::ProcessObject::GetOutput(static_cast<unsigned int>(part)));
  }
  /** The new templates (the outputs and their landmarks), valid after Update(). */
  const CraniofacialTemplates &
  GetTemplates() const
  {
    return m_Templates;
  }
  /** The generic templates fitted onto the subject (template topology), valid after Update(). */
  const TriangleMesh *
  GetFittedGenericTemplate(CraniofacialPart part) const
  {
    return m_Fitted[static_cast<unsigned int>(part)];
  }
  /** The figures of the fit of a generic template, valid after Update(). */
  const RegistrationSummary &
  GetFitSummary(CraniofacialPart part) const
  {
    return m_Summaries[static_cast<unsigned int>(part)];
  }
  /** For each landmark of the new templates (part by part, in order), its distance (mm) from the carried-over
   * point to the vertex it is on: 0 where the closest vertex was moved onto the point, the distance to the closest
   * vertex where moving it would have turned a triangle over or another landmark holds it. */
  const std::vector<double> &
  GetLandmarkSnapDistances() const
  {
    return m_LandmarkSnapDistances;
  }

  itk::ModifiedTimeType
  GetMTime() const override;

protected:
  CraniofacialTemplateBuilder();
  ~CraniofacialTemplateBuilder() override = default;
  using Superclass::MakeOutput;
  DataObjectPointer
  MakeOutput(DataObjectPointerArraySizeType) override
  {
    return TriangleMesh::New().GetPointer();
  }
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
  /** The subject's parts (cranium, mandible, skin) and the generic templates fitted onto them. */
  void
  FitGenericTemplates(std::array<TriangleMesh::ConstPointer, NumberOfCraniofacialParts> & subject);
  void
  CheckSize(CraniofacialPart part, const TriangleMesh & subject, const std::string & name) const;
  void
  CheckFit(CraniofacialPart part, const std::string & name) const;

  std::array<std::string, NumberOfCraniofacialParts> m_InputNames{ { "cranium mesh", "mandible mesh", "skin mesh" } };
  std::string                                        m_InputVolumeName{ "CT image" };
  CraniofacialTemplates                              m_GenericTemplates;
  LandmarkList                                       m_SubjectLandmarks;
  TriangleMesh::IndexType                            m_CraniumNumberOfPoints{ 0 };
  TriangleMesh::IndexType                            m_MandibleNumberOfPoints{ 0 };
  TriangleMesh::IndexType                            m_FaceNumberOfPoints{ 0 };
  double                                             m_FaceCutDistance{ 3.0 };
  double                                             m_MaximumSizeRatio{ 2.0 };
  double                                             m_MinimumValidFraction{ 0.8 };
  double                                             m_MaximumFitDistance{ 1.5 };
  RegistrationStart                                  m_Start{ RegistrationStart::PoseSearch };
  unsigned int                                       m_NumberOfThreads{ 0 };

  FittingFilterType::Pointer                                             m_Fitting;
  std::array<RegistrationFilterType::Pointer, NumberOfCraniofacialParts> m_Registration;
  std::array<RemeshFilterType::Pointer, NumberOfCraniofacialParts>       m_Remesh;

  std::array<TriangleMesh::ConstPointer, NumberOfCraniofacialParts> m_Fitted;
  std::array<RegistrationSummary, NumberOfCraniofacialParts>        m_Summaries;
  CraniofacialTemplates                                             m_Templates;
  std::vector<double>                                               m_LandmarkSnapDistances;
};

/** The part of `skin` that `fittedFace` (a face template fitted onto it) covers: skin vertices within `distance` mm
 * of it whose closest point is not on its border and that faces the same way (within 60°; a CT's skin turns into
 * the nostrils), the largest such piece, with the holes it encloses (nostrils,
 * mouth) closed by the skin there while it stays within 3 × `distance` of the fitted face (a CT's skin surface goes on
 * into the airways, which must not join the face). Used by CraniofacialTemplateBuilder; throws naming `skinName` when
 * nothing is covered. */
TriangleMesh::Pointer
CutFaceFromSkin(const TriangleMesh & skin, const TriangleMesh & fittedFace, double distance,
                const std::string & skinName);
} // namespace cf

#endif
