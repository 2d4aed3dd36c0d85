#include "cfTriangleMesh.h"

#include "cfMacro.h"

#include <array>
#include <cmath>
#include <sstream>

namespace cf
{
void
TriangleMesh::SetPoints(PointArrayType points)
{
  m_Storage->Points = std::move(points);
  for (auto it = m_Storage->PointData.begin(); it != m_Storage->PointData.end();)
  {
    it = (it->second.Values.rows() != m_Storage->Points.rows()) ? m_Storage->PointData.erase(it) : std::next(it);
  }
  this->Modified();
}

void
TriangleMesh::SetTriangles(TriangleArrayType triangles)
{
  m_Storage->Triangles = std::make_shared<TriangleArrayType>(std::move(triangles));
  this->Modified();
}

void
TriangleMesh::ShareTriangles(const TriangleMesh * other)
{
  if (other == nullptr || other == this)
  {
    return;
  }
  m_Storage->Triangles = other->m_Storage->Triangles;
  this->Modified();
}

TriangleMesh::TriangleArrayType &
TriangleMesh::GetTriangles()
{
  if (m_Storage->Triangles.use_count() > 1)
  {
    m_Storage->Triangles = std::make_shared<TriangleArrayType>(*m_Storage->Triangles);
  }
  return *m_Storage->Triangles;
}

void
TriangleMesh::SetPointData(const std::string & name, DataArrayType values, bool integral)
{
  if (values.rows() != m_Storage->Points.rows())
  {
    cfThrowMacro("point data array '" << name << "' has " << values.rows() << " rows but the mesh has "
                                      << m_Storage->Points.rows() << " points");
  }
  m_Storage->PointData[name] = PointDataArray{ std::move(values), integral };
  this->Modified();
}

bool
TriangleMesh::HasPointData(const std::string & name) const
{
  return m_Storage->PointData.count(name) != 0;
}

const TriangleMesh::DataArrayType &
TriangleMesh::GetPointData(const std::string & name) const
{
  const auto it = m_Storage->PointData.find(name);
  if (it == m_Storage->PointData.end())
  {
    cfThrowMacro("mesh has no point data array named '" << name << "'");
  }
  return it->second.Values;
}

void
TriangleMesh::RemovePointData(const std::string & name)
{
  if (m_Storage->PointData.erase(name) > 0)
  {
    this->Modified();
  }
}

std::array<double, 6>
TriangleMesh::GetBounds() const
{
  std::array<double, 6> b{ 0, 0, 0, 0, 0, 0 };
  if (m_Storage->Points.rows() == 0)
  {
    return b;
  }
  for (int c = 0; c < 3; ++c)
  {
    b[2 * c] = m_Storage->Points.col(c).minCoeff();
    b[2 * c + 1] = m_Storage->Points.col(c).maxCoeff();
  }
  return b;
}

void
TriangleMesh::DeepCopy(const TriangleMesh * other)
{
  if (other == nullptr || other == this)
  {
    return;
  }
  m_Storage = std::make_shared<Storage>(*other->m_Storage);
  this->Modified();
}

void
TriangleMesh::Validate(const std::string & what) const
{
  if (m_Storage->Points.rows() == 0 || m_Storage->Triangles->rows() == 0)
  {
    cfThrowMacro(what << ": empty mesh (" << m_Storage->Points.rows() << " points, " << m_Storage->Triangles->rows()
                      << " triangles)");
  }
  this->ValidatePoints(what);
  if (m_Storage->Triangles->minCoeff() < 0 || m_Storage->Triangles->maxCoeff() >= m_Storage->Points.rows())
  {
    cfThrowMacro(what << ": a triangle refers to a point index outside [0, " << m_Storage->Points.rows() << ")");
  }
}

void
TriangleMesh::ValidatePoints(const std::string & what) const
{
  if (m_Storage->Points.rows() == 0)
  {
    cfThrowMacro(what << ": no points");
  }
  if (!m_Storage->Points.allFinite())
  {
    IndexType bad = 0;
    while (bad < m_Storage->Points.rows() && m_Storage->Points.row(bad).allFinite())
    {
      ++bad;
    }
    cfThrowMacro(what << ": point " << bad << " has a non-finite coordinate (NaN or infinity)");
  }
}

void
TriangleMesh::Initialize()
{
  Superclass::Initialize();
  // A new block, never a cleared one: a mesh grafted from this one keeps its arrays.
  m_Storage = std::make_shared<Storage>();
}

void
TriangleMesh::Graft(const itk::DataObject * data)
{
  if (data == nullptr)
  {
    return;
  }
  const auto * mesh = dynamic_cast<const TriangleMesh *>(data);
  if (mesh == nullptr)
  {
    cfThrowMacro("cannot graft a " << data->GetNameOfClass() << " onto a TriangleMesh");
  }
  m_Storage = mesh->m_Storage;
  this->Modified();
}

void
TriangleMesh::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "NumberOfPoints: " << m_Storage->Points.rows() << '\n';
  os << indent << "NumberOfTriangles: " << m_Storage->Triangles->rows() << '\n';
  const auto b = this->GetBounds();
  os << indent << "Bounds: [" << b[0] << ", " << b[1] << "] [" << b[2] << ", " << b[3] << "] [" << b[4] << ", " << b[5]
     << "]\n";
  for (const auto & kv : m_Storage->PointData)
  {
    os << indent << "PointData " << kv.first << ": " << kv.second.Values.cols() << " component(s)"
       << (kv.second.Integral ? ", integral" : "") << '\n';
  }
}
} // namespace cf
