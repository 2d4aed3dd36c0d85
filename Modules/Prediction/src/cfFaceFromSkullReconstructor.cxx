#include "cfFaceFromSkullReconstructor.h"

#include "cfMacro.h"
#include "cfMeshMeasures.h"
#include "cfParallelFor.h"
#include "cfParallelLinearAlgebra.h"

#include "itkMultiThreaderBase.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <cmath>
#include <random>
#include <limits>
#include <sstream>

namespace cf
{
namespace
{
/** UᵀU over the given rows of U (increasing): by runs of consecutive rows, without copying them, when they are
 * few (a whole skull is one run per segment); else from a copy of the rows. */
Eigen::MatrixXd
GramOfRows(const Eigen::Ref<const Eigen::MatrixXd> & U, const std::vector<Eigen::Index> & rows)
{
  std::vector<std::pair<Eigen::Index, Eigen::Index>> runs; // first row, number of rows
  for (const Eigen::Index r : rows)
  {
    if (!runs.empty() && runs.back().first + runs.back().second == r)
    {
      ++runs.back().second;
    }
    else
    {
      runs.emplace_back(r, 1);
    }
  }
  if (runs.size() > 16)
  {
    Eigen::MatrixXd Ur(static_cast<Eigen::Index>(rows.size()), U.cols());
    for (size_t i = 0; i < rows.size(); ++i)
    {
      Ur.row(static_cast<Eigen::Index>(i)) = U.row(rows[i]);
    }
    return ComputeGram(Ur);
  }
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(U.cols(), U.cols());
  for (const auto & run : runs)
  {
    G += ComputeGram(U.middleRows(run.first, run.second));
  }
  return G;
}

/** Wilson–Hilferty approximation of the χ²_k quantile at standard-normal quantile z. */
double
ChiSquareQuantile(double k, double z)
{
  const double a = 2.0 / (9.0 * k);
  const double c = 1.0 - a + z * std::sqrt(a);
  return k * c * c * c;
}

void
SortedEigen(const Eigen::MatrixXd & S, Eigen::VectorXd & values, Eigen::MatrixXd & vectors)
{
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(S);
  values = eig.eigenvalues().reverse().cwiseMax(0.0);
  vectors = eig.eigenvectors().rowwise().reverse();
}

/** (Λ + σ²)⁻¹ with a pseudo-inverse at σ² = 0. */
Eigen::VectorXd
InverseShifted(const Eigen::VectorXd & lambda, double sigma2)
{
  Eigen::VectorXd inv(lambda.size());
  const double    tol = 1e-10 * (lambda.size() ? lambda.maxCoeff() : 0.0);
  for (Eigen::Index j = 0; j < lambda.size(); ++j)
  {
    const double v = lambda[j] + sigma2;
    inv[j] = (sigma2 > 0.0 || lambda[j] > tol) && v > 0.0 ? 1.0 / v : 0.0;
  }
  return inv;
}

/** Kernel PLS2 (NIPALS on kernels): score vectors T and U (n×A) from centred kernels Kx, Ky. */
void
KernelPLS(Eigen::MatrixXd Kx, Eigen::MatrixXd Ky, Eigen::Index A, Eigen::MatrixXd & T, Eigen::MatrixXd & U)
{
  const Eigen::Index n = Kx.rows();
  T.setZero(n, A);
  U.setZero(n, A);
  for (Eigen::Index a = 0; a < A; ++a)
  {
    Eigen::Index start = 0;
    Ky.diagonal().maxCoeff(&start);
    Eigen::VectorXd u = Ky.col(start);
    if (u.norm() == 0.0)
    {
      u = Kx.col(0);
    }
    u.normalize();
    Eigen::VectorXd t = Eigen::VectorXd::Zero(n);
    for (int it = 0; it < 500; ++it)
    {
      Eigen::VectorXd tn = Kx * u;
      const double    norm = tn.norm();
      if (norm == 0.0)
      {
        break;
      }
      tn /= norm;
      u = Ky * tn;
      const double un = u.norm();
      if (un > 0.0)
      {
        u /= un;
      }
      const double change = (tn - t).norm();
      t = tn;
      if (change < 1e-12)
      {
        break;
      }
    }
    T.col(a) = t;
    U.col(a) = u;
    const Eigen::MatrixXd D = Eigen::MatrixXd::Identity(n, n) - t * t.transpose();
    Kx = D * Kx * D;
    Ky = D * Ky * D;
  }
}

/** Map from the (centred) model coordinates of a test skull, already multiplied by the skull Gram Cg, to the
 * predicted model coordinates: z = Ytr·Ta (UaᵀK Ta)⁻¹ Uaᵀ Ytrᵀ (Cg y). */
Eigen::MatrixXd
PLSMap(const Eigen::MatrixXd & Ytr, const Eigen::MatrixXd & K, const Eigen::MatrixXd & T, const Eigen::MatrixXd & U,
       Eigen::Index a)
{
  // Rosipal & Trejo (2001): Ŷ = K_t·U(TᵀKU)⁻¹Tᵀ·Y, written for column vectors.
  const Eigen::MatrixXd Ta = T.leftCols(a), Ua = U.leftCols(a);
  const Eigen::MatrixXd S = Ua.transpose() * K * Ta;
  return Ytr * Ta * S.completeOrthogonalDecomposition().solve(Ua.transpose() * Ytr.transpose());
}
} // namespace

FaceFromSkullReconstructor::FaceFromSkullReconstructor()
{
  this->SetNumberOfRequiredInputs(1);
  this->SetNumberOfRequiredOutputs(1);
  this->SetNthOutput(0, this->MakeOutput(0));
}

void
FaceFromSkullReconstructor::SetModel(const ShapeModel * model)
{
  this->SetNthInput(0, const_cast<ShapeModel *>(model));
}

const ShapeModel *
FaceFromSkullReconstructor::GetModel() const
{
  return dynamic_cast<const ShapeModel *>(this->GetPrimaryInput());
}

void
FaceFromSkullReconstructor::SetSegmentInput(const std::string & segment, const TriangleMesh * mesh)
{
  this->SetInput("segment:" + segment, const_cast<TriangleMesh *>(mesh));
}

const TriangleMesh *
FaceFromSkullReconstructor::GetSegmentInput(const std::string & segment) const
{
  return dynamic_cast<const TriangleMesh *>(this->itk::ProcessObject::GetInput("segment:" + segment));
}

TriangleMesh *
FaceFromSkullReconstructor::GetOutput()
{
  return dynamic_cast<TriangleMesh *>(this->GetPrimaryOutput());
}

itk::DataObject::Pointer
FaceFromSkullReconstructor::MakeOutput(DataObjectPointerArraySizeType)
{
  return TriangleMesh::New().GetPointer();
}

void
FaceFromSkullReconstructor::SetKnownSegments(const std::vector<std::string> & segments)
{
  if (segments != m_KnownSegments)
  {
    m_KnownSegments = segments;
    this->Modified();
  }
}

void
FaceFromSkullReconstructor::SetTargetSegment(const std::string & segment)
{
  if (segment != m_TargetSegment)
  {
    m_TargetSegment = segment;
    this->Modified();
  }
}

void
FaceFromSkullReconstructor::SetSkullWarp(bool enabled)
{
  SkullWarpSettings settings = m_SkullWarp;
  settings.Enabled = enabled;
  this->SetSkullWarp(settings);
}

void
FaceFromSkullReconstructor::SetCalibration(const std::optional<FacePredictionCalibration> & calibration)
{
  this->SetCalibrations(calibration ? std::vector<FacePredictionCalibration>{ *calibration }
                                    : std::vector<FacePredictionCalibration>());
}

void
FaceFromSkullReconstructor::SetCalibrations(const std::vector<FacePredictionCalibration> & calibrations)
{
  m_Calibrations = calibrations;
  this->Modified();
}

void
FaceFromSkullReconstructor::SetCovariateModel(const std::optional<FaceCovariateModel> & covariateModel)
{
  m_CovariateModel = covariateModel;
  m_ConditionalModelKey.clear(); // the conditional model is rebuilt
  this->Modified();
}

void
FaceFromSkullReconstructor::SetCovariates(const FaceCovariateValues & covariates)
{
  for (unsigned c = 0; c < NumberOfFaceCovariates; ++c)
  {
    const double v = covariates.Values[c];
    if (!(std::isnan(v) && std::isnan(m_Covariates.Values[c])) && v != m_Covariates.Values[c])
    {
      m_Covariates = covariates;
      this->Modified();
      return;
    }
  }
}

const FaceFromSkullReconstructor::VectorType &
FaceFromSkullReconstructor::GetPredictionMean() const
{
  if (this->GetModel() == nullptr)
  {
    cfThrowMacro("face reconstruction: no model");
  }
  return m_ConditionalModes ? m_ConditionalMean : this->GetModel()->GetMean();
}

FaceFromSkullReconstructor::IndexType
FaceFromSkullReconstructor::RequestedNumberOfModes() const
{
  const IndexType m = this->GetModel()->GetNumberOfModes();
  return (m_NumberOfModes == 0 || m_NumberOfModes > m) ? m : m_NumberOfModes;
}

FaceFromSkullReconstructor::IndexType
FaceFromSkullReconstructor::PriorNumberOfModes() const
{
  return m_ConditionalModes ? m_ConditionalModes->Variance.size() : this->RequestedNumberOfModes();
}

Eigen::VectorXd
FaceFromSkullReconstructor::PriorVariance() const
{
  return m_ConditionalModes ? m_ConditionalModes->Variance
                            : Eigen::VectorXd(this->GetModel()->GetVariance().head(this->RequestedNumberOfModes()));
}

Eigen::MatrixXd
FaceFromSkullReconstructor::PriorTrainingCoordinates() const
{
  return m_ConditionalModes ? m_ConditionalModes->TrainingCoordinates : this->GetModel()->GetTrainingCoordinates();
}

FaceFromSkullReconstructor::IndexType
FaceFromSkullReconstructor::PriorBasisColumns() const
{
  return m_ConditionalModes ? m_ConditionalModes->Rotation.rows() : this->RequestedNumberOfModes();
}

Eigen::MatrixXd
FaceFromSkullReconstructor::ToModelBasis(const Eigen::MatrixXd & coefficients) const
{
  if (!m_ConditionalModes)
  {
    return coefficients;
  }
  return m_ConditionalModes->Rotation.leftCols(coefficients.rows()) * coefficients;
}

void
FaceFromSkullReconstructor::UpdatePrior()
{
  const ShapeModel * model = this->GetModel();
  if (m_Covariates.Empty() || model == nullptr || model->GetRepresenter() == nullptr)
  {
    m_CovariateWarnings.clear();
    m_ConditionalModes.reset();
    m_ConditionalModelKey.clear();
    return;
  }
  if (!m_CovariateModel)
  {
    FaceCovariateModel().RequireCovariates(m_Covariates); // throws: the model has no covariates
  }
  // The conditional modes depend on which covariates are known, not on their values: for new values of the same
  // ones only the mean moves, and Prepare's factorisations are kept (a calibration predicts every subject so).
  const IndexType     k = this->RequestedNumberOfModes();
  std::vector<double> key;
  for (const double v : m_Covariates.Values)
  {
    key.push_back(std::isfinite(v) ? 1.0 : 0.0);
  }
  key.push_back(static_cast<double>(k));
  const bool sameModes = m_ConditionalModes && m_ConditionalModelBase == model &&
                         m_ConditionalModelKeyTime == model->GetMTime() && key == m_ConditionalModelKey;
  if (!sameModes)
  {
    m_CovariateModel->Validate(*model);
    m_ConditionalModes = m_CovariateModel->ConditionModes(*model, m_Covariates, k);
    m_ConditionalMean = m_CovariateModel->ConditionalMean(*model, m_Covariates, k);
    m_ConditionalModelBase = model;
    m_ConditionalModelKeyTime = model->GetMTime();
    m_ConditionalModelKey = key;
    m_ConditionalModelValues = m_Covariates;
    ++m_ConditionalModesVersion;
  }
  else if (m_ConditionalModelValues.Values != m_Covariates.Values)
  {
    m_ConditionalMean = m_CovariateModel->ConditionalMean(*model, m_Covariates, k);
    m_ConditionalModelValues = m_Covariates;
  }
  m_CovariateWarnings = m_CovariateModel->RangeWarnings(m_Covariates);
}

void
FaceFromSkullReconstructor::GenerateData()
{
  if (this->GetModel() == nullptr || this->GetModel()->GetRepresenter() == nullptr)
  {
    cfThrowMacro("face reconstruction: no model");
  }
  this->UpdatePrior();
  const ShapeRepresenter * rep = this->GetModel()->GetRepresenter();
  rep->RequireTriangleCells("face reconstruction: the model");
  const VectorType & mean = this->GetPredictionMean();
  const unsigned     target = rep->RequireSegment(m_TargetSegment);
  VectorType         x = VectorType::Zero(rep->GetDimension());
  ValidityType       valid = ValidityType::Constant(rep->GetNumberOfPoints(), false);
  unsigned           given = 0;
  for (unsigned s = 0; s < rep->GetNumberOfSegments(); ++s)
  {
    if (s == target)
    {
      continue;
    }
    const TriangleMesh * mesh = this->GetSegmentInput(rep->GetSegmentName(s));
    if (mesh != nullptr)
    {
      rep->SegmentToVector(s, mesh, rep->GetSegmentName(s) + " input", x, valid);
      ++given;
    }
  }
  if (given == 0)
  {
    cfThrowMacro("face reconstruction: no skull segment given (SetSegmentInput with one of the model's segments)");
  }
  this->UpdateProgress(0.1f);
  // Into the model's frame: the similarity taking the skull's valid points onto the model mean's.
  Eigen::Matrix4d toModel = Eigen::Matrix4d::Identity();
  if (m_AlignToModel)
  {
    const Eigen::Index                       np = valid.count();
    Eigen::Matrix<double, 3, Eigen::Dynamic> src(3, np), dst(3, np);
    for (Eigen::Index i = 0, c = 0; i < valid.size(); ++i)
    {
      if (valid[i])
      {
        src.col(c) = x.segment<3>(3 * i);
        dst.col(c) = mean.segment<3>(3 * i);
        ++c;
      }
    }
    if (np < 3)
    {
      cfThrowMacro("face reconstruction: only " << np << " valid skull point(s); at least 3 are needed");
    }
    toModel = Eigen::umeyama(src, dst, m_AlignmentScaling);
    for (Eigen::Index i = 0; i < valid.size(); ++i)
    {
      if (valid[i])
      {
        x.segment<3>(3 * i) = toModel.topLeftCorner<3, 3>() * x.segment<3>(3 * i) + toModel.topRightCorner<3, 1>();
      }
    }
  }
  Prediction p = this->Predict(x, valid);
  this->UpdateProgress(0.9f);
  if (m_AlignToModel)
  {
    // Back to the subject's frame; lengths (the predicted σ) scale with it.
    const Eigen::Matrix4d back = toModel.inverse();
    for (Eigen::Index i = 0; i < p.Shape.size() / 3; ++i)
    {
      p.Shape.segment<3>(3 * i) = back.topLeftCorner<3, 3>() * p.Shape.segment<3>(3 * i) + back.topRightCorner<3, 1>();
    }
    const double scale = std::cbrt(back.topLeftCorner<3, 3>().determinant());
    p.PredictedStd *= scale;
    p.PredictedStd3D *= scale;
    m_MeanPredictedStd *= scale;
  }
  auto face = rep->VectorToMesh(p.Shape, target);
  if (p.PredictedStd.size() == face->GetNumberOfPoints())
  {
    face->SetPointData(PredictedStdArrayName, p.PredictedStd);
    face->SetPointData(PredictedStd3DArrayName, p.PredictedStd3D);
  }
  m_Samples.clear();
  if (m_NumberOfSamples > 0)
  {
    // Drawn in the model's frame (p was mapped back above: the draws are offsets, mapped by the linear part).
    const Eigen::Matrix3d   back = toModel.inverse().topLeftCorner<3, 3>();
    const IndexType         t0 = rep->GetSegmentPointOffset(target);
    const auto              normals = ComputeVertexNormals(*face);
    const Eigen::Index      nt = face->GetNumberOfPoints();
    const VectorType        predicted = p.Shape.segment(3 * t0, 3 * nt);
    const Eigen::MatrixXd & offsets = this->DrawPosteriorOffsets(m_NumberOfSamples, m_SampleSeed);
    const Eigen::Index      n = offsets.cols();
    // Allocated here, first written in the parallel loop: the pages are first touched there, on every thread.
    std::vector<TriangleMesh::PointArrayType> points;
    points.reserve(static_cast<size_t>(n));
    for (Eigen::Index s = 0; s < n; ++s)
    {
      points.emplace_back(nt, 3);
    }
    VectorType spread = VectorType::Zero(nt);
    // Per vertex: each sample's offset mapped back to the subject's frame and added to the prediction, and its
    // component along the normal summed over the samples in order (so the spread does not depend on the threads).
    ParallelFor(
      nt,
      [&](Eigen::Index v) {
        double sum = 0.0, sumSquares = 0.0;
        for (Eigen::Index s = 0; s < n; ++s)
        {
          const Eigen::Vector3d d = back * offsets.col(s).segment<3>(3 * v);
          points[static_cast<size_t>(s)].row(v) = (predicted.segment<3>(3 * v) + d).transpose();
          const double along = normals.row(v).dot(d);
          sum += along;
          sumSquares += along * along;
        }
        if (n > 1)
        {
          const double dn = static_cast<double>(n);
          spread[v] = std::sqrt(std::max(0.0, (sumSquares - sum * sum / dn) / (dn - 1.0)));
        }
      },
      256);
    for (auto & p : points)
    {
      auto mesh = TriangleMesh::New(); // the face's vertices and triangles; its uncertainty arrays are the output's
      mesh->SetPoints(std::move(p));
      mesh->ShareTriangles(face);
      m_Samples.push_back(mesh);
    }
    face->SetPointData(SampleStdArrayName, spread);
  }
  this->GetOutput()->Graft(face);
  this->UpdateProgress(1.0f);
}

void
FaceFromSkullReconstructor::Prepare(const ValidityType & observed)
{
  const ShapeModel * model = this->GetModel();
  std::ostringstream key;
  // What the σ²-independent part depends on; σ², its selection and the uncertainty calibration are chosen after
  // it (SelectNoiseVariance) and the uncertainty factor only when asked (UpdateStdFactor), so that a sweep over σ²
  // (FacePredictionCalibrator) costs one pass over the skull rows per prediction.
  key << m_Method << ' ' << m_NumberOfModes << ' ' << m_NumberOfPLSComponents << ' ' << m_TargetSegment << ' '
      << m_SkullWarp.Enabled << ' ' << m_SkullWarp.ControlPoints << ' ' << m_SkullWarp.Smoothing;
  for (const auto & s : m_KnownSegments)
  {
    key << ' ' << s;
  }
  std::vector<double> parameters;
  for (const char c : key.str())
  {
    parameters.push_back(c);
  }
  // The same model and the same conditional modes (a conditional mean that moved changes nothing here).
  const unsigned long conditionalModes = m_ConditionalModes ? m_ConditionalModesVersion : 0;
  const bool          sameModel = m_Cache.Model == model && m_Cache.ModelTime == model->GetMTime() &&
                         m_Cache.ConditionalModesVersion == conditionalModes;
  if (m_Cache.Valid && sameModel && parameters == m_LastParameters && m_Cache.Observed.size() == observed.size() &&
      (m_Cache.Observed == observed).all())
  {
    this->SelectNoiseVariance();
    return;
  }
  m_LastParameters = parameters;
  m_Cache = Cache();
  m_Cache.Model = model;
  m_Cache.ModelTime = model->GetMTime();
  m_Cache.ConditionalModesVersion = conditionalModes;
  m_Cache.Observed = observed;

  const ShapeRepresenter * rep = model->GetRepresenter();
  if (model->GetNumberOfModes() == 0 || this->PriorNumberOfModes() == 0)
  {
    cfThrowMacro("face reconstruction: the model has no modes" << (m_ConditionalModes ? " given the covariates" : ""));
  }
  m_Cache.K = this->PriorNumberOfModes();
  const unsigned  target = rep->RequireSegment(m_TargetSegment);
  const IndexType t0 = rep->GetSegmentPointOffset(target), nt = rep->GetSegmentNumberOfPoints(target);
  for (IndexType i = 0; i < observed.size(); ++i)
  {
    if (observed[i])
    {
      for (int c = 0; c < 3; ++c)
      {
        m_Cache.ObservedRows.push_back(3 * i + c);
      }
    }
  }
  for (IndexType r = 3 * t0; r < 3 * (t0 + nt); ++r)
  {
    m_Cache.TargetRows.push_back(r);
  }
  if (m_ConditionalModes)
  {
    const Eigen::MatrixXd & R = m_ConditionalModes->Rotation;
    m_Cache.Cg = R.transpose() * GramOfRows(model->GetBasis().leftCols(R.rows()), m_Cache.ObservedRows) * R;
  }
  else
  {
    m_Cache.Cg = GramOfRows(model->GetBasis(), m_Cache.ObservedRows);
  }

  const IndexType       k = m_Cache.K;
  const Eigen::VectorXd d = this->PriorVariance().head(k).cwiseSqrt();
  const Eigen::MatrixXd P = d.asDiagonal() * m_Cache.Cg.topLeftCorner(k, k) * d.asDiagonal();
  SortedEigen(P, m_Cache.Lambda, m_Cache.E);

  if (m_Method == MethodType::PartialLeastSquares)
  {
    this->PreparePLS();
  }
  else if (m_SkullWarp.Enabled && m_Method == MethodType::Posterior)
  {
    this->PrepareSkullWarp();
  }
  m_Cache.Valid = true;
  this->SelectNoiseVariance();
}

void
FaceFromSkullReconstructor::SelectNoiseVariance()
{
  const ShapeModel * model = this->GetModel();
  m_UsedModelCalibration = false;
  if (m_Method == MethodType::PartialLeastSquares)
  {
    return;
  }
  m_LeaveOneOutRMS = 0.0;
  m_UncertaintyScale = 1.0;
  if (m_Method == MethodType::LeastSquares)
  {
    m_SelectedNoiseVariance = 0.0;
    return;
  }
  if (m_NoiseVarianceSelection == NoiseVarianceSelectionType::Fixed)
  {
    if (!(m_NoiseVariance >= 0.0) || !std::isfinite(m_NoiseVariance))
    {
      cfThrowMacro("face reconstruction: noise variance " << m_NoiseVariance << " must be finite and ≥ 0");
    }
    m_SelectedNoiseVariance = m_NoiseVariance;
    return;
  }
  if (m_NoiseVarianceSelection == NoiseVarianceSelectionType::Automatic)
  {
    if (!m_Calibrations.empty())
    {
      // The calibration is the model's (its modes), made with the covariates this prediction is given.
      const std::vector<std::string> known =
        model->GetRepresenter()->GetKnownSegmentNames(m_KnownSegments, m_TargetSegment);
      const std::vector<std::string> covariates = m_Covariates.KnownNames();
      for (const auto & c : m_Calibrations)
      {
        if (c.IsFor(m_TargetSegment, known, this->RequestedNumberOfModes(), m_SkullWarp, covariates))
        {
          c.Validate(*model);
          m_SelectedNoiseVariance = c.NoiseVariance;
          m_UncertaintyScale = c.UncertaintyScale;
          m_LeaveOneOutRMS = c.MeanError;
          m_UsedModelCalibration = true;
          return;
        }
      }
      if (!m_Cache.WarnedAboutCalibration)
      {
        const FacePredictionCalibration & c = m_Calibrations.front();
        itkWarningMacro(<< "the model's prediction calibration is for " << c.TargetSegment << " from "
                        << c.KnownSegments.size() << " segment(s) with " << c.NumberOfModes << " modes, skull warp "
                        << (c.SkullWarp.Enabled && c.SkullWarp.ControlPoints > 0 ? "on" : "off")
                        << (m_Calibrations.size() > 1 ? " and the covariate sets it was built with" : "")
                        << ", not this prediction: σ² from the in-sample leave-one-out");
        m_Cache.WarnedAboutCalibration = true;
      }
    }
    else if (!m_Cache.WarnedAboutCalibration)
    {
      itkWarningMacro(<< "the model has no prediction calibration (BuildCraniofacialModel --calibrationFolds): σ² "
                         "from the in-sample leave-one-out, which under-regularises and under-states the "
                         "uncertainty");
      m_Cache.WarnedAboutCalibration = true;
    }
  }
  if (model->GetScores().cols() < 4)
  {
    m_SelectedNoiseVariance = model->GetNoiseVariance();
    return;
  }
  if (!m_Cache.LeaveOneOutDone)
  {
    this->SelectNoiseVarianceByLeaveOneOut();
    m_Cache.LeaveOneOutNoiseVariance = m_SelectedNoiseVariance;
    m_Cache.LeaveOneOutScale = m_UncertaintyScale;
    m_Cache.LeaveOneOutError = m_LeaveOneOutRMS;
    m_Cache.LeaveOneOutDone = true;
  }
  m_SelectedNoiseVariance = m_Cache.LeaveOneOutNoiseVariance;
  m_UncertaintyScale = m_Cache.LeaveOneOutScale;
  m_LeaveOneOutRMS = m_Cache.LeaveOneOutError;
}

const Eigen::MatrixXd &
FaceFromSkullReconstructor::FaceGram()
{
  // Only the σ² selection by leave-one-out and PLS need it: a prediction with a given σ² does not pay for it.
  if (m_Cache.Cf.size() == 0)
  {
    const ShapeModel *       model = this->GetModel();
    const ShapeRepresenter * rep = model->GetRepresenter();
    const unsigned           target = rep->RequireSegment(m_TargetSegment);
    const IndexType          t0 = rep->GetSegmentPointOffset(target), nt = rep->GetSegmentNumberOfPoints(target);
    const auto               Uf = model->GetBasis().middleRows(3 * t0, 3 * nt);
    if (m_ConditionalModes)
    {
      const Eigen::MatrixXd & R = m_ConditionalModes->Rotation;
      m_Cache.Cf = R.transpose() * ComputeGram(Uf.leftCols(R.rows())) * R;
    }
    else
    {
      m_Cache.Cf = ComputeGram(Uf);
    }
  }
  return m_Cache.Cf;
}

void
FaceFromSkullReconstructor::UpdateStdFactor()
{
  // Σα = c·σ²·E(Λ+σ²)⁻¹Eᵀ = L·Lᵀ; the face factor B_f·L gives every vertex's covariance.
  const double s2 = m_SelectedNoiseVariance;
  const double c = m_CalibrateUncertainty ? m_UncertaintyScale : 1.0;
  if (m_Cache.StdFactor.size() > 0 && m_Cache.StdFactorNoiseVariance == s2 && m_Cache.StdFactorScale == c)
  {
    return;
  }
  const ShapeModel *       model = this->GetModel();
  const ShapeRepresenter * rep = model->GetRepresenter();
  const unsigned           target = rep->RequireSegment(m_TargetSegment);
  const IndexType          t0 = rep->GetSegmentPointOffset(target), nt = rep->GetSegmentNumberOfPoints(target);
  const IndexType          k = m_Cache.K;
  const IndexType          kb = this->PriorBasisColumns();
  const Eigen::VectorXd    d = this->PriorVariance().head(k).cwiseSqrt();
  const Eigen::VectorXd    inv = InverseShifted(m_Cache.Lambda, s2);
  const Eigen::VectorXd    l = (c * s2 * inv).cwiseMax(0.0).cwiseSqrt();
  // On the model's basis columns: a conditional prior's rotation is folded into this k-column factor.
  const Eigen::MatrixXd DL = this->ToModelBasis(d.asDiagonal() * m_Cache.E * l.asDiagonal());
  const auto            Uf = model->GetBasis().middleRows(3 * t0, 3 * nt).leftCols(kb);
  const bool            warp = m_Cache.WarpSystem.rows() > 0;
  if (warp && m_Cache.WarpedFaceBasis.size() == 0 && m_Cache.StdFactor.size() > 0)
  {
    // A second σ² or scale (a calibration's sweep): keep U_f − W·S⁻¹·U_c, the face's response to the coefficients
    // once the spline has taken the skull's residual, so that each further factor is one product.
    m_Cache.WarpedFaceBasis = Uf;
    this->SubtractSplineResponse(m_Cache.WarpedFaceBasis, model->GetBasis().leftCols(kb));
  }
  if (m_Cache.WarpedFaceBasis.size() > 0)
  {
    m_Cache.StdFactor = MultiplyByRowBlocks(m_Cache.WarpedFaceBasis, DL);
  }
  else
  {
    // The first factor directly, (U_f − W·S⁻¹·U_c)·DL = U_f·DL − W·S⁻¹·(U_c·DL): no face-sized basis is kept.
    m_Cache.StdFactor = MultiplyByRowBlocks(Uf, DL);
    if (warp)
    {
      this->SubtractSplineResponse(m_Cache.StdFactor, model->GetBasis().leftCols(kb), DL);
    }
  }
  m_Cache.StdFactorNoiseVariance = s2;
  m_Cache.StdFactorScale = c;
}

void
FaceFromSkullReconstructor::SubtractSplineResponse(Eigen::MatrixXd & B, const Eigen::Ref<const Eigen::MatrixXd> & U,
                                                   const Eigen::MatrixXd & right) const
{
  // For each coordinate c: the rows of U·right at the control points (the affine rows zero), through the spline's
  // system to the face's vertices, subtracted from B's rows 3v + c; by blocks of vertices, without a face-sized
  // temporary.
  const Eigen::Index nc = static_cast<Eigen::Index>(m_Cache.WarpControlPoints.size());
  const Eigen::Index nt = m_Cache.WarpEvaluation.rows();
  for (int c = 0; c < 3; ++c)
  {
    Eigen::MatrixXd Uc = Eigen::MatrixXd::Zero(nc + 4, U.cols());
    for (Eigen::Index j = 0; j < nc; ++j)
    {
      Uc.row(j) = U.row(3 * m_Cache.WarpControlPoints[static_cast<size_t>(j)] + c);
    }
    const Eigen::MatrixXd T = m_Cache.WarpSystem.solve(right.size() > 0 ? Eigen::MatrixXd(Uc * right) : Uc);
    ParallelForChunks(nt, 1024, 0, [&](Eigen::Index v0, Eigen::Index v1) {
      const Eigen::MatrixXd response = m_Cache.WarpEvaluation.middleRows(v0, v1 - v0) * T;
      for (Eigen::Index v = v0; v < v1; ++v)
      {
        B.row(3 * v + c) -= response.row(v - v0);
      }
    });
  }
}

void
FaceFromSkullReconstructor::SelectNoiseVarianceByLeaveOneOut()
{
  const ShapeModel *      model = this->GetModel();
  const Eigen::MatrixXd   Y = this->PriorTrainingCoordinates(); // m×n
  const Eigen::Index      m = Y.rows(), n = Y.cols();
  const Eigen::Index      k = m_Cache.K;
  const Eigen::MatrixXd & Cg = m_Cache.Cg;
  const Eigen::MatrixXd & Cf = this->FaceGram();
  const double            tau2 = model->GetNoiseVariance();

  // σ² candidates relative to the skull rows' mean variance per coordinate; 0 is least squares.
  const double vg =
    std::max(m_Cache.Lambda.sum() / static_cast<double>(std::max<size_t>(1, m_Cache.ObservedRows.size())),
             std::numeric_limits<double>::min());
  std::vector<double> grid{ 0.0 };
  for (int e = -60; e <= 20; e += 2)
  {
    grid.push_back(vg * std::pow(10.0, e / 10.0));
  }
  const size_t nGrid = grid.size();

  // At most 200 folds, evenly spread, so that very large cohorts stay fast.
  const Eigen::Index        step = (n + 199) / 200;
  std::vector<Eigen::Index> folds;
  for (Eigen::Index i = 0; i < n; i += step)
  {
    folds.push_back(i);
  }
  std::vector<std::vector<double>> sse(folds.size(), std::vector<double>(nGrid, 0.0));
  std::vector<std::vector<double>> pred(folds.size(), std::vector<double>(nGrid, 0.0));
  // One task per fold, each writing its own row: the result does not depend on the thread count.
  auto threader = itk::MultiThreaderBase::New();
  threader->ParallelizeArray(
    0,
    static_cast<itk::SizeValueType>(folds.size()),
    [&](itk::SizeValueType f) {
      const Eigen::Index i = folds[static_cast<size_t>(f)];
      Eigen::MatrixXd    Yi(m, n - 1);
      Yi << Y.leftCols(i), Y.rightCols(n - 1 - i);
      const Eigen::VectorXd c = Yi.rowwise().mean();
      Yi.colwise() -= c;
      Eigen::VectorXd s2;
      Eigen::MatrixXd Ub;
      SortedEigen(Yi * Yi.transpose() / static_cast<double>(n - 2), s2, Ub);
      Eigen::Index kf = 0;
      while (kf < std::min<Eigen::Index>(k, n - 2) && s2[kf] > 1e-12 * s2[0])
      {
        ++kf;
      }
      const Eigen::MatrixXd Bf = Ub.leftCols(kf) * s2.head(kf).cwiseSqrt().asDiagonal();
      const Eigen::MatrixXd CgB = Cg * Bf;
      Eigen::VectorXd       lam;
      Eigen::MatrixXd       E;
      SortedEigen(Bf.transpose() * CgB, lam, E);
      const Eigen::VectorXd r = Y.col(i) - c;
      const Eigen::VectorXd h = E.transpose() * (CgB.transpose() * r);
      const Eigen::MatrixXd BE = Bf * E;
      const Eigen::VectorXd hd = (BE.transpose() * Cf * BE).diagonal();
      for (size_t g = 0; g < nGrid; ++g)
      {
        const Eigen::VectorXd inv = InverseShifted(lam, grid[g]);
        const Eigen::VectorXd e = BE * inv.cwiseProduct(h) - r;
        // The coordinates hold the skull's projection only: its noise outside the span (τ² per coordinate)
        // enters the coefficients too, adding τ²·Σ_j hd_j λ_j inv_j² to the expected face error.
        const double noiseTerm = tau2 * (hd.array() * lam.array() * inv.array().square()).sum();
        sse[static_cast<size_t>(f)][g] = e.dot(Cf * e) + noiseTerm;
        pred[static_cast<size_t>(f)][g] = grid[g] * inv.dot(hd);
      }
    },
    nullptr);
  size_t              best = 0;
  double              bestSSE = std::numeric_limits<double>::infinity();
  std::vector<double> total(nGrid, 0.0), totalPred(nGrid, 0.0);
  for (size_t g = 0; g < nGrid; ++g)
  {
    for (size_t f = 0; f < folds.size(); ++f)
    {
      total[g] += sse[f][g];
      totalPred[g] += pred[f][g];
    }
    // Strictly smaller: ties keep the smaller σ² (closest to least squares).
    if (total[g] < bestSSE * (1.0 - 1e-12))
    {
      bestSSE = total[g];
      best = g;
    }
  }
  m_SelectedNoiseVariance = grid[best];
  const double nf = static_cast<double>(m_Cache.TargetRows.size()) / 3.0;
  m_LeaveOneOutRMS = std::sqrt(bestSSE / (static_cast<double>(folds.size()) * nf));
  m_UncertaintyScale = totalPred[best] > 0.0 ? total[best] / totalPred[best] : 1.0;
}

void
FaceFromSkullReconstructor::PreparePLS()
{
  const Eigen::MatrixXd Y0 = this->PriorTrainingCoordinates();
  const Eigen::Index    n = Y0.cols();
  if (n < 4)
  {
    cfThrowMacro("face reconstruction: PLS needs the model's training scores of at least 4 subjects (found " << n
                                                                                                             << ")");
  }
  const Eigen::MatrixXd & Cg = m_Cache.Cg;
  const Eigen::MatrixXd & Cf = this->FaceGram();
  auto                    fit =
    [&](const Eigen::MatrixXd & Ytr, Eigen::Index A, Eigen::MatrixXd & K, Eigen::MatrixXd & T, Eigen::MatrixXd & U) {
      K = Ytr.transpose() * Cg * Ytr;
      KernelPLS(K, Ytr.transpose() * Cf * Ytr, A, T, U);
    };
  Eigen::Index A = m_NumberOfPLSComponents;
  m_LeaveOneOutRMS = 0.0;
  if (A == 0)
  {
    // 10-fold cross-validation (contiguous folds: deterministic).
    const Eigen::Index  folds = std::min<Eigen::Index>(10, n);
    const Eigen::Index  Amax = std::max<Eigen::Index>(1, std::min<Eigen::Index>(20, n - 1 - (n + folds - 1) / folds));
    std::vector<double> sse(static_cast<size_t>(Amax), 0.0);
    for (Eigen::Index f = 0; f < folds; ++f)
    {
      std::vector<Eigen::Index> train, test;
      for (Eigen::Index i = 0; i < n; ++i)
      {
        (i * folds / n == f ? test : train).push_back(i);
      }
      Eigen::MatrixXd Ytr(Y0.rows(), static_cast<Eigen::Index>(train.size()));
      for (size_t j = 0; j < train.size(); ++j)
      {
        Ytr.col(static_cast<Eigen::Index>(j)) = Y0.col(train[j]);
      }
      const Eigen::VectorXd c = Ytr.rowwise().mean();
      Ytr.colwise() -= c;
      Eigen::MatrixXd K, T, U;
      fit(Ytr, Amax, K, T, U);
      for (Eigen::Index a = 1; a <= Amax; ++a)
      {
        const Eigen::MatrixXd map = PLSMap(Ytr, K, T, U, a);
        for (const Eigen::Index i : test)
        {
          const Eigen::VectorXd r = Y0.col(i) - c;
          const Eigen::VectorXd e = map * (Cg * r) - r;
          sse[static_cast<size_t>(a - 1)] += e.dot(Cf * e);
        }
      }
    }
    A = 1;
    for (Eigen::Index a = 2; a <= Amax; ++a)
    {
      if (sse[static_cast<size_t>(a - 1)] < sse[static_cast<size_t>(A - 1)])
      {
        A = a;
      }
    }
    const double nf = static_cast<double>(m_Cache.TargetRows.size()) / 3.0;
    m_LeaveOneOutRMS = std::sqrt(sse[static_cast<size_t>(A - 1)] / (static_cast<double>(n) * nf));
  }
  A = std::min<Eigen::Index>(A, n - 1);
  Eigen::MatrixXd Y = Y0;
  Y.colwise() -= Y0.rowwise().mean();
  Eigen::MatrixXd K, T, U;
  fit(Y, A, K, T, U);
  m_Cache.PLSMap = PLSMap(Y, K, T, U, A);
  m_SelectedNumberOfPLSComponents = static_cast<unsigned>(A);
}

void
FaceFromSkullReconstructor::PrepareSkullWarp()
{
  // Control points: farthest-point samples of the observed skull points on the model mean (deterministic: from the
  // first observed point). The spline (3-D kernel |r| plus the affine part) interpolates a displacement given at
  // them; ITK's ThinPlateSplineKernelTransform computes one warp, the prediction needs the linear operator (applied
  // to every skull and entering the uncertainty), hence the system is assembled here.
  // The spline's geometry is the model's mean (without covariates): a conditional model's mean moves with the
  // covariates' values, the warp operator stays that of the population's mean shape.
  const ShapeModel *       model = this->GetModel();
  const ShapeRepresenter * rep = model->GetRepresenter();
  const VectorType &       mu = model->GetMean();
  std::vector<IndexType>   observed;
  for (IndexType i = 0; i < m_Cache.Observed.size(); ++i)
  {
    if (m_Cache.Observed[i])
    {
      observed.push_back(i);
    }
  }
  auto & ctrl = m_Cache.WarpControlPoints;
  ctrl = FarthestPointSamples(Eigen::Map<const TriangleMesh::PointArrayType>(mu.data(), mu.size() / 3, 3),
                              observed,
                              std::max(10u, m_SkullWarp.ControlPoints));
  const size_t       nc = ctrl.size();
  const Eigen::Index n = static_cast<Eigen::Index>(nc);
  // The affine part in coordinates about the control points' centroid, for the conditioning of the system.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const IndexType id : ctrl)
  {
    centroid += mu.segment<3>(3 * id) / static_cast<double>(n);
  }
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n + 4, n + 4);
  for (Eigen::Index i = 0; i < n; ++i)
  {
    const Eigen::Vector3d pi = mu.segment<3>(3 * ctrl[static_cast<size_t>(i)]);
    for (Eigen::Index j = 0; j < i; ++j)
    {
      L(i, j) = L(j, i) = (pi - mu.segment<3>(3 * ctrl[static_cast<size_t>(j)])).norm();
    }
    L(i, i) = -m_SkullWarp.Smoothing; // the kernel |r| is conditionally negative definite: smoothing subtracts
    L(i, n) = L(n, i) = 1.0;
    for (int c = 0; c < 3; ++c)
    {
      L(i, n + 1 + c) = L(n + 1 + c, i) = pi[c] - centroid[c];
    }
  }
  m_Cache.WarpSystem.compute(L);
  if (n < 10 || !(m_Cache.WarpSystem.rcond() > 1e-13))
  {
    // Fewer than 10 valid skull points, or degenerate (e.g. coplanar) ones: predict without the spline.
    itkWarningMacro(<< "skull warp: " << n << " control point(s) with condition " << m_Cache.WarpSystem.rcond()
                    << "; predicting without the warp");
    m_Cache.WarpSystem = Eigen::PartialPivLU<Eigen::MatrixXd>();
    m_Cache.WarpControlPoints.clear();
    return;
  }
  const unsigned  target = rep->RequireSegment(m_TargetSegment);
  const IndexType t0 = rep->GetSegmentPointOffset(target), nt = rep->GetSegmentNumberOfPoints(target);
  m_Cache.WarpEvaluation.resize(nt, n + 4);
  ParallelFor(
    nt,
    [&](Eigen::Index v) {
      const Eigen::Vector3d q = mu.segment<3>(3 * (t0 + v));
      for (Eigen::Index j = 0; j < n; ++j)
      {
        m_Cache.WarpEvaluation(v, j) = (q - mu.segment<3>(3 * ctrl[static_cast<size_t>(j)])).norm();
      }
      m_Cache.WarpEvaluation(v, n) = 1.0;
      m_Cache.WarpEvaluation.block<1, 3>(v, n + 1) = (q - centroid).transpose();
    },
    256);
}

FaceFromSkullReconstructor::Prediction
FaceFromSkullReconstructor::Predict(const VectorType & x, const ValidityType & valid)
{
  if (this->GetModel() == nullptr || this->GetModel()->GetRepresenter() == nullptr)
  {
    cfThrowMacro("face reconstruction: no model");
  }
  this->UpdatePrior();
  const ShapeModel *       model = this->GetModel();
  const ShapeRepresenter * rep = model->GetRepresenter();
  if (x.size() != rep->GetDimension() || valid.size() != rep->GetNumberOfPoints())
  {
    cfThrowMacro("face reconstruction: skull vector of length " << x.size() << " for a model of dimension "
                                                                << rep->GetDimension());
  }
  const unsigned                 target = rep->RequireSegment(m_TargetSegment);
  const std::vector<std::string> known = rep->GetKnownSegmentNames(m_KnownSegments, m_TargetSegment);
  for (const auto & s : known)
  {
    if (s == m_TargetSegment)
    {
      cfThrowMacro("face reconstruction: segment '" << s << "' is both known and the target");
    }
  }
  const ValidityType observed = rep->GetSegmentsMask(known) && valid;
  if (observed.count() < 3)
  {
    cfThrowMacro("face reconstruction: only " << observed.count() << " valid skull point(s); at least 3 are needed");
  }
  this->Prepare(observed);

  const IndexType         k = m_Cache.K;
  const Eigen::MatrixXd & U = model->GetBasis();
  const VectorType &      mu = this->GetPredictionMean();
  const Eigen::VectorXd   d = this->PriorVariance().head(k).cwiseSqrt();
  const auto &            rows = m_Cache.ObservedRows;
  VectorType              r(static_cast<Eigen::Index>(rows.size()));
  for (size_t i = 0; i < rows.size(); ++i)
  {
    r[static_cast<Eigen::Index>(i)] = x[rows[i]] - mu[rows[i]];
  }
  if (!r.allFinite())
  {
    cfThrowMacro("face reconstruction: the skull has a non-finite coordinate (NaN or infinity)");
  }
  // Uᵀ_g r over all modes (a conditional prior's: the rotated first ones): the only pass over the skull rows.
  Eigen::VectorXd ugr = Eigen::VectorXd::Zero(U.cols());
  for (size_t i = 0; i < rows.size(); ++i)
  {
    ugr.noalias() += U.row(rows[i]).transpose() * r[static_cast<Eigen::Index>(i)];
  }
  if (m_ConditionalModes)
  {
    const Eigen::MatrixXd & R = m_ConditionalModes->Rotation;
    ugr = R.transpose() * ugr.head(R.rows());
  }
  Prediction            p;
  Eigen::VectorXd       alphaStd; // coefficients on U·D (k)
  const Eigen::VectorXd h = m_Cache.E.transpose() * d.cwiseProduct(ugr.head(k));
  {
    // Mahalanobis distance and skull residual from the posterior (or least-squares) coefficients.
    const double          s2 = m_Method == MethodType::Posterior ? m_SelectedNoiseVariance : 0.0;
    const Eigen::VectorXd a = m_Cache.E * InverseShifted(m_Cache.Lambda, s2).cwiseProduct(h);
    alphaStd = a;
    // ‖r − Qa‖² = rᵀr − 2aᵀQᵀr + aᵀQᵀQa, with Qᵀr = D·Ugᵀr and QᵀQ = P.
    const Eigen::VectorXd Qtr = d.cwiseProduct(ugr.head(k));
    const Eigen::VectorXd Pa = m_Cache.E * m_Cache.Lambda.cwiseProduct(m_Cache.E.transpose() * a);
    const double          res2 = std::max(0.0, r.squaredNorm() - 2.0 * a.dot(Qtr) + a.dot(Pa));
    p.SkullResidualRMS = std::sqrt(res2 / (static_cast<double>(rows.size()) / 3.0));
    p.MahalanobisDistance = a.norm();
    // Far outside: the skull's residual after fitting exceeds twice its typical deviation from the mean under
    // the model, or ‖ᾱ‖² exceeds the 99.9 % quantile of χ²_k inflated as Hotelling's T² for a new subject of a
    // model estimated from n subjects (only when n − k ≥ 5: closer to n the coefficients carry no evidence).
    const double typical =
      std::sqrt(m_Cache.Lambda.sum() / (static_cast<double>(rows.size()) / 3.0) + 3.0 * model->GetNoiseVariance());
    const double n = static_cast<double>(model->GetScores().cols());
    bool         outside = p.SkullResidualRMS > 2.0 * typical;
    if (n == 0.0)
    {
      outside = outside || a.squaredNorm() > ChiSquareQuantile(static_cast<double>(k), 3.090);
    }
    else if (n - static_cast<double>(k) >= 5.0)
    {
      const double inflation = (n * n - 1.0) / (n * (n - static_cast<double>(k)));
      outside = outside || a.squaredNorm() > inflation * ChiSquareQuantile(static_cast<double>(k), 3.090);
    }
    p.OutsideModel = outside;
  }
  if (m_Method == MethodType::PartialLeastSquares)
  {
    const Eigen::MatrixXd z = this->ToModelBasis(m_Cache.PLSMap * ugr); // predicted coordinates (all modes)
    p.Shape = mu + U.leftCols(z.rows()) * z;
  }
  else
  {
    const Eigen::MatrixXd z = this->ToModelBasis(d.cwiseProduct(alphaStd));
    p.Shape = mu + U.leftCols(z.rows()) * z;
    if (m_Cache.WarpSystem.rows() > 0)
    {
      // The skull's residual at the control points, interpolated onto the face by the spline.
      const Eigen::Index nc = static_cast<Eigen::Index>(m_Cache.WarpControlPoints.size());
      Eigen::MatrixXd    rc = Eigen::MatrixXd::Zero(nc + 4, 3);
      for (Eigen::Index j = 0; j < nc; ++j)
      {
        const IndexType id = m_Cache.WarpControlPoints[static_cast<size_t>(j)];
        rc.row(j) = (x.segment<3>(3 * id) - p.Shape.segment<3>(3 * id)).transpose();
      }
      const Eigen::MatrixXd df = m_Cache.WarpEvaluation * m_Cache.WarpSystem.solve(rc);
      const IndexType       t0 = rep->GetSegmentPointOffset(target);
      for (Eigen::Index v = 0; v < df.rows(); ++v)
      {
        p.Shape.segment<3>(3 * (t0 + v)) += df.row(v).transpose();
      }
    }
  }
  if (m_Method == MethodType::Posterior && m_ComputeUncertainty)
  {
    this->UpdateStdFactor();
    const IndexType nt = rep->GetSegmentNumberOfPoints(target);
    auto            face = rep->VectorToMesh(p.Shape, target);
    const auto      normals = ComputeVertexNormals(*face);
    const double    tau2 = model->GetNoiseVariance();
    const auto &    G = m_Cache.StdFactor;
    p.PredictedStd.resize(nt);
    p.PredictedStd3D.resize(nt);
    for (IndexType v = 0; v < nt; ++v)
    {
      const Eigen::Vector3d nv = normals.row(v).transpose();
      const auto            Gv = G.middleRows(3 * v, 3);
      p.PredictedStd[v] = std::sqrt((nv.transpose() * Gv).squaredNorm() + tau2 * nv.squaredNorm());
      p.PredictedStd3D[v] = std::sqrt(Gv.squaredNorm() + 3.0 * tau2);
    }
    m_MeanPredictedStd = p.PredictedStd.mean();
  }
  else
  {
    m_MeanPredictedStd = 0.0;
  }
  m_MahalanobisDistance = p.MahalanobisDistance;
  m_SkullResidualRMS = p.SkullResidualRMS;
  m_OutsideModel = p.OutsideModel;
  if (p.OutsideModel)
  {
    itkWarningMacro(<< "the skull lies far outside the model (Mahalanobis distance " << p.MahalanobisDistance
                    << " over " << k << " modes; skull residual " << p.SkullResidualRMS << " mm RMS)");
  }
  return p;
}

std::vector<FaceFromSkullReconstructor::VectorType>
FaceFromSkullReconstructor::DrawPosteriorSamples(const Prediction & p, unsigned count, unsigned seed)
{
  const Eigen::MatrixXd    offsets = this->DrawPosteriorOffsets(count, seed);
  const ShapeRepresenter * rep = this->GetModel()->GetRepresenter();
  const unsigned           target = rep->RequireSegment(m_TargetSegment);
  const IndexType          t0 = rep->GetSegmentPointOffset(target), nt = rep->GetSegmentNumberOfPoints(target);
  if (p.Shape.size() != rep->GetDimension())
  {
    cfThrowMacro("face reconstruction: a prediction of dimension " << p.Shape.size() << " for a model of "
                                                                   << rep->GetDimension());
  }
  std::vector<VectorType> samples;
  samples.reserve(count);
  for (unsigned s = 0; s < count; ++s)
  {
    samples.emplace_back(offsets.col(s) + p.Shape.segment(3 * t0, 3 * nt));
  }
  return samples;
}

const Eigen::MatrixXd &
FaceFromSkullReconstructor::DrawPosteriorOffsets(unsigned count, unsigned seed)
{
  if (m_Method != MethodType::Posterior)
  {
    cfThrowMacro("face reconstruction: samples are drawn from the posterior (method " << m_Method << ")");
  }
  if (!m_Cache.Valid)
  {
    cfThrowMacro("face reconstruction: no prediction to draw samples from (Predict first)");
  }
  this->UpdateStdFactor();
  const auto & G = m_Cache.StdFactor; // 3·n_f × k, calibrated
  const double tau = std::sqrt(std::max(0.0, this->GetModel()->GetNoiseVariance()));
  // Each sample has its own generator, seeded by (seed, sample number): the samples can be drawn in parallel, the
  // draws do not depend on the thread count, and the first samples of a larger draw are those of a smaller one.
  Eigen::MatrixXd   Xi(G.cols(), count);
  Eigen::MatrixXd & offsets = m_SampleOffsets; // kept: a new prediction of the same size writes over it
  offsets.resize(G.rows(), count);
  ParallelFor(static_cast<Eigen::Index>(count), [&](Eigen::Index s) {
    std::seed_seq                    sequence{ seed, static_cast<unsigned>(s) };
    std::mt19937_64                  generator(sequence);
    std::normal_distribution<double> normal;
    for (Eigen::Index j = 0; j < Xi.rows(); ++j)
    {
      Xi(j, s) = normal(generator);
    }
    for (Eigen::Index r = 0; r < offsets.rows(); ++r)
    {
      offsets(r, s) = tau * normal(generator);
    }
  });
  MultiplyAddByRowBlocks(offsets, G, Xi);
  return offsets;
}

void
FaceFromSkullReconstructor::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Method: " << m_Method << '\n';
  os << indent << "TargetSegment: " << m_TargetSegment << '\n';
  os << indent << "KnownSegments:";
  for (const auto & s : m_KnownSegments)
  {
    os << ' ' << s;
  }
  os << (m_KnownSegments.empty() ? " (all but the target)" : "") << '\n';
  os << indent << "NumberOfModes: " << m_NumberOfModes << '\n';
  os << indent << "NoiseVarianceSelection: " << m_NoiseVarianceSelection << '\n';
  os << indent << "NoiseVariance: " << m_NoiseVariance << '\n';
  os << indent << "CalibrateUncertainty: " << (m_CalibrateUncertainty ? "on" : "off") << '\n';
  os << indent << "ComputeUncertainty: " << (m_ComputeUncertainty ? "on" : "off") << '\n';
  os << indent << "UsedModelCalibration: " << (m_UsedModelCalibration ? "yes" : "no") << '\n';
  os << indent << "NumberOfPLSComponents: " << m_NumberOfPLSComponents << '\n';
  os << indent << "SkullWarp: " << m_SkullWarp << '\n';
  os << indent << "Calibrations: " << m_Calibrations.size() << '\n';
  for (const auto & c : m_Calibrations)
  {
    os << indent.GetNextIndent() << c << '\n';
  }
  os << indent << "CovariateModel: ";
  if (m_CovariateModel)
  {
    os << *m_CovariateModel << '\n';
  }
  else
  {
    os << "none\n";
  }
  os << indent << "KnownCovariates: " << m_Covariates.KnownNames().size() << '\n';
  os << indent << "NumberOfSamples: " << m_NumberOfSamples << " (seed " << m_SampleSeed << ")\n";
  os << indent << "AlignToModel: " << (m_AlignToModel ? "on" : "off") << '\n';
  os << indent << "AlignmentScaling: " << (m_AlignmentScaling ? "similarity" : "rigid") << '\n';
  os << indent << "SelectedNoiseVariance: " << m_SelectedNoiseVariance << '\n';
  os << indent << "UncertaintyScale: " << m_UncertaintyScale << '\n';
  os << indent << "SelectedNumberOfPLSComponents: " << m_SelectedNumberOfPLSComponents << '\n';
  os << indent << "LeaveOneOutRMS: " << m_LeaveOneOutRMS << '\n';
  os << indent << "MahalanobisDistance: " << m_MahalanobisDistance << '\n';
  os << indent << "SkullResidualRMS: " << m_SkullResidualRMS << '\n';
  os << indent << "OutsideModel: " << (m_OutsideModel ? "yes" : "no") << '\n';
  os << indent << "MeanPredictedStd: " << m_MeanPredictedStd << '\n';
}

std::ostream &
operator<<(std::ostream & os, FaceFromSkullReconstructor::MethodType v)
{
  switch (v)
  {
    case FaceFromSkullReconstructor::MethodType::LeastSquares:
      return os << "LeastSquares";
    case FaceFromSkullReconstructor::MethodType::Posterior:
      return os << "Posterior";
    default:
      return os << "PartialLeastSquares";
  }
}
const char *
FacePredictionMethodName(FaceFromSkullReconstructor::MethodType method)
{
  switch (method)
  {
    case FaceFromSkullReconstructor::MethodType::LeastSquares:
      return "leastSquares";
    case FaceFromSkullReconstructor::MethodType::Posterior:
      return "posterior";
    default:
      return "pls";
  }
}

FaceFromSkullReconstructor::MethodType
FacePredictionMethodFromName(const std::string & name)
{
  for (auto m : { FaceFromSkullReconstructor::MethodType::Posterior,
                  FaceFromSkullReconstructor::MethodType::LeastSquares,
                  FaceFromSkullReconstructor::MethodType::PartialLeastSquares })
  {
    if (name == FacePredictionMethodName(m))
    {
      return m;
    }
  }
  cfThrowMacro("'" << name << "' is not a face prediction method (posterior, leastSquares or pls)");
}

std::ostream &
operator<<(std::ostream & os, FaceFromSkullReconstructor::NoiseVarianceSelectionType v)
{
  switch (v)
  {
    case FaceFromSkullReconstructor::NoiseVarianceSelectionType::Automatic:
      return os << "Automatic";
    case FaceFromSkullReconstructor::NoiseVarianceSelectionType::LeaveOneOut:
      return os << "LeaveOneOut";
    default:
      return os << "Fixed";
  }
}
} // namespace cf
