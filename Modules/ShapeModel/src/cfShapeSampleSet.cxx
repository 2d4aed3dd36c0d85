#include "cfShapeSampleSet.h"

#include "cfMacro.h"

namespace cf
{
void
ShapeSampleSet::SetRepresenter(const ShapeRepresenter * representer)
{
  m_Representer = representer;
  m_NumberOfSubjects = 0;
  m_Names.clear();
  const IndexType d = representer ? representer->GetDimension() : 0;
  const IndexType p = representer ? representer->GetNumberOfPoints() : 0;
  m_Data.resize(d, 0);
  m_Validity.resize(p, 0);
  this->Modified();
}

void
ShapeSampleSet::Reserve(IndexType columns)
{
  if (columns <= m_Data.cols())
  {
    return;
  }
  const IndexType capacity = std::max<IndexType>(columns, 2 * m_Data.cols());
  m_Data.conservativeResize(Eigen::NoChange, capacity);
  m_Validity.conservativeResize(Eigen::NoChange, capacity);
}

void
ShapeSampleSet::AddSubject(const std::string & name, const std::vector<const TriangleMesh *> & segments)
{
  if (!m_Representer)
  {
    cfThrowMacro(name << ": no representer set on the sample set");
  }
  VectorType   x;
  ValidityType valid;
  m_Representer->MeshesToVector(segments, name, x, valid);
  this->AddSubjectVector(name, x, valid);
}

void
ShapeSampleSet::AddSubjectVector(const std::string & name, const VectorType & x, const ValidityType & valid)
{
  if (m_Representer && x.size() != m_Representer->GetDimension())
  {
    cfThrowMacro(name << ": shape vector of length " << x.size() << " but the representer has dimension "
                      << m_Representer->GetDimension());
  }
  if (!m_Representer && m_NumberOfSubjects > 0 && x.size() != m_Data.rows())
  {
    cfThrowMacro(name << ": shape vector of length " << x.size() << " but the other subjects have " << m_Data.rows());
  }
  if (x.size() == 0 || x.size() % 3 != 0)
  {
    cfThrowMacro(name << ": shape vector of length " << x.size() << " (a positive multiple of 3 is needed)");
  }
  const IndexType p = x.size() / 3;
  if (valid.size() != 0 && valid.size() != p)
  {
    cfThrowMacro(name << ": validity of " << valid.size() << " points for a shape of " << p << " points");
  }
  for (IndexType i = 0; i < p; ++i)
  {
    if ((valid.size() == 0 || valid[i]) && !x.segment<3>(3 * i).allFinite())
    {
      cfThrowMacro(name << ": point " << i << " has a non-finite coordinate (NaN or infinity)");
    }
  }
  if (m_NumberOfSubjects == 0 && m_Data.rows() != x.size())
  {
    m_Data.resize(x.size(), 0);
    m_Validity.resize(p, 0);
  }
  this->Reserve(m_NumberOfSubjects + 1);
  m_Data.col(m_NumberOfSubjects) = x;
  if (valid.size() == 0)
  {
    m_Validity.col(m_NumberOfSubjects).setConstant(true);
  }
  else
  {
    m_Validity.col(m_NumberOfSubjects) = valid;
    // Invalid points hold zeros so that nothing downstream can pick up a stray value.
    for (IndexType i = 0; i < p; ++i)
    {
      if (!valid[i])
      {
        m_Data.col(m_NumberOfSubjects).segment<3>(3 * i).setZero();
      }
    }
  }
  m_Names.push_back(name);
  ++m_NumberOfSubjects;
  this->Modified();
}

void
ShapeSampleSet::SetData(MatrixType data, ValidityMatrixType validity, std::vector<std::string> names)
{
  if (m_Representer && data.rows() != m_Representer->GetDimension())
  {
    cfThrowMacro("sample set: data matrix with " << data.rows() << " rows but the representer has dimension "
                                                 << m_Representer->GetDimension());
  }
  if (data.rows() % 3 != 0)
  {
    cfThrowMacro("sample set: data matrix with " << data.rows() << " rows (a multiple of 3 is needed)");
  }
  const IndexType n = data.cols();
  if (validity.size() == 0)
  {
    validity.setConstant(data.rows() / 3, n, true);
  }
  if (validity.rows() != data.rows() / 3 || validity.cols() != n)
  {
    cfThrowMacro("sample set: validity matrix " << validity.rows() << "×" << validity.cols() << " for data "
                                                << data.rows() << "×" << n);
  }
  if (names.empty())
  {
    for (IndexType i = 0; i < n; ++i)
    {
      names.push_back("subject " + std::to_string(i));
    }
  }
  if (static_cast<IndexType>(names.size()) != n)
  {
    cfThrowMacro("sample set: " << names.size() << " names for " << n << " subjects");
  }
  for (IndexType j = 0; j < n; ++j)
  {
    for (IndexType i = 0; i < validity.rows(); ++i)
    {
      if (!validity(i, j))
      {
        data.col(j).segment<3>(3 * i).setZero();
      }
      else if (!data.col(j).segment<3>(3 * i).allFinite())
      {
        cfThrowMacro(names[static_cast<size_t>(j)] << ": point " << i
                                                   << " has a non-finite coordinate (NaN or infinity)");
      }
    }
  }
  m_Data = std::move(data);
  m_Validity = std::move(validity);
  m_Names = std::move(names);
  m_NumberOfSubjects = n;
  this->Modified();
}

bool
ShapeSampleSet::HasMissingData() const
{
  return m_NumberOfSubjects > 0 && !this->GetValidity().all();
}

ShapeSampleSet::ValidityType
ShapeSampleSet::GetCommonValidity() const
{
  ValidityType common = ValidityType::Constant(m_Validity.rows(), true);
  for (IndexType j = 0; j < m_NumberOfSubjects; ++j)
  {
    common = common && m_Validity.col(j);
  }
  return common;
}

ShapeSampleSet::Pointer
ShapeSampleSet::CreateSubset(const std::vector<IndexType> & subjects) const
{
  auto out = Self::New();
  out->m_Representer = m_Representer;
  MatrixType               data(m_Data.rows(), static_cast<Eigen::Index>(subjects.size()));
  ValidityMatrixType       validity(m_Validity.rows(), static_cast<Eigen::Index>(subjects.size()));
  std::vector<std::string> names;
  for (size_t k = 0; k < subjects.size(); ++k)
  {
    const IndexType j = subjects[k];
    if (j < 0 || j >= m_NumberOfSubjects)
    {
      cfThrowMacro("sample set: subject index " << j << " outside [0, " << m_NumberOfSubjects << ")");
    }
    data.col(static_cast<Eigen::Index>(k)) = m_Data.col(j);
    validity.col(static_cast<Eigen::Index>(k)) = m_Validity.col(j);
    names.push_back(m_Names[static_cast<size_t>(j)]);
  }
  out->m_Data = std::move(data);
  out->m_Validity = std::move(validity);
  out->m_Names = std::move(names);
  out->m_NumberOfSubjects = static_cast<IndexType>(subjects.size());
  return out;
}

ShapeSampleSet::Pointer
ShapeSampleSet::CreateLeaveOneOut(IndexType subject) const
{
  std::vector<IndexType> keep;
  for (IndexType j = 0; j < m_NumberOfSubjects; ++j)
  {
    if (j != subject)
    {
      keep.push_back(j);
    }
  }
  return this->CreateSubset(keep);
}

std::vector<TriangleMesh::Pointer>
ShapeSampleSet::GetSubjectMeshes(IndexType subject) const
{
  if (!m_Representer)
  {
    cfThrowMacro("sample set: no representer to make meshes");
  }
  if (subject < 0 || subject >= m_NumberOfSubjects)
  {
    cfThrowMacro("sample set: subject index " << subject << " outside [0, " << m_NumberOfSubjects << ")");
  }
  const VectorType                   x = m_Data.col(subject);
  const ValidityType                 v = m_Validity.col(subject);
  const bool                         partial = !v.all();
  std::vector<TriangleMesh::Pointer> meshes;
  for (unsigned s = 0; s < m_Representer->GetNumberOfSegments(); ++s)
  {
    meshes.push_back(m_Representer->VectorToMesh(x, s, partial ? &v : nullptr));
  }
  return meshes;
}

void
ShapeSampleSet::DeepCopy(const ShapeSampleSet * other)
{
  if (other == nullptr || other == this)
  {
    return;
  }
  m_Representer = other->m_Representer;
  m_Data = other->m_Data.leftCols(other->m_NumberOfSubjects);
  m_Validity = other->m_Validity.leftCols(other->m_NumberOfSubjects);
  m_Names = other->m_Names;
  m_NumberOfSubjects = other->m_NumberOfSubjects;
  this->Modified();
}

void
ShapeSampleSet::Initialize()
{
  Superclass::Initialize();
  m_Data.resize(m_Data.rows(), 0);
  m_Validity.resize(m_Validity.rows(), 0);
  m_Names.clear();
  m_NumberOfSubjects = 0;
}

void
ShapeSampleSet::Graft(const itk::DataObject * data)
{
  if (data == nullptr)
  {
    return;
  }
  const auto * other = dynamic_cast<const ShapeSampleSet *>(data);
  if (other == nullptr)
  {
    cfThrowMacro("cannot graft a " << data->GetNameOfClass() << " onto a ShapeSampleSet");
  }
  this->DeepCopy(other);
}

void
ShapeSampleSet::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "NumberOfSubjects: " << m_NumberOfSubjects << '\n';
  os << indent << "Dimension: " << m_Data.rows() << '\n';
  os << indent << "HasMissingData: " << (this->HasMissingData() ? "yes" : "no") << '\n';
  os << indent << "Representer: " << (m_Representer ? m_Representer->GetNameOfClass() : "(none)") << '\n';
}
} // namespace cf
