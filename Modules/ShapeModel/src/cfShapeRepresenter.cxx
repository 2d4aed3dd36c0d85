#include "cfShapeRepresenter.h"

#include "cfMacro.h"

#include <cmath>

namespace cf
{
void
ShapeRepresenter::AddSegment(const std::string & name, const TriangleMesh * reference)
{
  if (reference == nullptr)
  {
    cfThrowMacro("segment '" << name << "': no template mesh");
  }
  reference->Validate("segment '" + name + "' template");
  this->AddSegmentSubset(name, reference, {}, reference->GetNumberOfPoints(), reference->GetTriangles());
}

void
ShapeRepresenter::AddSegmentSubset(const std::string & name, const TriangleMesh * modelMesh,
                                   std::vector<IndexType> templatePointIds, IndexType templateNumberOfPoints,
                                   const TriangleMesh::TriangleArrayType & templateTriangles)
{
  if (name.empty())
  {
    cfThrowMacro("shape representer: a segment needs a name");
  }
  if (this->GetSegmentIndex(name) >= 0)
  {
    cfThrowMacro("segment '" << name << "': added twice");
  }
  if (modelMesh == nullptr || modelMesh->GetNumberOfPoints() == 0)
  {
    cfThrowMacro("segment '" << name << "': empty mesh");
  }
  if (!templatePointIds.empty())
  {
    if (static_cast<IndexType>(templatePointIds.size()) != modelMesh->GetNumberOfPoints())
    {
      cfThrowMacro("segment '" << name << "': " << templatePointIds.size() << " template ids for "
                               << modelMesh->GetNumberOfPoints() << " points");
    }
    for (const IndexType id : templatePointIds)
    {
      if (id < 0 || id >= templateNumberOfPoints)
      {
        cfThrowMacro("segment '" << name << "': template point id " << id << " outside [0, " << templateNumberOfPoints
                                 << ")");
      }
    }
  }
  else if (modelMesh->GetNumberOfPoints() != templateNumberOfPoints)
  {
    cfThrowMacro("segment '" << name << "': " << modelMesh->GetNumberOfPoints() << " points but the template has "
                             << templateNumberOfPoints);
  }
  Segment s;
  s.Name = name;
  s.Mesh = TriangleMesh::New();
  s.Mesh->DeepCopy(modelMesh);
  // The validity of the template itself is not part of the shape description.
  s.Mesh->RemovePointData(ValidityArrayName);
  s.TemplatePointIds = std::move(templatePointIds);
  s.TemplateNumberOfPoints = templateNumberOfPoints;
  s.TemplateTriangles = templateTriangles;
  s.PointOffset = m_NumberOfPoints;
  m_NumberOfPoints += modelMesh->GetNumberOfPoints();
  m_Segments.push_back(std::move(s));
  this->Modified();
}

const ShapeRepresenter::Segment &
ShapeRepresenter::GetSegment(unsigned segment) const
{
  if (segment >= m_Segments.size())
  {
    cfThrowMacro("shape representer: segment index " << segment << " outside [0, " << m_Segments.size() << ")");
  }
  return m_Segments[segment];
}

const std::string &
ShapeRepresenter::GetSegmentName(unsigned segment) const
{
  return this->GetSegment(segment).Name;
}

int
ShapeRepresenter::GetSegmentIndex(const std::string & name) const
{
  for (size_t i = 0; i < m_Segments.size(); ++i)
  {
    if (m_Segments[i].Name == name)
    {
      return static_cast<int>(i);
    }
  }
  return -1;
}

unsigned
ShapeRepresenter::RequireSegment(const std::string & name) const
{
  const int i = this->GetSegmentIndex(name);
  if (i < 0)
  {
    std::string known;
    for (const auto & s : m_Segments)
    {
      known += (known.empty() ? "" : ", ") + s.Name;
    }
    cfThrowMacro("segment '" << name << "': not in the model (segments: " << known << ")");
  }
  return static_cast<unsigned>(i);
}

std::vector<std::string>
ShapeRepresenter::GetSegmentNames() const
{
  std::vector<std::string> names;
  for (const auto & s : m_Segments)
  {
    names.push_back(s.Name);
  }
  return names;
}

std::vector<std::string>
ShapeRepresenter::GetKnownSegmentNames(const std::vector<std::string> & segments, const std::string & target) const
{
  if (!segments.empty())
  {
    return segments;
  }
  std::vector<std::string> names;
  for (const auto & s : m_Segments)
  {
    if (s.Name != target)
    {
      names.push_back(s.Name);
    }
  }
  return names;
}

const TriangleMesh *
ShapeRepresenter::GetSegmentMesh(unsigned segment) const
{
  return this->GetSegment(segment).Mesh.GetPointer();
}

ShapeRepresenter::IndexType
ShapeRepresenter::GetSegmentPointOffset(unsigned segment) const
{
  return this->GetSegment(segment).PointOffset;
}

ShapeRepresenter::IndexType
ShapeRepresenter::GetSegmentNumberOfPoints(unsigned segment) const
{
  return this->GetSegment(segment).Mesh->GetNumberOfPoints();
}

const std::vector<ShapeRepresenter::IndexType> &
ShapeRepresenter::GetSegmentTemplatePointIds(unsigned segment) const
{
  return this->GetSegment(segment).TemplatePointIds;
}

ShapeRepresenter::IndexType
ShapeRepresenter::GetSegmentTemplateNumberOfPoints(unsigned segment) const
{
  return this->GetSegment(segment).TemplateNumberOfPoints;
}

const TriangleMesh::TriangleArrayType &
ShapeRepresenter::GetSegmentTemplateTriangles(unsigned segment) const
{
  return this->GetSegment(segment).TemplateTriangles;
}

ShapeRepresenter::ValidityType
ShapeRepresenter::GetSegmentsMask(const std::vector<std::string> & segments) const
{
  ValidityType mask = ValidityType::Constant(m_NumberOfPoints, false);
  for (const auto & name : segments)
  {
    const Segment & s = m_Segments[this->RequireSegment(name)];
    mask.segment(s.PointOffset, s.Mesh->GetNumberOfPoints()).setConstant(true);
  }
  return mask;
}

void
ShapeRepresenter::SegmentToVector(unsigned segment, const TriangleMesh * mesh, const std::string & what, VectorType & x,
                                  ValidityType & valid) const
{
  const Segment & s = this->GetSegment(segment);
  if (x.size() != this->GetDimension())
  {
    x.setZero(this->GetDimension());
  }
  if (valid.size() != m_NumberOfPoints)
  {
    valid.setConstant(m_NumberOfPoints, false);
  }
  const IndexType n = s.Mesh->GetNumberOfPoints();
  if (mesh == nullptr)
  {
    valid.segment(s.PointOffset, n).setConstant(false);
    x.segment(3 * s.PointOffset, 3 * n).setZero();
    return;
  }
  if (mesh->GetNumberOfPoints() != s.TemplateNumberOfPoints)
  {
    cfThrowMacro(what << ": " << mesh->GetNumberOfPoints() << " points but the " << s.Name << " template has "
                      << s.TemplateNumberOfPoints << " (meshes must be in correspondence with the template)");
  }
  if (mesh->GetNumberOfTriangles() > 0 &&
      !(mesh->GetTriangles().rows() == s.TemplateTriangles.rows() && mesh->GetTriangles() == s.TemplateTriangles))
  {
    cfThrowMacro(what << ": triangles differ from the " << s.Name
                      << " template (a different topology; meshes must be in correspondence with the template)");
  }
  const TriangleMesh::DataArrayType * validArray = nullptr;
  if (mesh->HasPointData(ValidityArrayName))
  {
    validArray = &mesh->GetPointData(ValidityArrayName);
  }
  const auto & P = mesh->GetPoints();
  for (IndexType i = 0; i < n; ++i)
  {
    const IndexType t = s.TemplatePointIds.empty() ? i : s.TemplatePointIds[static_cast<size_t>(i)];
    const bool      ok = validArray == nullptr || (*validArray)(t, 0) != 0.0;
    const IndexType row = s.PointOffset + i;
    if (ok && !P.row(t).allFinite())
    {
      cfThrowMacro(what << ": point " << t << " has a non-finite coordinate (NaN or infinity)");
    }
    valid[row] = ok;
    for (int c = 0; c < 3; ++c)
    {
      x[3 * row + c] = ok ? P(t, c) : 0.0;
    }
  }
}

void
ShapeRepresenter::MeshesToVector(const std::vector<const TriangleMesh *> & meshes, const std::string & what,
                                 VectorType & x, ValidityType & valid) const
{
  if (meshes.size() != m_Segments.size())
  {
    cfThrowMacro(what << ": " << meshes.size() << " meshes given for " << m_Segments.size() << " segments");
  }
  x.setZero(this->GetDimension());
  valid.setConstant(m_NumberOfPoints, false);
  for (unsigned s = 0; s < m_Segments.size(); ++s)
  {
    this->SegmentToVector(s, meshes[s], what + " " + m_Segments[s].Name, x, valid);
  }
}

TriangleMesh::Pointer
ShapeRepresenter::VectorToMesh(const VectorType & x, unsigned segment, const ValidityType * valid) const
{
  const Segment & s = this->GetSegment(segment);
  if (x.size() != this->GetDimension())
  {
    cfThrowMacro("shape vector of length " << x.size() << " for a representer of dimension " << this->GetDimension());
  }
  auto mesh = TriangleMesh::New();
  mesh->DeepCopy(s.Mesh);
  const IndexType              n = s.Mesh->GetNumberOfPoints();
  TriangleMesh::PointArrayType P(n, 3);
  P = Eigen::Map<const TriangleMesh::PointArrayType>(x.data() + 3 * s.PointOffset, n, 3);
  mesh->GetPoints() = P;
  if (valid != nullptr)
  {
    mesh->SetPointData(ValidityArrayName, valid->segment(s.PointOffset, n).cast<double>().matrix(), true);
  }
  mesh->Modified();
  return mesh;
}

std::vector<ShapeRepresenter::IndexType>
ShapeRepresenter::SubsetPointIds(const ValidityType & keep)
{
  std::vector<IndexType> ids;
  for (IndexType i = 0; i < keep.size(); ++i)
  {
    if (keep[i])
    {
      ids.push_back(i);
    }
  }
  return ids;
}

ShapeRepresenter::Pointer
ShapeRepresenter::CreateSubset(const ValidityType & keep) const
{
  if (keep.size() != m_NumberOfPoints)
  {
    cfThrowMacro("shape representer: a subset mask of " << keep.size() << " points for " << m_NumberOfPoints);
  }
  auto out = Self::New();
  for (const auto & s : m_Segments)
  {
    const IndexType        n = s.Mesh->GetNumberOfPoints();
    std::vector<IndexType> newIndex(static_cast<size_t>(n), -1);
    std::vector<IndexType> templateIds;
    for (IndexType i = 0; i < n; ++i)
    {
      if (keep[s.PointOffset + i])
      {
        newIndex[static_cast<size_t>(i)] = static_cast<IndexType>(templateIds.size());
        templateIds.push_back(s.TemplatePointIds.empty() ? i : s.TemplatePointIds[static_cast<size_t>(i)]);
      }
    }
    if (templateIds.empty())
    {
      cfThrowMacro("segment '" << s.Name << "': no point left in the subset (valid in no subject?)");
    }
    auto                         mesh = TriangleMesh::New();
    TriangleMesh::PointArrayType P(static_cast<Eigen::Index>(templateIds.size()), 3);
    std::vector<IndexType>       kept;
    for (IndexType i = 0, j = 0; i < n; ++i)
    {
      if (newIndex[static_cast<size_t>(i)] >= 0)
      {
        P.row(j++) = s.Mesh->GetPoints().row(i);
        kept.push_back(i);
      }
    }
    std::vector<std::array<IndexType, 3>> tris;
    const auto &                          T = s.Mesh->GetTriangles();
    for (Eigen::Index f = 0; f < T.rows(); ++f)
    {
      const IndexType a = newIndex[static_cast<size_t>(T(f, 0))], b = newIndex[static_cast<size_t>(T(f, 1))],
                      c = newIndex[static_cast<size_t>(T(f, 2))];
      if (a >= 0 && b >= 0 && c >= 0)
      {
        tris.push_back({ a, b, c });
      }
    }
    TriangleMesh::TriangleArrayType TT(static_cast<Eigen::Index>(tris.size()), 3);
    for (size_t f = 0; f < tris.size(); ++f)
    {
      TT.row(static_cast<Eigen::Index>(f)) << tris[f][0], tris[f][1], tris[f][2];
    }
    mesh->SetPoints(P);
    mesh->SetTriangles(TT);
    for (const auto & kv : s.Mesh->GetPointDataArrays())
    {
      TriangleMesh::DataArrayType v(static_cast<Eigen::Index>(kept.size()), kv.second.Values.cols());
      for (size_t j = 0; j < kept.size(); ++j)
      {
        v.row(static_cast<Eigen::Index>(j)) = kv.second.Values.row(kept[j]);
      }
      mesh->SetPointData(kv.first, v, kv.second.Integral);
    }
    out->AddSegmentSubset(s.Name, mesh, templateIds, s.TemplateNumberOfPoints, s.TemplateTriangles);
  }
  return out;
}

bool
ShapeRepresenter::IsEquivalentTo(const ShapeRepresenter & other) const
{
  if (other.m_Segments.size() != m_Segments.size())
  {
    return false;
  }
  for (size_t i = 0; i < m_Segments.size(); ++i)
  {
    const Segment & a = m_Segments[i];
    const Segment & b = other.m_Segments[i];
    if (a.Name != b.Name || a.Mesh->GetNumberOfPoints() != b.Mesh->GetNumberOfPoints() ||
        a.TemplatePointIds != b.TemplatePointIds || a.TemplateNumberOfPoints != b.TemplateNumberOfPoints ||
        a.Mesh->GetTriangles().rows() != b.Mesh->GetTriangles().rows() ||
        a.Mesh->GetTriangles() != b.Mesh->GetTriangles())
    {
      return false;
    }
  }
  return true;
}

TriangleMesh::Pointer
ShapeRepresenter::CreateUnionMesh() const
{
  IndexType nt = 0;
  for (const auto & s : m_Segments)
  {
    nt += s.Mesh->GetNumberOfTriangles();
  }
  TriangleMesh::PointArrayType    P(m_NumberOfPoints, 3);
  TriangleMesh::TriangleArrayType T(nt, 3);
  IndexType                       f = 0;
  for (const auto & s : m_Segments)
  {
    P.middleRows(s.PointOffset, s.Mesh->GetNumberOfPoints()) = s.Mesh->GetPoints();
    T.middleRows(f, s.Mesh->GetNumberOfTriangles()) = s.Mesh->GetTriangles().array() + s.PointOffset;
    f += s.Mesh->GetNumberOfTriangles();
  }
  auto mesh = TriangleMesh::New();
  mesh->SetPoints(P);
  mesh->SetTriangles(T);
  return mesh;
}

void
ShapeRepresenter::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "NumberOfPoints: " << m_NumberOfPoints << '\n';
  for (const auto & s : m_Segments)
  {
    os << indent << "Segment " << s.Name << ": offset " << s.PointOffset << ", " << s.Mesh->GetNumberOfPoints()
       << " points of " << s.TemplateNumberOfPoints << ", " << s.Mesh->GetNumberOfTriangles() << " triangles\n";
  }
}
} // namespace cf
