#include "cfShapeRepresenter.h"

#include "cfMacro.h"

#include <cmath>

namespace cf
{
namespace
{
/** The cells whose points are all kept, re-indexed by `newIndex` (-1 = dropped). */
template <typename TCells>
TCells
KeptCells(const TCells & cells, const std::vector<TriangleMesh::IndexType> & newIndex)
{
  TCells       out(cells.rows(), cells.cols());
  Eigen::Index kept = 0;
  for (Eigen::Index f = 0; f < cells.rows(); ++f)
  {
    bool all = true;
    for (Eigen::Index c = 0; c < cells.cols(); ++c)
    {
      out(kept, c) = newIndex[static_cast<size_t>(cells(f, c))];
      all = all && out(kept, c) >= 0;
    }
    kept += all ? 1 : 0;
  }
  out.conservativeResize(kept, cells.cols());
  return out;
}
} // namespace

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
ShapeRepresenter::AddLineSegment(const std::string & name, const TriangleMesh * mesh, LineArrayType lines)
{
  if (mesh == nullptr)
  {
    cfThrowMacro("segment '" << name << "': no mesh");
  }
  this->AddSegmentSubset(name, mesh, {}, mesh->GetNumberOfPoints(), {}, std::move(lines));
}

void
ShapeRepresenter::AddSegmentSubset(const std::string & name, const TriangleMesh * modelMesh,
                                   std::vector<IndexType> templatePointIds, IndexType templateNumberOfPoints,
                                   const TriangleMesh::TriangleArrayType & templateTriangles, LineArrayType lines)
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
  if (lines.rows() > 0)
  {
    if (modelMesh->GetNumberOfTriangles() > 0 || templateTriangles.rows() > 0)
    {
      cfThrowMacro("segment '" << name << "': both triangles and lines (a segment's cells are of one kind)");
    }
    if (lines.minCoeff() < 0 || lines.maxCoeff() >= modelMesh->GetNumberOfPoints())
    {
      cfThrowMacro("segment '" << name << "': a line refers to a point outside [0, " << modelMesh->GetNumberOfPoints()
                               << ")");
    }
  }
  const bool hasTriangles = modelMesh->GetNumberOfTriangles() > 0 || templateTriangles.rows() > 0;
  for (const auto & other : m_Segments)
  {
    const bool otherHasTriangles = other.Mesh->GetNumberOfTriangles() > 0 || other.TemplateTriangles.rows() > 0;
    if ((lines.rows() > 0 && otherHasTriangles) || (hasTriangles && other.Lines.rows() > 0))
    {
      cfThrowMacro("segment '" << name << "': a representer holds triangle meshes or line meshes, not both (segment '"
                               << other.Name << "' differs)");
    }
  }
  Segment s;
  s.Name = name;
  s.Lines = std::move(lines);
  s.Mesh = TriangleMesh::New();
  s.Mesh->DeepCopy(modelMesh);
  // The validity of the template itself is not part of the shape description.
  s.Mesh->RemovePointData(ValidityArrayName);
  s.TemplatePointIds = std::move(templatePointIds);
  s.TemplateNumberOfPoints = templateNumberOfPoints;
  s.TemplateTriangles = templateTriangles;
  s.PointOffset = m_NumberOfPoints;
  if (s.Lines.rows() > 0)
  {
    m_CellSize = 2;
  }
  m_NumberOfPoints += modelMesh->GetNumberOfPoints();
  m_Segments.push_back(std::move(s));
  this->Modified();
}

void
ShapeRepresenter::RequireTriangleCells(const std::string & what) const
{
  if (m_CellSize != 3)
  {
    cfThrowMacro(what << " is a line-mesh model (" << m_CellSize
                      << "-point cells); a skull–face model of triangle meshes is needed");
  }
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

const ShapeRepresenter::LineArrayType &
ShapeRepresenter::GetSegmentLines(unsigned segment) const
{
  return this->GetSegment(segment).Lines;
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
    mesh->SetPoints(P);
    mesh->SetTriangles(KeptCells(s.Mesh->GetTriangles(), newIndex));
    for (const auto & kv : s.Mesh->GetPointDataArrays())
    {
      TriangleMesh::DataArrayType v(static_cast<Eigen::Index>(kept.size()), kv.second.Values.cols());
      for (size_t j = 0; j < kept.size(); ++j)
      {
        v.row(static_cast<Eigen::Index>(j)) = kv.second.Values.row(kept[j]);
      }
      mesh->SetPointData(kv.first, v, kv.second.Integral);
    }
    out->AddSegmentSubset(
      s.Name, mesh, templateIds, s.TemplateNumberOfPoints, s.TemplateTriangles, KeptCells(s.Lines, newIndex));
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
        a.Mesh->GetTriangles() != b.Mesh->GetTriangles() || a.Lines.rows() != b.Lines.rows() || a.Lines != b.Lines)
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

ShapeRepresenter::CellArrayType
ShapeRepresenter::CreateUnionCells() const
{
  IndexType count = 0;
  for (const auto & s : m_Segments)
  {
    count += m_CellSize == 2 ? s.Lines.rows() : s.Mesh->GetNumberOfTriangles();
  }
  CellArrayType cells(count, m_CellSize);
  IndexType     f = 0;
  for (const auto & s : m_Segments)
  {
    const IndexType n = m_CellSize == 2 ? s.Lines.rows() : s.Mesh->GetNumberOfTriangles();
    if (m_CellSize == 2)
    {
      cells.middleRows(f, n) = s.Lines.array() + s.PointOffset;
    }
    else
    {
      cells.middleRows(f, n) = s.Mesh->GetTriangles().array() + s.PointOffset;
    }
    f += n;
  }
  return cells;
}

void
ShapeRepresenter::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "NumberOfPoints: " << m_NumberOfPoints << '\n';
  os << indent << "CellSize: " << m_CellSize << '\n';
  for (const auto & s : m_Segments)
  {
    os << indent << "Segment " << s.Name << ": offset " << s.PointOffset << ", " << s.Mesh->GetNumberOfPoints()
       << " points of " << s.TemplateNumberOfPoints << ", " << s.Mesh->GetNumberOfTriangles() << " triangles, "
       << s.Lines.rows() << " lines\n";
  }
}
} // namespace cf
