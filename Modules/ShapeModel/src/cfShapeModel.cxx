#include "cfShapeModel.h"

#include "cfMacro.h"

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include <cmath>

namespace cf
{
void
ShapeModel::SetParameters(const ShapeRepresenter * representer, VectorType mean, MatrixType basis, VectorType variance,
                          double noiseVariance)
{
  if (representer == nullptr)
  {
    cfThrowMacro("shape model: no representer");
  }
  if (mean.size() != representer->GetDimension())
  {
    cfThrowMacro("shape model: mean of length " << mean.size() << " but the representer has dimension "
                                                << representer->GetDimension());
  }
  if (basis.rows() != mean.size())
  {
    cfThrowMacro("shape model: basis with " << basis.rows() << " rows for a mean of length " << mean.size());
  }
  if (variance.size() != basis.cols())
  {
    cfThrowMacro("shape model: " << variance.size() << " variances for " << basis.cols() << " modes");
  }
  if (!mean.allFinite() || !basis.allFinite() || !variance.allFinite() || !std::isfinite(noiseVariance))
  {
    cfThrowMacro("shape model: non-finite value (NaN or infinity) in the mean, basis or variances");
  }
  if (variance.size() > 0 && variance.minCoeff() < 0.0)
  {
    cfThrowMacro("shape model: negative mode variance " << variance.minCoeff());
  }
  if (noiseVariance < 0.0)
  {
    cfThrowMacro("shape model: negative noise variance " << noiseVariance);
  }
  m_Representer = representer;
  m_Mean = std::move(mean);
  m_Basis = std::move(basis);
  m_Variance = std::move(variance);
  m_NoiseVariance = noiseVariance;
  if (m_Scores.rows() != m_Basis.cols())
  {
    m_Scores.resize(0, 0);
    m_SubjectNames.clear();
  }
  this->Modified();
}

ShapeModel::MatrixType
ShapeModel::GetScaledBasis(IndexType numberOfModes) const
{
  const IndexType k = (numberOfModes <= 0 || numberOfModes > m_Basis.cols()) ? m_Basis.cols() : numberOfModes;
  return m_Basis.leftCols(k) * m_Variance.head(k).cwiseSqrt().asDiagonal();
}

void
ShapeModel::SetScores(MatrixType scores, std::vector<std::string> subjectNames)
{
  if (scores.size() > 0 && scores.rows() != m_Basis.cols())
  {
    cfThrowMacro("shape model: scores with " << scores.rows() << " rows for " << m_Basis.cols() << " modes");
  }
  if (!subjectNames.empty() && static_cast<Eigen::Index>(subjectNames.size()) != scores.cols())
  {
    cfThrowMacro("shape model: " << subjectNames.size() << " subject names for " << scores.cols() << " score columns");
  }
  if (!scores.allFinite())
  {
    cfThrowMacro("shape model: non-finite score (NaN or infinity)");
  }
  m_Scores = std::move(scores);
  m_SubjectNames = std::move(subjectNames);
  this->Modified();
}

void
ShapeModel::SetMean(VectorType mean)
{
  if (mean.size() != m_Mean.size())
  {
    cfThrowMacro("shape model: mean of length " << mean.size() << " for a model of dimension " << m_Mean.size());
  }
  if (!mean.allFinite())
  {
    cfThrowMacro("shape model: non-finite value (NaN or infinity) in the mean");
  }
  m_Mean = std::move(mean);
  this->Modified();
}

ShapeModel::MatrixType
ShapeModel::GetTrainingCoordinates() const
{
  // Undo statismo's shrinkage α = d/(d² + σ²)·y.
  MatrixType Y = m_Scores;
  for (Eigen::Index j = 0; j < Y.rows(); ++j)
  {
    const double d = std::sqrt(m_Variance[j]);
    Y.row(j) *= d > 0.0 ? (m_Variance[j] + m_NoiseVariance) / d : 0.0;
  }
  return Y;
}

void
ShapeModel::SetLandmarks(LandmarkList landmarks)
{
  for (const auto & l : landmarks)
  {
    if (!m_Representer)
    {
      cfThrowMacro("shape model: landmarks need the representer (set the parameters first)");
    }
    const unsigned s = m_Representer->RequireSegment(l.Segment);
    if (l.Vertex < 0 || l.Vertex >= m_Representer->GetSegmentNumberOfPoints(s))
    {
      cfThrowMacro("landmark '" << l.Label << "': point " << l.Vertex << " outside segment " << l.Segment);
    }
  }
  m_Landmarks = std::move(landmarks);
  this->Modified();
}

void
ShapeModel::SetBuilderInfo(const std::string & builderName, std::map<std::string, std::string> parameters,
                           const std::string & buildTime)
{
  m_BuilderName = builderName;
  m_BuilderParameters = std::move(parameters);
  m_BuildTime = buildTime;
  this->Modified();
}

ShapeModel::VectorType
ShapeModel::ComputeCoefficients(const VectorType & x) const
{
  if (x.size() != m_Mean.size())
  {
    cfThrowMacro("shape vector of length " << x.size() << " for a model of dimension " << m_Mean.size());
  }
  VectorType a = m_Basis.transpose() * (x - m_Mean);
  for (Eigen::Index j = 0; j < a.size(); ++j)
  {
    const double den = m_Variance[j] + m_NoiseVariance;
    a[j] = den > 0.0 ? a[j] * std::sqrt(m_Variance[j]) / den : 0.0;
  }
  return a;
}

ShapeModel::VectorType
ShapeModel::ComputeCoefficientsForPartialShape(const VectorType & x, const ValidityType & valid,
                                               IndexType numberOfModes, double noiseVariance) const
{
  if (x.size() != m_Mean.size() || valid.size() * 3 != m_Mean.size())
  {
    cfThrowMacro("partial shape of length " << x.size() << " (" << valid.size() << " flags) for a model of dimension "
                                            << m_Mean.size());
  }
  const IndexType k = (numberOfModes <= 0 || numberOfModes > m_Basis.cols()) ? m_Basis.cols() : numberOfModes;
  const double    s2 = noiseVariance < 0.0 ? m_NoiseVariance : noiseVariance;
  const IndexType nv = valid.count();
  if (nv == 0)
  {
    return VectorType::Zero(k);
  }
  MatrixType Q(3 * nv, k);
  VectorType r(3 * nv);
  for (IndexType i = 0, row = 0; i < valid.size(); ++i)
  {
    if (valid[i])
    {
      for (int c = 0; c < 3; ++c)
      {
        Q.row(row) = m_Basis.block(3 * i + c, 0, 1, k);
        r[row] = x[3 * i + c] - m_Mean[3 * i + c];
        ++row;
      }
    }
  }
  Q *= m_Variance.head(k).cwiseSqrt().asDiagonal();
  MatrixType M = Q.transpose() * Q;
  M.diagonal().array() += s2;
  if (s2 > 0.0)
  {
    return M.ldlt().solve(Q.transpose() * r);
  }
  return M.completeOrthogonalDecomposition().solve(Q.transpose() * r);
}

ShapeModel::VectorType
ShapeModel::DrawSample(const VectorType & coefficients) const
{
  if (coefficients.size() > m_Basis.cols())
  {
    cfThrowMacro("shape model: " << coefficients.size() << " coefficients for " << m_Basis.cols() << " modes");
  }
  const IndexType k = coefficients.size();
  return m_Mean + m_Basis.leftCols(k) * (m_Variance.head(k).cwiseSqrt().cwiseProduct(coefficients));
}

ShapeModel::VectorType
ShapeModel::DrawRandomSample(std::mt19937_64 & generator, IndexType numberOfModes, bool addNoise) const
{
  const IndexType k = (numberOfModes <= 0 || numberOfModes > m_Basis.cols()) ? m_Basis.cols() : numberOfModes;
  std::normal_distribution<double> normal(0.0, 1.0);
  VectorType                       a(k);
  for (IndexType j = 0; j < k; ++j)
  {
    a[j] = normal(generator);
  }
  VectorType s = this->DrawSample(a);
  if (addNoise && m_NoiseVariance > 0.0)
  {
    const double sd = std::sqrt(m_NoiseVariance);
    for (Eigen::Index i = 0; i < s.size(); ++i)
    {
      s[i] += sd * normal(generator);
    }
  }
  return s;
}

ShapeModel::VectorType
ShapeModel::Project(const VectorType & x, IndexType numberOfModes) const
{
  if (x.size() != m_Mean.size())
  {
    cfThrowMacro("shape vector of length " << x.size() << " for a model of dimension " << m_Mean.size());
  }
  const IndexType k = (numberOfModes <= 0 || numberOfModes > m_Basis.cols()) ? m_Basis.cols() : numberOfModes;
  return m_Mean + m_Basis.leftCols(k) * (m_Basis.leftCols(k).transpose() * (x - m_Mean));
}

double
ShapeModel::ComputeMahalanobisDistance(const VectorType & x) const
{
  return this->ComputeCoefficients(x).norm();
}

std::vector<TriangleMesh::Pointer>
ShapeModel::VectorToMeshes(const VectorType & x) const
{
  std::vector<TriangleMesh::Pointer> meshes;
  for (unsigned s = 0; s < m_Representer->GetNumberOfSegments(); ++s)
  {
    meshes.push_back(m_Representer->VectorToMesh(x, s));
  }
  return meshes;
}

TriangleMesh::Pointer
ShapeModel::VectorToMesh(const VectorType & x, const std::string & segment) const
{
  return m_Representer->VectorToMesh(x, m_Representer->RequireSegment(segment));
}

ShapeModel::Pointer
ShapeModel::CreateTruncated(IndexType numberOfModes) const
{
  const IndexType k = (numberOfModes <= 0 || numberOfModes > m_Basis.cols()) ? m_Basis.cols() : numberOfModes;
  auto            out = Self::New();
  out->SetParameters(m_Representer, m_Mean, m_Basis.leftCols(k), m_Variance.head(k), m_NoiseVariance);
  if (m_Scores.size() > 0)
  {
    out->SetScores(m_Scores.topRows(k), m_SubjectNames);
  }
  out->m_Landmarks = m_Landmarks;
  out->m_BuilderName = m_BuilderName;
  out->m_BuilderParameters = m_BuilderParameters;
  out->m_BuilderParameters["truncatedToModes"] = std::to_string(k);
  out->m_BuildTime = m_BuildTime;
  return out;
}

void
ShapeModel::DeepCopy(const ShapeModel * other)
{
  if (other == nullptr || other == this)
  {
    return;
  }
  m_Representer = other->m_Representer;
  m_Mean = other->m_Mean;
  m_Basis = other->m_Basis;
  m_Variance = other->m_Variance;
  m_NoiseVariance = other->m_NoiseVariance;
  m_Scores = other->m_Scores;
  m_SubjectNames = other->m_SubjectNames;
  m_Landmarks = other->m_Landmarks;
  m_BuilderName = other->m_BuilderName;
  m_BuilderParameters = other->m_BuilderParameters;
  m_BuildTime = other->m_BuildTime;
  this->Modified();
}

void
ShapeModel::Initialize()
{
  Superclass::Initialize();
}

void
ShapeModel::Graft(const itk::DataObject * data)
{
  if (data == nullptr)
  {
    return;
  }
  const auto * other = dynamic_cast<const ShapeModel *>(data);
  if (other == nullptr)
  {
    cfThrowMacro("cannot graft a " << data->GetNameOfClass() << " onto a ShapeModel");
  }
  this->DeepCopy(other);
}

void
ShapeModel::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Dimension: " << m_Mean.size() << '\n';
  os << indent << "NumberOfModes: " << m_Basis.cols() << '\n';
  os << indent << "TotalVariance: " << m_Variance.sum() << '\n';
  os << indent << "NoiseVariance: " << m_NoiseVariance << '\n';
  os << indent << "NumberOfTrainingSubjects: " << m_Scores.cols() << '\n';
  os << indent << "NumberOfLandmarks: " << m_Landmarks.size() << '\n';
  os << indent << "Builder: " << m_BuilderName << '\n';
  for (const auto & kv : m_BuilderParameters)
  {
    os << indent << "  " << kv.first << ": " << kv.second << '\n';
  }
  if (m_Representer)
  {
    m_Representer->Print(os, indent.GetNextIndent());
  }
}
} // namespace cf
