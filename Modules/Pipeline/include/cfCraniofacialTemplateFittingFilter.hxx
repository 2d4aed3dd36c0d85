#ifndef cfCraniofacialTemplateFittingFilter_hxx
#define cfCraniofacialTemplateFittingFilter_hxx

#include "cfCraniofacialTemplateFittingFilter.h"

#include "cfFieldOfView.h"
#include "cfMacro.h"
#include "cfMeshMeasures.h"
#include "cfTriangleMeshPointLocator.h"

#include "itkProgressAccumulator.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <chrono>

namespace cf
{
template <typename TInputImage>
CraniofacialTemplateFittingFilter<TInputImage>::CraniofacialTemplateFittingFilter()
{
  this->SetNumberOfRequiredInputs(1);
  this->SetNumberOfRequiredOutputs(NumberOfCraniofacialParts);
  for (unsigned int i = 1; i < NumberOfCraniofacialParts; ++i)
  {
    this->SetNthOutput(i, this->MakeOutput(i));
  }
  m_Surfaces = SurfacesFilterType::New();
  m_BoneSplit = TemplateBoneSplitFilter::New();
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    m_Registration[p] = RegistrationFilterType::New();
    m_Registration[p]->SetFixedMesh(m_Surfaces->GetOutput(p)); // Cranium, Mandible, Skin
  }
}

template <typename TInputImage>
void
CraniofacialTemplateFittingFilter<TInputImage>::SetTemplates(const CraniofacialTemplates & templates)
{
  m_Templates = templates;
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    m_Registration[p]->SetMovingMesh(templates.Meshes[p]);
  }
  if (templates.Meshes[0] && templates.Meshes[1])
  {
    m_BoneSplit->SetTemplates(templates.Meshes[0], templates.Meshes[1]);
  }
  this->SetSubjectLandmarks(m_SubjectLandmarks); // re-pair with the new templates' labels
  this->Modified();
}

template <typename TInputImage>
void
CraniofacialTemplateFittingFilter<TInputImage>::SetSubjectLandmarks(const LandmarkList & landmarks)
{
  m_SubjectLandmarks = landmarks;
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    // Pairs only: the template's landmarks of this part that the subject has, and the subject's partners.
    const LandmarkPairs pairs =
      PairLandmarksByLabel(m_Templates.Landmarks[p], landmarks, m_Templates.Folder, m_InputName + " landmarks");
    const LandmarkList & moving = pairs.First;
    const LandmarkList & subject = pairs.Second;
    // Setting the same pairs again must not re-run the fit (lazy update). The face's template landmarks are carried
    // with its template when the fit starts (GenerateData).
    if (!SameLabelsAndPositions(moving, m_PairedTemplateLandmarks[p]) ||
        !SameLabelsAndPositions(subject, m_Registration[p]->GetFixedLandmarks()))
    {
      m_PairedTemplateLandmarks[p] = moving;
      m_Registration[p]->SetMovingLandmarks(moving);
      m_Registration[p]->SetFixedLandmarks(subject);
    }
  }
}

template <typename TInputImage>
itk::ModifiedTimeType
CraniofacialTemplateFittingFilter<TInputImage>::GetMTime() const
{
  itk::ModifiedTimeType t = std::max({ Superclass::GetMTime(), m_Surfaces->GetMTime(), m_BoneSplit->GetMTime() });
  for (const auto & r : m_Registration)
  {
    t = std::max(t, r->GetMTime());
  }
  return t;
}

template <typename TInputImage>
void
CraniofacialTemplateFittingFilter<TInputImage>::GenerateInputRequestedRegion()
{
  if (auto * input = const_cast<TInputImage *>(this->GetInput()))
  {
    input->SetRequestedRegionToLargestPossibleRegion();
  }
}

template <typename TInputImage>
void
CraniofacialTemplateFittingFilter<TInputImage>::GenerateData()
{
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    if (m_Templates.Meshes[p].IsNull())
    {
      cfThrowMacro(m_InputName << ": no " << CraniofacialPartName(static_cast<CraniofacialPart>(p))
                               << " template (SetTemplates)");
    }
  }
  // Weights: roughly each stage's share of the time on a phantom head (timings: Documentation/Results.md, "Speed").
  auto progress = itk::ProgressAccumulator::New();
  progress->SetMiniPipelineFilter(this);
  progress->RegisterInternalFilter(m_Surfaces, 0.25f);
  progress->RegisterInternalFilter(m_Registration[0], 0.35f);
  progress->RegisterInternalFilter(m_Registration[1], 0.15f);
  progress->RegisterInternalFilter(m_Registration[2], 0.25f);

  m_Surfaces->SetInput(this->GetInput());
  m_Surfaces->SetInputName(m_InputName);
  const auto start = std::chrono::steady_clock::now();
  const auto before = m_Surfaces->GetCraniumOutput()->GetUpdateMTime();
  m_Surfaces->Update();
  m_SurfaceSeconds = m_Surfaces->GetCraniumOutput()->GetUpdateMTime() != before
                       ? std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()
                       : 0.0;
  const TriangleMesh * subject[NumberOfCraniofacialParts] = { m_Surfaces->GetCraniumOutput(),
                                                              m_Surfaces->GetMandibleOutput(),
                                                              m_Surfaces->GetSkinOutput() };
  const char * surfaceNames[NumberOfCraniofacialParts] = { "cranium surface", "mandible surface", "skin surface" };
  // The pose searches judge a pose by what the scan saw: the same in any scanner frame.
  const FieldOfView field = FieldOfViewOfImage(*this->GetInput());
  m_BoneSplit->GetRegistrationFilter()->SetSubjectFieldOfView(field);
  auto fit = [&](unsigned int p) {
    auto & r = m_Registration[p];
    r->SetMovingMeshName(m_Templates.Folder.empty()
                           ? std::string(CraniofacialPartName(static_cast<CraniofacialPart>(p))) + " template"
                           : m_Templates.Folder + "/" + CraniofacialPartName(static_cast<CraniofacialPart>(p)) +
                               "_template");
    r->SetFixedMesh(subject[p]);
    r->SetFixedMeshName(m_InputName + " " + surfaceNames[p]);
    r->SetNumberOfThreads(m_NumberOfThreads);
    r->SetSubjectFieldOfView(field);
    if (p == static_cast<unsigned int>(CraniofacialPart::Mandible) && m_MandibleSplitByTemplates)
    {
      // Where the joint fit put the mandible template: a skull fitted without the jaw (no vault, a spine fused to
      // it) may be turned by degrees about the jaw.
      StartFromCraniumPose(*m_BoneSplit->GetRegistrationFilter(), *r, this->NumberOfCraniumTemplatePoints());
    }
    else if (p == static_cast<unsigned int>(CraniofacialPart::Face) && this->StartFaceFromBones())
    {
      // from the face template the bones' fits carry
    }
    else if (p != static_cast<unsigned int>(CraniofacialPart::Cranium))
    {
      if (r->GetInput() != m_Templates.Meshes[p].GetPointer())
      {
        // The face's fit started from a carried template in an earlier update.
        r->SetMovingMesh(m_Templates.Meshes[p]);
        r->SetMovingLandmarks(m_PairedTemplateLandmarks[p]);
      }
      StartFromCraniumPose(*m_Registration[0], *r);
    }
    else if (m_MandibleSplitByTemplates)
    {
      StartFromCraniumPose(*m_BoneSplit->GetRegistrationFilter(), *r); // the joint fit found the head already
    }
    else
    {
      r->RemoveInitialPose();
    }
    r->Update();
  };

  // The image-based separation needs a gap between the jaws, and it picks the mandible among the bone's parts by
  // where it lies in the scanner's axes. So the jaw is looked for where the cranium's fit puts the mandible template,
  // among the image's mandible and its other bone (a turned head: the jaw is there; a vertebra taken for the jaw: it is
  // not kept). With no gap (a closed bite), or nothing there, the templates fitted together split the skull instead.
  TriangleMesh::ConstPointer candidates = m_Surfaces->GetMandibleOutput();
  if (m_Surfaces->GetOtherBoneOutput()->GetNumberOfTriangles() > 0)
  {
    candidates = candidates->GetNumberOfTriangles() > 0
                   ? TriangleMesh::ConstPointer(AppendMeshes(*candidates, *m_Surfaces->GetOtherBoneOutput()))
                   : TriangleMesh::ConstPointer(m_Surfaces->GetOtherBoneOutput());
  }
  TriangleMesh::Pointer jaw;
  if (candidates->GetNumberOfTriangles() > 0)
  {
    fit(0);
    this->CheckTheHeadIsInTheScan(*m_Registration[0]);
    jaw = this->FindMandibleWhereTheCraniumPutsIt(*candidates);
  }
  m_MandibleSplitByTemplates = jaw.IsNull();
  const TriangleMesh * imageMandible = m_Surfaces->GetMandibleOutput();
  if (jaw && (jaw->GetNumberOfTriangles() != imageMandible->GetNumberOfTriangles() ||
              jaw->GetNumberOfPoints() != imageMandible->GetNumberOfPoints()))
  {
    subject[1] = jaw; // the jaw is not just the image's mandible (which stays the fit's input, for lazy updates)
  }
  if (m_MandibleSplitByTemplates)
  {
    m_BoneSplit->SetInputBone(
      m_Surfaces->GetCraniumOutput(), m_Surfaces->GetMandibleOutput(), m_Surfaces->GetOtherBoneOutput());
    m_BoneSplit->SetInputName(m_InputName + " bone surface");
    m_BoneSplit->GetRegistrationFilter()->SetNumberOfThreads(m_NumberOfThreads);
    try
    {
      m_BoneSplit->Update();
    }
    catch (const itk::ExceptionObject &)
    {
      // A split that fails on a scan with no head, or no jaw, in it: say that rather than how the split failed.
      if (!m_BoneSplit->GetRegistrationFilter()->GetSummary().Start.empty())
      {
        this->CheckTheHeadIsInTheScan(*m_BoneSplit->GetRegistrationFilter());
      }
      throw;
    }
    this->CheckTheHeadIsInTheScan(*m_BoneSplit->GetRegistrationFilter());
    subject[0] = m_BoneSplit->GetCraniumOutput();
    subject[1] = m_BoneSplit->GetMandibleOutput();
  }
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    fit(p); // the cranium's again only when its subject changed
    this->GetOutput(static_cast<CraniofacialPart>(p))->Graft(m_Registration[p]->GetOutput());
  }
}

template <typename TInputImage>
bool
CraniofacialTemplateFittingFilter<TInputImage>::StartFaceFromBones()
{
  constexpr auto              face = static_cast<unsigned int>(CraniofacialPart::Face);
  std::vector<FittedTemplate> bones;
  for (const auto p : { CraniofacialPart::Cranium, CraniofacialPart::Mandible })
  {
    const auto & r = m_Registration[static_cast<unsigned int>(p)];
    bones.push_back({ r->GetInput(), r->GetOutput() });
  }
  m_FaceStartedFromBones = m_FaceStartsFromBones && CanCarry(bones);
  if (m_FaceStartedFromBones)
  {
    StartFromCarriedTemplate(CarryWithFits(bones, *m_Templates.Meshes[face], m_PairedTemplateLandmarks[face]),
                             *m_Registration[face]);
  }
  return m_FaceStartedFromBones;
}

template <typename TInputImage>
TriangleMesh::IndexType
CraniofacialTemplateFittingFilter<TInputImage>::NumberOfCraniumTemplatePoints() const
{
  return static_cast<TriangleMesh::IndexType>(
    m_Templates.Meshes[static_cast<unsigned int>(CraniofacialPart::Cranium)]->GetNumberOfPoints());
}

template <typename TInputImage>
TriangleMesh::Pointer
CraniofacialTemplateFittingFilter<TInputImage>::PlacedMandibleTemplate(const RegistrationFilterType & headFit) const
{
  Eigen::Matrix3d A;
  Eigen::Vector3d t;
  // The joint fit's template is the cranium's followed by the mandible's: where it put the latter.
  GetFittedPartSimilarity(
    headFit, &headFit == m_BoneSplit->GetRegistrationFilter() ? this->NumberOfCraniumTemplatePoints() : 0, -1, A, t);
  const TriangleMesh & templ = *m_Templates.Meshes[static_cast<unsigned int>(CraniofacialPart::Mandible)];
  auto                 placed = TriangleMesh::New();
  placed->SetTriangles(templ.GetTriangles());
  TriangleMesh::PointArrayType p = templ.GetPoints();
  for (Eigen::Index i = 0; i < p.rows(); ++i)
  {
    p.row(i) = (A * p.row(i).transpose() + t).transpose();
  }
  placed->SetPoints(p);
  return placed;
}

template <typename TInputImage>
TriangleMesh::Pointer
CraniofacialTemplateFittingFilter<TInputImage>::FindMandibleWhereTheCraniumPutsIt(const TriangleMesh & candidates) const
{
  // Near = within 10 % of the placed template's size (the jaw opening moves the chin by a few mm, never by that
  // much). A piece of the candidates is the jaw's when most of it is near the placed template; together the pieces
  // must be near at least half of the template.
  const auto   placed = this->PlacedMandibleTemplate(*m_Registration[0]);
  const auto   b = placed->GetBounds();
  const double near =
    0.1 * std::sqrt((b[1] - b[0]) * (b[1] - b[0]) + (b[3] - b[2]) * (b[3] - b[2]) + (b[5] - b[4]) * (b[5] - b[4]));
  auto locator = TriangleMeshPointLocator::New();
  locator->SetNumberOfThreads(m_NumberOfThreads);
  locator->Build(*placed);
  std::vector<TriangleMeshPointLocator::Result> res;
  locator->FindClosestPoints(candidates.GetPoints(), res, near);
  std::vector<TriangleMesh::IndexType> jawTriangles;
  for (const auto & piece : ConnectedPieces(candidates))
  {
    const auto nearTriangles = std::count_if(piece.begin(), piece.end(), [&](TriangleMesh::IndexType f) {
      return res[static_cast<size_t>(candidates.GetTriangles()(f, 0))].Found();
    });
    if (2 * nearTriangles >= static_cast<std::ptrdiff_t>(piece.size()))
    {
      jawTriangles.insert(jawTriangles.end(), piece.begin(), piece.end());
    }
  }
  if (jawTriangles.empty())
  {
    return nullptr;
  }
  std::sort(jawTriangles.begin(), jawTriangles.end());
  auto jaw = ExtractTriangles(candidates, jawTriangles);
  locator->Build(*jaw);
  locator->FindClosestPoints(placed->GetPoints(), res, near);
  const auto covered = std::count_if(res.begin(), res.end(), [](const auto & r) { return r.Found(); });
  return 2 * covered >= static_cast<std::ptrdiff_t>(res.size()) ? jaw : nullptr;
}

template <typename TInputImage>
void
CraniofacialTemplateFittingFilter<TInputImage>::CheckTheHeadIsInTheScan(const RegistrationFilterType & headFit) const
{
  const auto & s = headFit.GetSummary();
  if (s.Start == "pose search" && s.PoseSearchScore < m_MinimumPoseSearchScore)
  {
    cfThrowMacro(m_InputName << ": no skull in the scan: the cranium template's best pose puts only "
                             << static_cast<int>(std::lround(100.0 * s.PoseSearchScore))
                             << " % of it near bone (at least "
                             << static_cast<int>(std::lround(100.0 * m_MinimumPoseSearchScore))
                             << " % for a head): a CT of another part of the body, or of no body?");
  }
  if (m_MinimumMandibleInFieldOfView <= 0.0)
  {
    return;
  }
  const TInputImage * image = this->itk::ProcessObject::GetInput(0)
                                ? static_cast<const TInputImage *>(this->itk::ProcessObject::GetInput(0))
                                : nullptr;
  if (!image)
  {
    return;
  }
  const FieldOfView field = FieldOfViewOfImage(*image);
  const auto        placed = this->PlacedMandibleTemplate(headFit);
  std::int64_t      inside = 0;
  for (Eigen::Index i = 0; i < placed->GetNumberOfPoints(); ++i)
  {
    inside += field.Contains(placed->GetPoints().row(i).transpose()) ? 1 : 0;
  }
  const double fraction =
    static_cast<double>(inside) / static_cast<double>(std::max<Eigen::Index>(1, placed->GetNumberOfPoints()));
  if (fraction < m_MinimumMandibleInFieldOfView)
  {
    cfThrowMacro(m_InputName << ": the jaw is not in the scan: where the skull's fit puts the mandible, "
                             << static_cast<int>(std::lround(100.0 * (1.0 - fraction)))
                             << " % of it lies outside the field of view (a scan of the vault only?); the face is "
                                "predicted from the cranium and the mandible");
  }
}

template <typename TInputImage>
void
CraniofacialTemplateFittingFilter<TInputImage>::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "InputName: " << m_InputName << '\n';
  os << indent << "Templates: " << (m_Templates.Folder.empty() ? "(in memory)" : m_Templates.Folder) << '\n';
  os << indent << "SubjectLandmarks: " << m_SubjectLandmarks.size() << '\n';
  os << indent << "NumberOfThreads: " << m_NumberOfThreads << '\n';
  os << indent << "MinimumPoseSearchScore: " << m_MinimumPoseSearchScore << '\n';
  os << indent << "MinimumMandibleInFieldOfView: " << m_MinimumMandibleInFieldOfView << '\n';
}
} // namespace cf

#endif
