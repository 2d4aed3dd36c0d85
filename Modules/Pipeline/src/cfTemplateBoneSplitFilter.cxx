#include "cfTemplateBoneSplitFilter.h"

#include "cfMacro.h"
#include "cfMeshMeasures.h"
#include "cfTriangleMeshPointLocator.h"

#include <algorithm>
#include <numeric>

namespace cf
{
namespace
{
using IndexType = TriangleMesh::IndexType;

/** A piece of the mandible apart from the rest is the jaw's (a fragment cut off around a filling) when its median
 * distance from the fitted mandible template is within this share of MaximumDistance. */
constexpr double JawFragmentDistance = 0.65;

/** Connected pieces of the triangles with label `label` (sharing an edge): piece id per triangle, -1 for the others.
 * Returns the number of pieces. */
IndexType
Pieces(const TriangleMesh::TriangleArrayType & t, const std::vector<char> & labels, char label,
       const std::vector<std::vector<IndexType>> & neighbours, std::vector<IndexType> & piece)
{
  piece.assign(static_cast<size_t>(t.rows()), -1);
  IndexType              count = 0;
  std::vector<IndexType> stack;
  for (IndexType f = 0; f < t.rows(); ++f)
  {
    if (labels[static_cast<size_t>(f)] != label || piece[static_cast<size_t>(f)] >= 0)
      continue;
    piece[static_cast<size_t>(f)] = count;
    stack.assign(1, f);
    while (!stack.empty())
    {
      const IndexType g = stack.back();
      stack.pop_back();
      for (const IndexType h : neighbours[static_cast<size_t>(g)])
      {
        if (labels[static_cast<size_t>(h)] == label && piece[static_cast<size_t>(h)] < 0)
        {
          piece[static_cast<size_t>(h)] = count;
          stack.push_back(h);
        }
      }
    }
    ++count;
  }
  return count;
}

/** Triangles sharing an edge with each triangle. */
std::vector<std::vector<IndexType>>
EdgeNeighbours(const TriangleMesh::TriangleArrayType & t)
{
  struct Edge
  {
    IndexType A, B, Triangle;
  };
  std::vector<Edge> edges;
  edges.reserve(static_cast<size_t>(3 * t.rows()));
  for (IndexType f = 0; f < t.rows(); ++f)
    for (int k = 0; k < 3; ++k)
    {
      const IndexType a = t(f, k), b = t(f, (k + 1) % 3);
      edges.push_back({ std::min(a, b), std::max(a, b), f });
    }
  std::sort(edges.begin(), edges.end(), [](const Edge & x, const Edge & y) {
    return x.A < y.A || (x.A == y.A && (x.B < y.B || (x.B == y.B && x.Triangle < y.Triangle)));
  });
  std::vector<std::vector<IndexType>> n(static_cast<size_t>(t.rows()));
  for (size_t i = 0; i < edges.size();)
  {
    size_t j = i;
    while (j < edges.size() && edges[j].A == edges[i].A && edges[j].B == edges[i].B)
      ++j;
    for (size_t p = i; p < j; ++p)
      for (size_t q = i; q < j; ++q)
        if (p != q)
          n[static_cast<size_t>(edges[p].Triangle)].push_back(edges[q].Triangle);
    i = j;
  }
  return n;
}

TriangleMesh::Pointer
Part(const TriangleMesh & joint, IndexType firstPoint, IndexType points, IndexType firstTriangle, IndexType triangles)
{
  auto out = TriangleMesh::New();
  out->SetPoints(joint.GetPoints().middleRows(firstPoint, points));
  TriangleMesh::TriangleArrayType t = joint.GetTriangles().middleRows(firstTriangle, triangles);
  t.array() -= firstPoint;
  out->SetTriangles(t);
  return out;
}
} // namespace

TemplateBoneSplitFilter::TemplateBoneSplitFilter()
{
  this->SetNumberOfRequiredOutputs(2);
  this->SetNthOutput(1, this->MakeOutput(1));
  m_Registration = MeshToMeshRegistrationFilter::New();
}

void
TemplateBoneSplitFilter::SetInputBone(const TriangleMesh * cranium, const TriangleMesh * mandible,
                                      const TriangleMesh * otherBone)
{
  TriangleMesh::ConstPointer bone = cranium;
  for (const TriangleMesh * more : { mandible, otherBone })
  {
    if (more != nullptr && more->GetNumberOfTriangles() > 0)
    {
      bone = AppendMeshes(*bone, *more);
    }
  }
  this->SetInput(bone);
}

void
TemplateBoneSplitFilter::SetTemplates(const TriangleMesh * cranium, const TriangleMesh * mandible)
{
  if (!cranium || !mandible || cranium->GetNumberOfTriangles() == 0 || mandible->GetNumberOfTriangles() == 0)
  {
    cfThrowMacro("bone split: the cranium and mandible templates must both have triangles");
  }
  m_CraniumPoints = cranium->GetNumberOfPoints();
  m_CraniumTriangles = cranium->GetNumberOfTriangles();
  m_JointTemplate = AppendMeshes(*cranium, *mandible);
  m_Registration->SetMovingMesh(m_JointTemplate);
  m_Registration->SetMovingMeshName("cranium + mandible templates");
  this->Modified();
}

itk::ModifiedTimeType
TemplateBoneSplitFilter::GetMTime() const
{
  return std::max(Superclass::GetMTime(), m_Registration->GetMTime());
}

void
TemplateBoneSplitFilter::GenerateData()
{
  if (m_JointTemplate.IsNull())
  {
    cfThrowMacro(this->GetInputName() << ": bone split without templates (SetTemplates)");
  }
  const TriangleMesh * bone = this->GetValidatedInput(); // throws, naming the input, on an empty or corrupt mesh
  m_Registration->SetFixedMesh(bone);
  m_Registration->SetFixedMeshName(this->GetInputName());
  m_Registration->Update();
  const TriangleMesh & fitted = *m_Registration->GetOutput();
  const auto           cranium = Part(fitted, 0, m_CraniumPoints, 0, m_CraniumTriangles);
  const auto           mandible = Part(fitted,
                             m_CraniumPoints,
                             fitted.GetNumberOfPoints() - m_CraniumPoints,
                             m_CraniumTriangles,
                             fitted.GetNumberOfTriangles() - m_CraniumTriangles);

  // Each bone triangle to the part whose fitted template has the nearer point facing the same way: where the teeth
  // touch, an upper tooth's biting surface faces down and a lower one's up, however near they are.
  const auto &                 p = bone->GetPoints();
  const auto &                 t = bone->GetTriangles();
  TriangleMesh::PointArrayType centroids(t.rows(), 3), normals(t.rows(), 3);
  const auto                   vertexNormals = ComputeVertexNormals(*bone);
  for (IndexType f = 0; f < t.rows(); ++f)
  {
    centroids.row(f) = (p.row(t(f, 0)) + p.row(t(f, 1)) + p.row(t(f, 2))) / 3.0;
    const Eigen::RowVector3d n = vertexNormals.row(t(f, 0)) + vertexNormals.row(t(f, 1)) + vertexNormals.row(t(f, 2));
    normals.row(f) = n.norm() > 0 ? Eigen::RowVector3d(n.normalized()) : Eigen::RowVector3d::Zero();
  }
  const std::vector<double>                     angles(static_cast<size_t>(t.rows()), 0.5 * 3.14159265358979323846);
  std::vector<TriangleMeshPointLocator::Result> toCranium, toMandible, anyCranium, anyMandible;
  {
    auto locator = TriangleMeshPointLocator::New();
    locator->SetNumberOfThreads(m_Registration->GetNumberOfThreads());
    locator->Build(*cranium);
    locator->FindClosestCompatiblePoints(centroids, normals, angles, toCranium);
    locator->FindClosestPoints(centroids, anyCranium);
    locator->Build(*mandible);
    locator->FindClosestCompatiblePoints(centroids, normals, angles, toMandible);
    locator->FindClosestPoints(centroids, anyMandible);
  }
  constexpr char         Cranium = 0, Mandible = 1, Neither = 2;
  std::vector<char>      labels(static_cast<size_t>(t.rows()));
  const auto             neighbours = EdgeNeighbours(t);
  std::vector<IndexType> piece;
  // Bone apart from the skull (a vertebra, the hyoid, a fragment): a connected piece of the input of which most lies
  // farther than MaximumDistance from both fitted templates belongs to neither.
  const IndexType        inputPieces = Pieces(t, labels, 0, neighbours, piece);
  std::vector<IndexType> near(static_cast<size_t>(inputPieces), 0), all(static_cast<size_t>(inputPieces), 0);
  const double           d2 = m_MaximumDistance * m_MaximumDistance;
  for (size_t f = 0; f < labels.size(); ++f)
  {
    ++all[static_cast<size_t>(piece[f])];
    near[static_cast<size_t>(piece[f])] +=
      std::min(anyCranium[f].SquaredDistance, anyMandible[f].SquaredDistance) <= d2 ? 1 : 0;
  }
  m_NumberOfDroppedTriangles = 0;
  for (size_t f = 0; f < labels.size(); ++f)
  {
    if (2 * near[static_cast<size_t>(piece[f])] < all[static_cast<size_t>(piece[f])])
    {
      labels[f] = Neither;
      ++m_NumberOfDroppedTriangles;
      continue;
    }
    // Compatible distances when both parts have a compatible point, plain ones otherwise.
    const bool   both = toCranium[f].Found() && toMandible[f].Found();
    const double dc = both ? toCranium[f].SquaredDistance : anyCranium[f].SquaredDistance;
    const double dm = both ? toMandible[f].SquaredDistance : anyMandible[f].SquaredDistance;
    labels[f] = dm < dc ? Mandible : Cranium;
  }
  // A piece of the input that is mostly mandible is all mandible: where the image did separate the jaws (the mandible
  // came as its own piece, only its condyles near the cranium's template), the cut is the image's. (Not the other way:
  // with a closed bite the mandible is a small share of the one piece.)
  std::vector<IndexType> mandibleVotes(static_cast<size_t>(inputPieces), 0);
  for (size_t f = 0; f < labels.size(); ++f)
    mandibleVotes[static_cast<size_t>(piece[f])] += labels[f] == Mandible ? 1 : 0;
  for (size_t f = 0; f < labels.size(); ++f)
  {
    const auto q = static_cast<size_t>(piece[f]);
    if (labels[f] != Neither && 10 * mandibleVotes[q] >= 8 * all[q])
      labels[f] = Mandible;
  }

  // The mandible is the piece that covers most of the fitted mandible template (not the largest: a cervical spine
  // fused to the skull base lies between the rami, and parts of it nearer the mandible's template than the cranium's
  // can outnumber a jaw that the fit left in pieces), and what touches nothing else; the other bits near the contacts
  // go back to the cranium, and cranium bits surrounded by mandible join it.
  const IndexType mandiblePieces = Pieces(t, labels, Mandible, neighbours, piece);
  if (mandiblePieces == 0)
  {
    cfThrowMacro(this->GetInputName() << ": no bone lies nearer the fitted mandible template than the cranium's");
  }
  std::vector<IndexType> size(static_cast<size_t>(mandiblePieces), 0), covered(size.size(), 0);
  std::vector<IndexType> mandibleTriangles;
  for (size_t f = 0; f < piece.size(); ++f)
  {
    if (piece[f] >= 0)
    {
      ++size[static_cast<size_t>(piece[f])];
      mandibleTriangles.push_back(static_cast<IndexType>(f));
    }
  }
  {
    auto locator = TriangleMeshPointLocator::New();
    locator->SetNumberOfThreads(m_Registration->GetNumberOfThreads());
    locator->Build(*ExtractTriangles(*bone, mandibleTriangles));
    std::vector<TriangleMeshPointLocator::Result> toBone;
    locator->FindClosestPoints(mandible->GetPoints(), toBone, m_MaximumDistance);
    for (const auto & r : toBone)
    {
      if (r.Found())
        ++covered[static_cast<size_t>(piece[static_cast<size_t>(mandibleTriangles[static_cast<size_t>(r.Triangle)])])];
    }
  }
  IndexType mainPiece = 0;
  for (IndexType q = 1; q < mandiblePieces; ++q)
  {
    const auto a = static_cast<size_t>(q), b = static_cast<size_t>(mainPiece);
    if (covered[a] > covered[b] || (covered[a] == covered[b] && size[a] > size[b]))
      mainPiece = q;
  }
  // Bits that touch the cranium go back to it. Pieces of mandible touching nothing stay when they follow the fitted
  // mandible template (the jaw cut into pieces where the surfaces lost the region around a filling); the others are a
  // vertebra or the hyoid near the rami (their median distance from the template is about twice a fragment's) and
  // belong to neither.
  std::vector<char> touchesCraniumPiece(static_cast<size_t>(mandiblePieces), 0);
  for (size_t f = 0; f < labels.size(); ++f)
    if (piece[f] >= 0)
      for (const IndexType h : neighbours[f])
        if (labels[static_cast<size_t>(h)] == Cranium)
          touchesCraniumPiece[static_cast<size_t>(piece[f])] = 1;
  std::vector<std::vector<double>> fragmentDistances(static_cast<size_t>(mandiblePieces));
  for (size_t f = 0; f < labels.size(); ++f)
    if (piece[f] >= 0 && piece[f] != mainPiece && !touchesCraniumPiece[static_cast<size_t>(piece[f])])
      fragmentDistances[static_cast<size_t>(piece[f])].push_back(anyMandible[f].SquaredDistance);
  std::vector<char> apart(static_cast<size_t>(mandiblePieces), 0);
  const double      fragment2 = JawFragmentDistance * JawFragmentDistance * d2;
  for (size_t q = 0; q < apart.size(); ++q)
  {
    auto & d = fragmentDistances[q];
    if (d.empty())
      continue;
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
    apart[q] = d[d.size() / 2] > fragment2;
  }
  for (size_t f = 0; f < labels.size(); ++f)
  {
    if (piece[f] < 0 || piece[f] == mainPiece)
      continue;
    const auto q = static_cast<size_t>(piece[f]);
    if (touchesCraniumPiece[q])
      labels[f] = Cranium;
    else if (apart[q])
    {
      labels[f] = Neither;
      ++m_NumberOfDroppedTriangles;
    }
  }
  const IndexType        craniumPieces = Pieces(t, labels, Cranium, neighbours, piece);
  std::vector<IndexType> craniumSize(static_cast<size_t>(craniumPieces), 0);
  std::vector<char>      touchesCranium(static_cast<size_t>(craniumPieces), 0), touchesMandible(craniumSize.size(), 0);
  for (size_t f = 0; f < labels.size(); ++f)
  {
    if (piece[f] < 0)
      continue;
    ++craniumSize[static_cast<size_t>(piece[f])];
    for (const IndexType h : neighbours[f])
      if (labels[static_cast<size_t>(h)] == Mandible)
        touchesMandible[static_cast<size_t>(piece[f])] = 1;
  }
  const IndexType craniumLargest = std::max_element(craniumSize.begin(), craniumSize.end()) - craniumSize.begin();
  for (size_t f = 0; f < labels.size(); ++f)
  {
    // A cranium piece cut off from the main one by mandible lies inside the mandible.
    if (piece[f] >= 0 && piece[f] != craniumLargest && touchesMandible[static_cast<size_t>(piece[f])])
      labels[f] = Mandible;
  }

  std::vector<IndexType> ids[3];
  for (size_t f = 0; f < labels.size(); ++f)
    ids[static_cast<size_t>(labels[f])].push_back(static_cast<IndexType>(f));
  this->GetCraniumOutput()->Graft(ExtractTriangles(*bone, ids[0]));
  this->GetMandibleOutput()->Graft(ExtractTriangles(*bone, ids[1]));
}

void
TemplateBoneSplitFilter::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Templates: " << (m_JointTemplate ? "set" : "none") << '\n';
  os << indent << "MaximumDistance: " << m_MaximumDistance << '\n';
  os << indent << "NumberOfDroppedTriangles: " << m_NumberOfDroppedTriangles << '\n';
}
} // namespace cf
