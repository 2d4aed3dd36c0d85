#include "cfCraniofacialTemplateBuilder.h"

#include "cfMacro.h"
#include "cfMeshMeasures.h"
#include "cfTriangleMeshPointLocator.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>

namespace cf
{
namespace
{
using IndexType = TriangleMesh::IndexType;
constexpr unsigned int VolumeInput = NumberOfCraniofacialParts; // inputs 0-2 are the meshes

double
BoundingBoxDiagonal(const TriangleMesh & mesh)
{
  const auto b = mesh.GetBounds();
  return std::sqrt((b[1] - b[0]) * (b[1] - b[0]) + (b[3] - b[2]) * (b[3] - b[2]) + (b[5] - b[4]) * (b[5] - b[4]));
}

/** Union-find over vertices: the label of each listed triangle's connected piece (triangles sharing a vertex). */
std::vector<IndexType>
PieceOfTriangles(const TriangleMesh & mesh, const std::vector<IndexType> & triangles)
{
  std::vector<IndexType> parent(static_cast<size_t>(mesh.GetNumberOfPoints()));
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&parent](IndexType v) {
    while (parent[static_cast<size_t>(v)] != v)
    {
      parent[static_cast<size_t>(v)] = parent[static_cast<size_t>(parent[static_cast<size_t>(v)])];
      v = parent[static_cast<size_t>(v)];
    }
    return v;
  };
  const auto & t = mesh.GetTriangles();
  for (const IndexType f : triangles)
  {
    for (int k = 1; k < 3; ++k)
    {
      const IndexType a = find(t(f, 0)), b = find(t(f, k));
      if (a != b)
      {
        parent[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
      }
    }
  }
  std::vector<IndexType> piece;
  piece.reserve(triangles.size());
  for (const IndexType f : triangles)
  {
    piece.push_back(find(t(f, 0)));
  }
  return piece;
}

/** The label that occurs most often. */
IndexType
MostFrequent(const std::vector<IndexType> & labels)
{
  std::map<IndexType, IndexType> count;
  for (const IndexType l : labels)
  {
    ++count[l];
  }
  return std::max_element(
           count.begin(), count.end(), [](const auto & a, const auto & b) { return a.second < b.second; })
    ->first;
}

/** The point with barycentric coordinates `r` in triangle `r.Triangle` of `mesh`. */
std::array<double, 3>
PointOnTriangle(const TriangleMesh & mesh, const TriangleMeshPointLocator::Result & r)
{
  const auto &          t = mesh.GetTriangles();
  std::array<double, 3> x{ { 0, 0, 0 } };
  for (int k = 0; k < 3; ++k)
  {
    for (int c = 0; c < 3; ++c)
    {
      x[c] += r.Barycentric[k] * mesh.GetPoints()(t(r.Triangle, k), c);
    }
  }
  return x;
}

/** Moves each vertex of `mesh` to the closest point of `subject` that faces the same way (within 60 degrees) and
 * lies within `maximumDistance`, unless that turns one of its triangles by more than 60 degrees. */
void
ProjectOntoSubject(TriangleMesh & mesh, const TriangleMesh & subject, double maximumDistance)
{
  auto locator = TriangleMeshPointLocator::New();
  locator->Build(subject);
  const auto                                    normals = ComputeVertexNormals(mesh);
  std::vector<TriangleMeshPointLocator::Result> closest;
  locator->FindClosestCompatiblePoints(mesh.GetPoints(),
                                       normals,
                                       std::vector<double>(static_cast<size_t>(mesh.GetNumberOfPoints()), M_PI / 3.0),
                                       closest,
                                       maximumDistance);
  const TriangleMesh::PointArrayType before = mesh.GetPoints();
  auto &                             p = mesh.GetPoints();
  for (size_t i = 0; i < closest.size(); ++i)
  {
    if (closest[i].Found())
    {
      p.row(static_cast<IndexType>(i)) << closest[i].Point[0], closest[i].Point[1], closest[i].Point[2];
    }
  }
  RestoreTurnedTriangles(mesh, before, 0.5);
}
} // namespace

TriangleMesh::Pointer
CutFaceFromSkin(const TriangleMesh & skin, const TriangleMesh & fittedFace, double distance,
                const std::string & skinName)
{
  auto locator = TriangleMeshPointLocator::New();
  locator->Build(fittedFace, true);
  std::vector<TriangleMeshPointLocator::Result> closest;
  // Holes are closed only with skin near the face: a CT's skin surface goes on into the airways through the nostrils
  // and the mouth, and those must not join the face.
  const double nearby = 3.0 * distance;
  locator->FindClosestPoints(skin.GetPoints(), closest, nearby);
  // Skin facing away from the face at its closest point is not face either: a CT's skin surface turns into the
  // nostrils. (Both surfaces are oriented alike; the sign is taken from the majority in case they are not.)
  const auto          skinNormals = ComputeVertexNormals(skin);
  const auto          faceNormals = ComputeTriangleNormals(fittedFace);
  std::vector<double> facing(closest.size(), 0.0);
  long                agree = 0, disagree = 0;
  for (size_t i = 0; i < closest.size(); ++i)
  {
    if (closest[i].Found())
    {
      facing[i] = skinNormals.row(static_cast<Eigen::Index>(i)).dot(faceNormals.row(closest[i].Triangle));
      (facing[i] >= 0.0 ? agree : disagree) += 1;
    }
  }
  const double      sign = agree >= disagree ? 1.0 : -1.0;
  std::vector<char> covered(closest.size()), near(closest.size());
  for (size_t i = 0; i < closest.size(); ++i)
  {
    near[i] = closest[i].Found();
    covered[i] =
      near[i] && closest[i].SquaredDistance <= distance * distance && !closest[i].OnBoundary && sign * facing[i] > 0.5;
  }
  const auto &           t = skin.GetTriangles();
  const auto &           boundary = ComputeEdgeTopology(skin);
  std::vector<IndexType> inside, outside;
  for (IndexType f = 0; f < t.rows(); ++f)
  {
    const bool in = covered[static_cast<size_t>(t(f, 0))] && covered[static_cast<size_t>(t(f, 1))] &&
                    covered[static_cast<size_t>(t(f, 2))];
    (in ? inside : outside).push_back(f);
  }
  if (inside.empty())
  {
    cfThrowMacro(skinName << ": the fitted face template covers none of the skin");
  }
  // The largest covered piece, plus the uncovered pieces it encloses (nostrils, the mouth): all but the largest
  // uncovered piece (the rest of the head) that do not reach the skin's own border.
  const auto             insidePiece = PieceOfTriangles(skin, inside);
  const IndexType        face = MostFrequent(insidePiece);
  std::vector<IndexType> kept;
  for (size_t i = 0; i < inside.size(); ++i)
  {
    if (insidePiece[i] == face)
    {
      kept.push_back(inside[i]);
    }
  }
  if (!outside.empty())
  {
    std::vector<char> onBorder(static_cast<size_t>(skin.GetNumberOfPoints()), 0);
    if (boundary.BoundaryEdges > 0)
    {
      std::map<std::pair<IndexType, IndexType>, int> uses;
      for (IndexType f = 0; f < t.rows(); ++f)
      {
        for (int k = 0; k < 3; ++k)
        {
          const IndexType a = t(f, k), b = t(f, (k + 1) % 3);
          ++uses[{ std::min(a, b), std::max(a, b) }];
        }
      }
      for (const auto & [edge, n] : uses)
      {
        if (n == 1)
        {
          onBorder[static_cast<size_t>(edge.first)] = onBorder[static_cast<size_t>(edge.second)] = 1;
        }
      }
    }
    const auto          outsidePiece = PieceOfTriangles(skin, outside);
    const IndexType     rest = MostFrequent(outsidePiece);
    std::set<IndexType> reachesBorder; // or goes farther from the face than `nearby`
    for (size_t i = 0; i < outside.size(); ++i)
    {
      for (int k = 0; k < 3; ++k)
      {
        const auto v = static_cast<size_t>(t(outside[i], k));
        if (onBorder[v] || !near[v])
        {
          reachesBorder.insert(outsidePiece[i]);
        }
      }
    }
    // Only holes touching the face piece: a vertex shared with it.
    std::vector<char> faceVertex(static_cast<size_t>(skin.GetNumberOfPoints()), 0);
    for (const IndexType f : kept)
    {
      for (int k = 0; k < 3; ++k)
      {
        faceVertex[static_cast<size_t>(t(f, k))] = 1;
      }
    }
    std::set<IndexType> touching;
    for (size_t i = 0; i < outside.size(); ++i)
    {
      for (int k = 0; k < 3; ++k)
      {
        if (faceVertex[static_cast<size_t>(t(outside[i], k))])
        {
          touching.insert(outsidePiece[i]);
        }
      }
    }
    for (size_t i = 0; i < outside.size(); ++i)
    {
      const IndexType piece = outsidePiece[i];
      if (piece != rest && touching.count(piece) && reachesBorder.count(piece) == 0)
      {
        kept.push_back(outside[i]);
      }
    }
    std::sort(kept.begin(), kept.end());
  }
  return ExtractTriangles(skin, kept);
}

CraniofacialTemplateBuilder::CraniofacialTemplateBuilder()
{
  this->SetNumberOfRequiredInputs(0);
  this->SetNumberOfRequiredOutputs(NumberOfCraniofacialParts);
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    this->SetNthOutput(p, this->MakeOutput(p));
    m_Registration[p] = RegistrationFilterType::New();
    m_Remesh[p] = RemeshFilterType::New();
  }
  // The bone templates are remeshed from the fitted generic templates, which are smooth already (below).
  m_Remesh[0]->SetSmoothingIterations(0);
  m_Remesh[1]->SetSmoothingIterations(0);
  m_Fitting = FittingFilterType::New();
}

void
CraniofacialTemplateBuilder::SetInputVolume(const ImageType * image)
{
  this->SetNthInput(VolumeInput, const_cast<ImageType *>(image));
}

const CraniofacialTemplateBuilder::ImageType *
CraniofacialTemplateBuilder::GetInputVolume() const
{
  return dynamic_cast<const ImageType *>(this->GetInput(VolumeInput));
}

void
CraniofacialTemplateBuilder::SetInputMesh(CraniofacialPart part, const TriangleMesh * mesh)
{
  this->SetNthInput(static_cast<unsigned int>(part), const_cast<TriangleMesh *>(mesh));
}

const TriangleMesh *
CraniofacialTemplateBuilder::GetInputMesh(CraniofacialPart part) const
{
  return dynamic_cast<const TriangleMesh *>(this->GetInput(static_cast<unsigned int>(part)));
}

void
CraniofacialTemplateBuilder::SetInputName(CraniofacialPart part, const std::string & name)
{
  if (m_InputNames[static_cast<unsigned int>(part)] != name)
  {
    m_InputNames[static_cast<unsigned int>(part)] = name;
    this->Modified();
  }
}

void
CraniofacialTemplateBuilder::SetGenericTemplates(const CraniofacialTemplates & templates)
{
  m_GenericTemplates = templates;
  this->Modified();
}

void
CraniofacialTemplateBuilder::SetSubjectLandmarks(const LandmarkList & landmarks)
{
  m_SubjectLandmarks = landmarks;
  this->Modified();
}

TriangleMesh::IndexType
CraniofacialTemplateBuilder::GetTargetNumberOfPoints(CraniofacialPart part) const
{
  const IndexType    set[NumberOfCraniofacialParts] = { m_CraniumNumberOfPoints,
                                                        m_MandibleNumberOfPoints,
                                                        m_FaceNumberOfPoints };
  const unsigned int p = static_cast<unsigned int>(part);
  if (set[p] > 0 || m_GenericTemplates.Meshes[p].IsNull())
  {
    return set[p];
  }
  return m_GenericTemplates.Meshes[p]->GetNumberOfPoints();
}

itk::ModifiedTimeType
CraniofacialTemplateBuilder::GetMTime() const
{
  itk::ModifiedTimeType t = std::max(Superclass::GetMTime(), m_Fitting->GetMTime());
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    t = std::max({ t, m_Registration[p]->GetMTime(), m_Remesh[p]->GetMTime() });
  }
  return t;
}

void
CraniofacialTemplateBuilder::GenerateInputRequestedRegion()
{
  if (auto * image = const_cast<ImageType *>(this->GetInputVolume()))
  {
    image->SetRequestedRegionToLargestPossibleRegion();
  }
}

void
CraniofacialTemplateBuilder::CheckSize(CraniofacialPart part, const TriangleMesh & subject,
                                       const std::string & name) const
{
  const double mine = BoundingBoxDiagonal(subject);
  const double generic = BoundingBoxDiagonal(*m_GenericTemplates.GetMesh(part));
  const double ratio = generic > 0 ? mine / generic : 0.0;
  if (!(ratio <= m_MaximumSizeRatio && ratio * m_MaximumSizeRatio >= 1.0))
  {
    cfThrowMacro(name << ": " << mine << " mm across, " << ratio << " times the generic " << CraniofacialPartName(part)
                      << " template (" << generic
                      << " mm): not a head part in millimetres (wrong units, e.g. metres or centimetres?)");
  }
}

void
CraniofacialTemplateBuilder::CheckFit(CraniofacialPart part, const std::string & name) const
{
  const auto & s = m_Summaries[static_cast<unsigned int>(part)];
  const double n = static_cast<double>(m_GenericTemplates.GetMesh(part)->GetNumberOfPoints());
  const double valid = static_cast<double>(s.ValidVertices) / n;
  const char * what = part == CraniofacialPart::Face ? "skin" : CraniofacialPartName(part);
  if (valid < m_MinimumValidFraction || !(s.TemplateToSubjectMean <= m_MaximumFitDistance))
  {
    cfThrowMacro(name << ": does not look like a " << what << ": the generic " << CraniofacialPartName(part)
                      << " template fits " << std::lround(100.0 * valid) << " % of its vertices onto it (at least "
                      << std::lround(100.0 * m_MinimumValidFraction) << " % needed), mean distance "
                      << s.TemplateToSubjectMean << " mm (at most " << m_MaximumFitDistance << ")");
  }
}

void
CraniofacialTemplateBuilder::FitGenericTemplates(
  std::array<TriangleMesh::ConstPointer, NumberOfCraniofacialParts> & subject)
{
  if (const ImageType * volume = this->GetInputVolume())
  {
    m_Fitting->SetInput(volume);
    m_Fitting->SetInputName(m_InputVolumeName);
    m_Fitting->SetTemplates(m_GenericTemplates);
    m_Fitting->SetSubjectLandmarks(m_SubjectLandmarks);
    m_Fitting->SetNumberOfThreads(m_NumberOfThreads);
    m_Fitting->GetRegistrationFilter(CraniofacialPart::Cranium)->SetStart(m_Start);
    m_Fitting->Update();
    for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
    {
      const auto part = static_cast<CraniofacialPart>(p);
      subject[p] = m_Fitting->GetSurfacesFilter()->GetOutput(p);
      m_Fitted[p] = m_Fitting->GetOutput(part);
      m_Summaries[p] = m_Fitting->GetSummary(part);
      const char * surface[] = { " cranium surface", " mandible surface", " skin surface" };
      this->CheckSize(part, *subject[p], m_InputVolumeName + surface[p]);
      this->CheckFit(part, m_InputVolumeName + surface[p]);
    }
    return;
  }
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    const auto   part = static_cast<CraniofacialPart>(p);
    const auto * mesh = this->GetInputMesh(part);
    if (!mesh)
    {
      cfThrowMacro("no " << (part == CraniofacialPart::Face ? "skin" : CraniofacialPartName(part))
                         << " mesh and no CT volume: give the three meshes or a CT");
    }
    mesh->Validate(m_InputNames[p]);
    this->CheckSize(part, *mesh, m_InputNames[p]);
  }
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    const auto part = static_cast<CraniofacialPart>(p);
    auto &     r = m_Registration[p];
    subject[p] = this->GetInputMesh(part);
    const LandmarkPairs pairs = PairLandmarksByLabel(
      m_GenericTemplates.Landmarks[p], m_SubjectLandmarks, m_GenericTemplates.Folder, "subject landmarks");
    r->SetMovingMesh(m_GenericTemplates.Meshes[p]);
    r->SetFixedMesh(subject[p]);
    r->SetMovingLandmarks(pairs.First);
    r->SetFixedLandmarks(pairs.Second);
    r->SetStart(m_Start);
    if (p != static_cast<unsigned int>(CraniofacialPart::Cranium))
    {
      StartFromCraniumPose(*m_Registration[0], *r);
    }
    r->SetNumberOfThreads(m_NumberOfThreads);
    r->SetMovingMeshName(std::string("generic ") + CraniofacialPartName(part) + " template");
    r->SetFixedMeshName(m_InputNames[p]);
    r->Update();
    m_Fitted[p] = r->GetOutput();
    m_Summaries[p] = r->GetSummary();
    this->CheckFit(part, m_InputNames[p]);
    this->UpdateProgress(0.1f + 0.15f * static_cast<float>(p + 1));
  }
}

void
CraniofacialTemplateBuilder::GenerateData()
{
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    if (m_GenericTemplates.Meshes[p].IsNull())
    {
      cfThrowMacro("no generic " << CraniofacialPartName(static_cast<CraniofacialPart>(p))
                                 << " template (SetGenericTemplates)");
    }
  }
  this->UpdateProgress(0.02f);
  std::array<TriangleMesh::ConstPointer, NumberOfCraniofacialParts> subject;
  this->FitGenericTemplates(subject);
  this->UpdateProgress(0.6f);

  const std::string faceName = this->GetInputVolume() ? m_InputVolumeName + " skin surface" : m_InputNames[2];
  const auto        face = CutFaceFromSkin(*subject[2], *m_Fitted[2], m_FaceCutDistance, faceName);
  std::array<TriangleMesh::Pointer, NumberOfCraniofacialParts> remeshed;
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    const auto part = static_cast<CraniofacialPart>(p);
    auto &     r = m_Remesh[p];
    // Bone: the fitted generic template, remeshed and put back onto the subject's surface. A CT's bone surface also
    // has the inner table, the sinus walls and the skull base inside; the template is the outer surface, closed and
    // manifold like the generic one. The face is the subject's skin where the fitted generic face covers it.
    const std::string name = this->GetInputVolume() ? m_InputVolumeName : m_InputNames[p];
    r->SetInput(p == 2 ? face.GetPointer() : m_Fitted[p].GetPointer());
    r->SetInputName(p == 2 ? faceName + " (face cut)" : "generic template fitted onto " + name);
    r->SetTargetNumberOfPoints(this->GetTargetNumberOfPoints(part));
    r->Update();
    remeshed[p] = TriangleMesh::New();
    remeshed[p]->DeepCopy(r->GetOutput());
    if (p < 2)
    {
      ProjectOntoSubject(*remeshed[p], *subject[p], 2.0);
    }
    this->UpdateProgress(0.6f + 0.1f * static_cast<float>(p + 1));
  }

  // Face regions (and any other array of the generic face): from the nearest fitted generic face vertex.
  {
    const TriangleMesh & fitted = *m_Fitted[2];
    auto                 locator = TriangleMeshPointLocator::New();
    locator->Build(fitted);
    std::vector<TriangleMeshPointLocator::Result> closest;
    locator->FindClosestPoints(remeshed[2]->GetPoints(), closest);
    for (const auto & [name, array] : m_GenericTemplates.Meshes[2]->GetPointDataArrays())
    {
      TriangleMesh::DataArrayType values(remeshed[2]->GetNumberOfPoints(), array.Values.cols());
      for (size_t i = 0; i < closest.size(); ++i)
      {
        const auto & r = closest[i];
        IndexType    nearest = fitted.GetTriangles()(r.Triangle, 0);
        double       best = -1.0;
        for (int k = 0; k < 3; ++k)
        {
          if (r.Barycentric[k] > best) // the largest weight is the nearest corner of the triangle
          {
            best = r.Barycentric[k];
            nearest = fitted.GetTriangles()(r.Triangle, k);
          }
        }
        values.row(static_cast<Eigen::Index>(i)) = array.Values.row(nearest);
      }
      remeshed[2]->SetPointData(name, values, array.Integral);
    }
  }
  this->UpdateProgress(0.95f);

  // Landmarks: the subject's own when given, else the generic landmark's point read on the fitted generic template;
  // then the closest new vertex.
  m_Templates = CraniofacialTemplates();
  m_Templates.LandmarkDescriptions = m_GenericTemplates.LandmarkDescriptions;
  m_Templates.Regions = m_GenericTemplates.Regions;
  m_Templates.RegionArrayName = m_GenericTemplates.RegionArrayName;
  m_LandmarkSnapDistances.clear();
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    const TriangleMesh & generic = *m_GenericTemplates.Meshes[p];
    auto                 locator = TriangleMeshPointLocator::New();
    locator->Build(generic);
    std::set<IndexType> movedVertices; // a vertex two landmarks share stays at the first one
    for (const auto & l : m_GenericTemplates.Landmarks[p])
    {
      std::array<double, 3> x{ { 0, 0, 0 } };
      const auto            own = std::find_if(
        m_SubjectLandmarks.begin(), m_SubjectLandmarks.end(), [&l](const Landmark & s) { return s.Label == l.Label; });
      if (own != m_SubjectLandmarks.end())
      {
        x = own->Position;
      }
      else
      {
        TriangleMeshPointLocator::Result r;
        locator->FindClosestPoint(l.Position.data(), r);
        x = PointOnTriangle(*m_Fitted[p], r);
      }
      const Eigen::RowVector3d q(x[0], x[1], x[2]);
      Eigen::Index             v = 0;
      const double             d2 = (remeshed[p]->GetPoints().rowwise() - q).rowwise().squaredNorm().minCoeff(&v);
      // The closest vertex moves onto the landmark unless that turns one of its triangles over (the landmark is then
      // exact on the template, instead of up to an edge away).
      bool moved = false;
      if (movedVertices.insert(static_cast<IndexType>(v)).second)
      {
        const TriangleMesh::PointArrayType before = remeshed[p]->GetPoints();
        remeshed[p]->GetPoints().row(v) = q;
        moved = !RestoreTurnedTriangles(*remeshed[p], before, 0.5);
      }
      m_LandmarkSnapDistances.push_back(moved ? 0.0 : std::sqrt(d2));
      const auto row = remeshed[p]->GetPoints().row(v);
      m_Templates.Landmarks[p].push_back(Landmark{ l.Label, { { row(0), row(1), row(2) } } });
    }
  }
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    auto * out = this->GetOutput(static_cast<CraniofacialPart>(p));
    out->Graft(remeshed[p]);
    m_Templates.Meshes[p] = remeshed[p];
  }
  this->UpdateProgress(1.0f);
}

void
CraniofacialTemplateBuilder::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "InputVolumeName: " << m_InputVolumeName << '\n';
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    os << indent << "InputName[" << CraniofacialPartName(static_cast<CraniofacialPart>(p)) << "]: " << m_InputNames[p]
       << '\n';
  }
  os << indent << "GenericTemplates: "
     << (m_GenericTemplates.Folder.empty() ? std::string("(in memory)") : m_GenericTemplates.Folder) << '\n';
  os << indent << "SubjectLandmarks: " << m_SubjectLandmarks.size() << '\n';
  os << indent << "CraniumNumberOfPoints: " << m_CraniumNumberOfPoints << '\n';
  os << indent << "MandibleNumberOfPoints: " << m_MandibleNumberOfPoints << '\n';
  os << indent << "FaceNumberOfPoints: " << m_FaceNumberOfPoints << '\n';
  os << indent << "FaceCutDistance: " << m_FaceCutDistance << '\n';
  os << indent << "MaximumSizeRatio: " << m_MaximumSizeRatio << '\n';
  os << indent << "MinimumValidFraction: " << m_MinimumValidFraction << '\n';
  os << indent << "MaximumFitDistance: " << m_MaximumFitDistance << '\n';
  os << indent << "Start: " << RegistrationStartName(m_Start) << '\n';
  os << indent << "NumberOfThreads: " << m_NumberOfThreads << '\n';
}
} // namespace cf
