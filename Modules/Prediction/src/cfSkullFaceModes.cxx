#include "cfSkullFaceModes.h"

#include "cfMacro.h"

#include <Eigen/Eigenvalues>

#include <cmath>

namespace cf
{
SkullFaceModes::SkullFaceModes()
  : m_Reconstructor(FaceFromSkullReconstructor::New())
{}

void
SkullFaceModes::SetTargetSegment(const std::string & segment)
{
  m_TargetSegment = segment;
  this->Modified();
}

void
SkullFaceModes::SetKnownSegments(const std::vector<std::string> & segments)
{
  m_RequestedKnownSegments = segments;
  this->Modified();
}

void
SkullFaceModes::SetModel(const ShapeModel * model, const std::string & name,
                         const std::optional<FacePredictionCalibration> & calibration)
{
  if (model == nullptr || model->GetRepresenter() == nullptr)
  {
    cfThrowMacro(name << ": no model");
  }
  const ShapeRepresenter * rep = model->GetRepresenter();
  std::vector<std::string> known;
  for (const auto & s : rep->GetKnownSegmentNames(m_RequestedKnownSegments, m_TargetSegment))
  {
    if (s != m_TargetSegment && rep->GetSegmentIndex(s) >= 0)
    {
      known.push_back(s);
    }
  }
  if (rep->GetSegmentIndex(m_TargetSegment) < 0 || known.empty())
  {
    std::string segments;
    for (const auto & s : rep->GetSegmentNames())
    {
      segments += (segments.empty() ? "'" : ", '") + s + "'";
    }
    cfThrowMacro(name << ": not a skull-face model (skull modes need a '" << m_TargetSegment
                      << "' segment and bone segments; the model has " << rep->GetNumberOfSegments() << " segment"
                      << (rep->GetNumberOfSegments() == 1 ? " " : "s ") << segments << ")");
  }
  m_Model = model;
  m_ModelName = name;
  m_KnownSegments = known;
  m_Reconstructor->SetModel(model);
  m_Reconstructor->SetCalibration(calibration);
  if (calibration)
  {
    // With the warp the calibration was made for, its cross-validated σ² applies (a --noSkullWarp model's too).
    m_Reconstructor->SetSkullWarp(calibration->SkullWarp);
  }
  m_Reconstructor->SetTargetSegment(m_TargetSegment);
  m_Reconstructor->SetKnownSegments(known);
  this->ComputeSkullModes();
  this->Modified();
}

void
SkullFaceModes::ComputeSkullModes()
{
  const ShapeModel &        model = *m_Model;
  const ShapeRepresenter *  rep = model.GetRepresenter();
  const auto                mask = rep->GetSegmentsMask(m_KnownSegments);
  std::vector<Eigen::Index> rows;
  for (Eigen::Index p = 0; p < mask.size(); ++p)
  {
    if (mask[p])
    {
      for (int c = 0; c < 3; ++c)
      {
        rows.push_back(3 * p + c);
      }
    }
  }
  const Eigen::Index m = model.GetNumberOfModes();
  MatrixType         Bg(static_cast<Eigen::Index>(rows.size()), m);
  const VectorType   d = model.GetVariance().cwiseSqrt();
  for (size_t i = 0; i < rows.size(); ++i)
  {
    Bg.row(static_cast<Eigen::Index>(i)) = model.GetBasis().row(rows[i]).cwiseProduct(d.transpose());
  }
  // B_gᵀB_g (m×m) has the nonzero eigenvalues of B_g B_gᵀ, the skull's d_g×d_g covariance without the noise.
  Eigen::SelfAdjointEigenSolver<MatrixType> eigen(Bg.transpose() * Bg);
  const VectorType                          lambda = eigen.eigenvalues().reverse();
  const MatrixType                          V = eigen.eigenvectors().rowwise().reverse();
  Eigen::Index                              r = 0;
  // Below 1e-12·λ₁ an eigenvalue is rounding (the skull rows see fewer directions than the model has modes).
  while (r < lambda.size() && lambda[r] > 1e-12 * lambda[0] && lambda[r] > 0.0)
  {
    ++r;
  }
  m_SkullVariance = lambda.head(r);
  const MatrixType Wg = Bg * V.leftCols(r) * m_SkullVariance.cwiseSqrt().cwiseInverse().asDiagonal();
  m_SkullBasis = MatrixType::Zero(model.GetDimension(), r);
  for (size_t i = 0; i < rows.size(); ++i)
  {
    m_SkullBasis.row(rows[i]) = Wg.row(static_cast<Eigen::Index>(i));
  }
}

void
SkullFaceModes::RequireSkullMode(unsigned mode) const
{
  if (m_Model.IsNull())
  {
    cfThrowMacro("skull modes: no model set");
  }
  const unsigned r = this->GetNumberOfSkullModes();
  if (mode < 1 || mode > r)
  {
    cfThrowMacro(m_ModelName << ": no skull mode " << mode << " (the skull has " << r << " mode" << (r == 1 ? "" : "s")
                             << ", numbered from 1)");
  }
}

SkullFaceModes::VectorType
SkullFaceModes::GetSkullModeShape(unsigned mode, double k) const
{
  this->RequireSkullMode(mode);
  if (!std::isfinite(k))
  {
    cfThrowMacro("skull mode " << mode << ": " << k << " standard deviations is not a finite number");
  }
  const auto j = static_cast<Eigen::Index>(mode - 1);
  return m_Model->GetMean() + (k * std::sqrt(m_SkullVariance[j])) * m_SkullBasis.col(j);
}

FaceFromSkullReconstructor::Prediction
SkullFaceModes::PredictFace(const VectorType & x)
{
  if (m_Model.IsNull())
  {
    cfThrowMacro("skull modes: no model set");
  }
  return m_Reconstructor->Predict(
    x, ShapeRepresenter::ValidityType::Constant(m_Model->GetRepresenter()->GetNumberOfPoints(), true));
}

TriangleMesh::Pointer
SkullFaceModes::MakeFaceMesh(const FaceFromSkullReconstructor::Prediction & prediction) const
{
  const ShapeRepresenter * rep = m_Model->GetRepresenter();
  auto                     face = rep->VectorToMesh(prediction.Shape, rep->RequireSegment(m_TargetSegment));
  if (prediction.PredictedStd.size() == face->GetNumberOfPoints())
  {
    face->SetPointData(FaceFromSkullReconstructor::PredictedStdArrayName, prediction.PredictedStd);
    face->SetPointData(FaceFromSkullReconstructor::PredictedStd3DArrayName, prediction.PredictedStd3D);
  }
  return face;
}

void
SkullFaceModes::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Model: " << m_ModelName << (m_Model ? "" : " (none)") << '\n';
  os << indent << "TargetSegment: " << m_TargetSegment << '\n';
  os << indent << "KnownSegments:";
  for (const auto & s : m_KnownSegments)
  {
    os << ' ' << s;
  }
  os << '\n' << indent << "NumberOfSkullModes: " << this->GetNumberOfSkullModes() << '\n';
  os << indent << "Reconstructor:\n";
  m_Reconstructor->Print(os, indent.GetNextIndent());
}
} // namespace cf
