#include "cfCraniofacialSurfacesFittingFilter.h"

#include "cfMacro.h"

#include "itkProgressAccumulator.h"

#include <algorithm>

namespace cf
{
CraniofacialSurfacesFittingFilter::CraniofacialSurfacesFittingFilter()
{
  this->SetNumberOfRequiredInputs(0);
  this->SetNumberOfRequiredOutputs(NumberOfCraniofacialParts);
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    this->SetNthOutput(p, this->MakeOutput(p));
    m_Registration[p] = RegistrationFilterType::New();
  }
}

itk::DataObject::Pointer
CraniofacialSurfacesFittingFilter::MakeOutput(DataObjectPointerArraySizeType)
{
  return TriangleMesh::New().GetPointer();
}

void
CraniofacialSurfacesFittingFilter::SetTemplates(const CraniofacialTemplates & templates)
{
  m_Templates = templates;
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    m_Registration[p]->SetMovingMesh(templates.Meshes[p]);
    m_Registration[p]->SetMovingMeshName(templates.Folder + "/" + CraniofacialPartName(CraniofacialPart(p)) +
                                         "_template");
  }
  this->SetSubjectLandmarks(m_SubjectLandmarks); // re-pair with the new templates' labels
  this->Modified();
}

void
CraniofacialSurfacesFittingFilter::SetSubjectLandmarks(const LandmarkList & landmarks)
{
  m_SubjectLandmarks = landmarks;
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    // Pairs only: the template's landmarks of this part that the subject has, and the subject's partners.
    const LandmarkPairs pairs =
      PairLandmarksByLabel(m_Templates.Landmarks[p], landmarks, m_Templates.Folder, "subject landmarks");
    m_PairedTemplateLandmarks[p] = pairs.First;
    m_Registration[p]->SetMovingLandmarks(pairs.First);
    m_Registration[p]->SetFixedLandmarks(pairs.Second);
  }
}

void
CraniofacialSurfacesFittingFilter::SetSurface(CraniofacialPart part, const TriangleMesh * surface,
                                              const std::string & name)
{
  const auto p = static_cast<unsigned int>(part);
  this->SetNthInput(p, const_cast<TriangleMesh *>(surface));
  m_SurfaceNames[p] = name;
  m_Registration[p]->SetFixedMeshName(name);
}

const TriangleMesh *
CraniofacialSurfacesFittingFilter::GetSurface(CraniofacialPart part) const
{
  const auto p = static_cast<unsigned int>(part);
  return p < this->GetNumberOfIndexedInputs() ? static_cast<const TriangleMesh *>(this->GetInput(p)) : nullptr;
}

void
CraniofacialSurfacesFittingFilter::SetFittedNumberOfPoints(CraniofacialPart part, TriangleMesh::IndexType count)
{
  const auto p = static_cast<unsigned int>(part);
  if (m_FittedNumberOfPoints[p] != count)
  {
    m_FittedNumberOfPoints[p] = count;
    this->Modified();
  }
}

itk::ModifiedTimeType
CraniofacialSurfacesFittingFilter::GetMTime() const
{
  itk::ModifiedTimeType t = Superclass::GetMTime();
  for (const auto & r : m_Registration)
  {
    t = std::max(t, r->GetMTime());
  }
  return t;
}

bool
CraniofacialSurfacesFittingFilter::NeedsFit(unsigned int p) const
{
  const char *         part = CraniofacialPartName(CraniofacialPart(p));
  const TriangleMesh * templ = m_Templates.Meshes[p];
  const auto           templateCount = templ ? static_cast<TriangleMesh::IndexType>(templ->GetNumberOfPoints()) : 0;
  if (templ && m_FittedNumberOfPoints[p] > 0)
  {
    m_Templates.RequireNumberOfPoints(CraniofacialPart(p), m_FittedNumberOfPoints[p], std::string("a fitted ") + part);
  }
  const auto fitted = m_FittedNumberOfPoints[p] > 0 ? m_FittedNumberOfPoints[p] : templateCount;
  const auto count = static_cast<TriangleMesh::IndexType>(this->GetSurface(CraniofacialPart(p))->GetNumberOfPoints());
  if (count == fitted)
  {
    return false;
  }
  if (!templ)
  {
    cfThrowMacro(m_SurfaceNames[p] << ": " << count << " vertices, a fitted " << part << " has " << fitted
                                   << ": a raw surface needs " << m_TemplatesName << " to be fitted onto it");
  }
  return true;
}

void
CraniofacialSurfacesFittingFilter::GenerateData()
{
  auto progress = itk::ProgressAccumulator::New();
  progress->SetMiniPipelineFilter(this);
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    progress->RegisterInternalFilter(m_Registration[p], 1.0f / NumberOfCraniofacialParts);
  }
  m_FaceStartedFromBones = false;
  // The cranium first: the other parts' fits start from its pose.
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    TriangleMesh *       output = this->GetOutput(CraniofacialPart(p));
    const TriangleMesh * surface = this->GetSurface(CraniofacialPart(p));
    m_Fitted[p] = surface != nullptr && this->NeedsFit(p);
    if (surface == nullptr)
    {
      output->Initialize();
      continue;
    }
    if (!m_Fitted[p])
    {
      output->Graft(surface);
      continue;
    }
    RegistrationFilterType & registration = *m_Registration[p];
    registration.SetFixedMesh(surface);
    // The cranium and the mandible as outputs so far (fitted here or given fitted): they may carry the face.
    std::vector<FittedTemplate> bones;
    for (unsigned int b = 0; b < p; ++b)
    {
      bones.push_back({ m_Templates.Meshes[b], this->GetOutput(CraniofacialPart(b)) });
    }
    const bool carried =
      p == static_cast<unsigned int>(CraniofacialPart::Face) && m_FaceStartsFromBones && CanCarry(bones);
    if (p == static_cast<unsigned int>(CraniofacialPart::Face))
    {
      m_FaceStartedFromBones = carried;
    }
    if (carried)
    {
      StartFromCarriedTemplate(CarryWithFits(bones, *m_Templates.Meshes[p], m_PairedTemplateLandmarks[p]),
                               registration);
    }
    else
    {
      if (registration.GetInput() != m_Templates.Meshes[p].GetPointer())
      {
        // The face's fit started from a carried template in an earlier update.
        registration.SetMovingMesh(m_Templates.Meshes[p]);
        registration.SetMovingLandmarks(m_PairedTemplateLandmarks[p]);
      }
      if (p != 0 && m_Fitted[0])
      {
        StartFromCraniumPose(*m_Registration[0], registration);
      }
      else if (p != 0)
      {
        registration.RemoveInitialPose(); // a pose from an earlier update's cranium fit
      }
    }
    registration.Update();
    output->Graft(registration.GetOutput());
  }
}

void
CraniofacialSurfacesFittingFilter::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Templates: " << (m_Templates.Folder.empty() ? "(none)" : m_Templates.Folder) << '\n';
  os << indent << "SubjectLandmarks: " << m_SubjectLandmarks.size() << '\n';
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    os << indent << CraniofacialPartName(CraniofacialPart(p)) << ": " << m_SurfaceNames[p] << " (fitted vertex count "
       << m_FittedNumberOfPoints[p] << ", fitted " << m_Fitted[p] << ")\n";
  }
}
} // namespace cf
