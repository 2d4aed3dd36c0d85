#include "cfShapeModelModes.h"

#include "cfMacro.h"

#include <cmath>
#include <iomanip>
#include <sstream>

namespace cf
{
std::vector<ModeVariance>
ComputeModeVariances(const Eigen::VectorXd & variances)
{
  if (variances.size() > 0 && !(variances.minCoeff() >= 0.0 && variances.allFinite()))
  {
    cfThrowMacro("mode variances: a variance is negative or not finite");
  }
  const double total = variances.sum();
  if (!(total > 0.0))
  {
    cfThrowMacro("mode variances: the model has no variance (" << variances.size() << " modes, all 0)");
  }
  std::vector<ModeVariance> rows;
  double                    cumulative = 0.0;
  for (Eigen::Index j = 0; j < variances.size(); ++j)
  {
    cumulative += variances[j];
    ModeVariance r;
    r.Mode = static_cast<unsigned>(j + 1);
    r.Variance = variances[j];
    r.StandardDeviation = std::sqrt(variances[j]);
    r.ExplainedFraction = variances[j] / total;
    r.CumulativeFraction = cumulative / total;
    rows.push_back(r);
  }
  return rows;
}

void
ShapeModelModes::SetModel(const ShapeModel * model, const std::string & name)
{
  if (model == nullptr || model->GetRepresenter() == nullptr)
  {
    cfThrowMacro(name << ": no model");
  }
  m_Model = model;
  m_ModelName = name;
  m_Segments.clear();
  this->Modified();
}

const ShapeModel &
ShapeModelModes::RequireModel() const
{
  if (m_Model.IsNull())
  {
    cfThrowMacro("shape model modes: no model set");
  }
  return *m_Model;
}

void
ShapeModelModes::SetStandardDeviations(double k)
{
  if (!(std::isfinite(k) && k > 0.0))
  {
    cfThrowMacro("standardDeviations = " << k << ": must be finite and > 0");
  }
  if (k != m_StandardDeviations)
  {
    m_StandardDeviations = k;
    this->Modified();
  }
}

void
ShapeModelModes::SetSegments(const std::vector<std::string> & segments)
{
  const ShapeRepresenter * rep = this->RequireModel().GetRepresenter();
  for (const auto & s : segments)
  {
    if (rep->GetSegmentIndex(s) < 0)
    {
      std::ostringstream names;
      for (const auto & n : rep->GetSegmentNames())
      {
        names << (names.tellp() > 0 ? ", " : "") << n;
      }
      cfThrowMacro(m_ModelName << ": no segment '" << s << "' (the model has " << names.str() << ")");
    }
  }
  m_Segments = segments;
  this->Modified();
}

void
ShapeModelModes::RequireMode(unsigned mode) const
{
  const auto m = this->RequireModel().GetNumberOfModes();
  if (mode < 1 || mode > m)
  {
    cfThrowMacro(m_ModelName << ": no mode " << mode << " (the model has " << m << " mode" << (m == 1 ? "" : "s")
                             << ", numbered from 1)");
  }
}

std::vector<unsigned>
ShapeModelModes::GetBatchModes(const std::vector<unsigned> & modes) const
{
  if (!modes.empty())
  {
    for (const unsigned j : modes)
    {
      this->RequireMode(j);
    }
    return modes;
  }
  const auto            m = static_cast<unsigned>(this->RequireModel().GetNumberOfModes());
  std::vector<unsigned> first;
  for (unsigned j = 1; j <= std::min(m, m_NumberOfModes); ++j)
  {
    first.push_back(j);
  }
  return first;
}

ShapeModelModes::VectorType
ShapeModelModes::GetModeShape(unsigned mode, double k) const
{
  this->RequireMode(mode);
  if (!std::isfinite(k))
  {
    cfThrowMacro("mode " << mode << ": " << k << " standard deviations is not a finite number");
  }
  const ShapeModel & model = *m_Model;
  const auto         j = static_cast<Eigen::Index>(mode - 1);
  return model.GetMean() + (k * std::sqrt(model.GetVariance()[j])) * model.GetBasis().col(j);
}

std::vector<ModeVariance>
ShapeModelModes::GetModeVariances() const
{
  return ComputeModeVariances(this->RequireModel().GetVariance());
}

TriangleMesh::Pointer
ShapeModelModes::MakeMesh(const VectorType & x) const
{
  return this->MakeMesh(x, m_Segments);
}

TriangleMesh::Pointer
ShapeModelModes::MakeMesh(const VectorType & x, const std::vector<std::string> & segments) const
{
  const ShapeRepresenter * rep = this->RequireModel().GetRepresenter();
  std::vector<unsigned>    ids;
  for (const auto & s : segments.empty() ? rep->GetSegmentNames() : segments)
  {
    ids.push_back(rep->RequireSegment(s));
  }
  std::vector<TriangleMesh::Pointer> parts;
  TriangleMesh::IndexType            np = 0, nt = 0;
  for (const unsigned s : ids)
  {
    parts.push_back(rep->VectorToMesh(x, s));
    np += parts.back()->GetNumberOfPoints();
    nt += parts.back()->GetNumberOfTriangles();
  }
  // Segments side by side; a point data array is kept when every segment has it with the same width.
  TriangleMesh::PointArrayType    P(np, 3);
  TriangleMesh::TriangleArrayType T(nt, 3);
  TriangleMesh::DataArrayType     label(np, 1);
  TriangleMesh::PointDataMapType  data = parts.front()->GetPointDataArrays();
  for (const auto & part : parts)
  {
    for (auto it = data.begin(); it != data.end();)
    {
      const bool shared =
        part->HasPointData(it->first) && part->GetPointData(it->first).cols() == it->second.Values.cols();
      it = shared ? std::next(it) : data.erase(it);
    }
  }
  for (auto & [name, array] : data)
  {
    array.Values.resize(np, array.Values.cols()); // not conservative: every row is filled below
  }
  TriangleMesh::IndexType p = 0, f = 0;
  for (size_t i = 0; i < parts.size(); ++i)
  {
    const TriangleMesh & part = *parts[i];
    const auto           n = part.GetNumberOfPoints();
    P.middleRows(p, n) = part.GetPoints();
    T.middleRows(f, part.GetNumberOfTriangles()) = part.GetTriangles().array() + p;
    label.middleRows(p, n).setConstant(static_cast<double>(ids[i]));
    for (auto & [name, array] : data)
    {
      array.Values.middleRows(p, n) = part.GetPointData(name);
    }
    p += n;
    f += part.GetNumberOfTriangles();
  }
  auto mesh = TriangleMesh::New();
  mesh->SetPoints(P);
  mesh->SetTriangles(T);
  for (auto & [name, array] : data)
  {
    mesh->SetPointData(name, array.Values, array.Integral);
  }
  mesh->SetPointData(SegmentArrayName, label, true);
  return mesh;
}

ShapeRepresenter::LineArrayType
ShapeModelModes::MakeLines(const std::vector<std::string> & segments) const
{
  const ShapeRepresenter * rep = this->RequireModel().GetRepresenter();
  if (rep->GetCellSize() != 2)
  {
    return {};
  }
  // The segments in MakeMesh's order, their points side by side.
  std::vector<ShapeRepresenter::LineArrayType> parts;
  TriangleMesh::IndexType                      offset = 0, count = 0;
  for (const auto & name : segments.empty() ? rep->GetSegmentNames() : segments)
  {
    const unsigned s = rep->RequireSegment(name);
    parts.push_back(rep->GetSegmentLines(s).array() + offset);
    offset += rep->GetSegmentMesh(s)->GetNumberOfPoints();
    count += parts.back().rows();
  }
  ShapeRepresenter::LineArrayType lines(count, 2);
  TriangleMesh::IndexType         row = 0;
  for (const auto & part : parts)
  {
    lines.middleRows(row, part.rows()) = part;
    row += part.rows();
  }
  return lines;
}

std::string
ShapeModelModes::MakeShapeName(unsigned mode, double k, const std::string & prefix) const
{
  const auto         m = this->RequireModel().GetNumberOfModes();
  const int          width = std::max(2, static_cast<int>(std::to_string(m).size()));
  std::ostringstream name;
  name << prefix << '_' << std::setw(width) << std::setfill('0') << mode << '_' << (k < 0 ? "minus" : "plus")
       << std::defaultfloat << std::setprecision(6) << std::abs(k) << "sd";
  return name.str();
}

void
ShapeModelModes::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Model: " << m_ModelName << (m_Model ? "" : " (none)") << '\n';
  os << indent << "Mode: " << m_Mode << '\n';
  os << indent << "StandardDeviations: " << m_StandardDeviations << '\n';
  os << indent << "NumberOfModes: " << m_NumberOfModes << '\n';
  os << indent << "Segments:";
  for (const auto & s : m_Segments)
  {
    os << ' ' << s;
  }
  os << (m_Segments.empty() ? " (all)\n" : "\n");
}
} // namespace cf
