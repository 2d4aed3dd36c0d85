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
  m_Points = std::move(points);
  for (auto it = m_PointData.begin(); it != m_PointData.end();)
  {
    it = (it->second.Values.rows() != m_Points.rows()) ? m_PointData.erase(it) : std::next(it);
  }
  this->Modified();
}

void
TriangleMesh::SetTriangles(TriangleArrayType triangles)
{
  m_Triangles = std::move(triangles);
  this->Modified();
}

void
TriangleMesh::SetPointData(const std::string & name, DataArrayType values, bool integral)
{
  if (values.rows() != m_Points.rows())
  {
    cfThrowMacro("point data array '" << name << "' has " << values.rows() << " rows but the mesh has "
                                      << m_Points.rows() << " points");
  }
  m_PointData[name] = PointDataArray{ std::move(values), integral };
  this->Modified();
}

bool
TriangleMesh::HasPointData(const std::string & name) const
{
  return m_PointData.count(name) != 0;
}

const TriangleMesh::DataArrayType &
TriangleMesh::GetPointData(const std::string & name) const
{
  const auto it = m_PointData.find(name);
  if (it == m_PointData.end())
  {
    cfThrowMacro("mesh has no point data array named '" << name << "'");
  }
  return it->second.Values;
}

void
TriangleMesh::RemovePointData(const std::string & name)
{
  if (m_PointData.erase(name) > 0)
  {
    this->Modified();
  }
}

std::array<double, 6>
TriangleMesh::GetBounds() const
{
  std::array<double, 6> b{ 0, 0, 0, 0, 0, 0 };
  if (m_Points.rows() == 0)
  {
    return b;
  }
  for (int c = 0; c < 3; ++c)
  {
    b[2 * c] = m_Points.col(c).minCoeff();
    b[2 * c + 1] = m_Points.col(c).maxCoeff();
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
  m_Points = other->m_Points;
  m_Triangles = other->m_Triangles;
  m_PointData = other->m_PointData;
  this->Modified();
}

void
TriangleMesh::Validate(const std::string & what) const
{
  if (m_Points.rows() == 0 || m_Triangles.rows() == 0)
  {
    cfThrowMacro(what << ": empty mesh (" << m_Points.rows() << " points, " << m_Triangles.rows() << " triangles)");
  }
  if (!m_Points.allFinite())
  {
    IndexType bad = 0;
    while (bad < m_Points.rows() && m_Points.row(bad).allFinite())
    {
      ++bad;
    }
    cfThrowMacro(what << ": point " << bad << " has a non-finite coordinate (NaN or infinity)");
  }
  if (m_Triangles.minCoeff() < 0 || m_Triangles.maxCoeff() >= m_Points.rows())
  {
    cfThrowMacro(what << ": a triangle refers to a point index outside [0, " << m_Points.rows() << ")");
  }
}

void
TriangleMesh::Initialize()
{
  Superclass::Initialize();
  m_Points.resize(0, 3);
  m_Triangles.resize(0, 3);
  m_PointData.clear();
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
  // Arrays are values, so grafting copies them; the meshes here are at most a few hundred MB.
  this->DeepCopy(mesh);
}

void
TriangleMesh::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "NumberOfPoints: " << m_Points.rows() << '\n';
  os << indent << "NumberOfTriangles: " << m_Triangles.rows() << '\n';
  const auto b = this->GetBounds();
  os << indent << "Bounds: [" << b[0] << ", " << b[1] << "] [" << b[2] << ", " << b[3] << "] [" << b[4] << ", " << b[5]
     << "]\n";
  for (const auto & kv : m_PointData)
  {
    os << indent << "PointData " << kv.first << ": " << kv.second.Values.cols() << " component(s)"
       << (kv.second.Integral ? ", integral" : "") << '\n';
  }
}
} // namespace cf
