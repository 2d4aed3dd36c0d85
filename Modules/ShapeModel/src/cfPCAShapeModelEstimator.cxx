#include "cfPCAShapeModelEstimator.h"

#include "cfMacro.h"
#include "cfParallelFor.h"
#include "cfParallelLinearAlgebra.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <chrono>
#include <cmath>
#include <ctime>
#include <sstream>

namespace cf
{
namespace
{
std::string
CurrentTime()
{
  const std::time_t t = std::time(nullptr);
  char              buffer[64];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buffer;
}

/** Eigenpairs of a symmetric matrix, largest first. */
void
SortedEigen(const Eigen::MatrixXd & S, Eigen::VectorXd & values, Eigen::MatrixXd & vectors)
{
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(S);
  if (eig.info() != Eigen::Success)
  {
    cfThrowMacro("PCA: the eigen-decomposition of the Gram matrix did not converge");
  }
  values = eig.eigenvalues().reverse();
  vectors = eig.eigenvectors().rowwise().reverse();
  values = values.cwiseMax(0.0);
}

/** The PPCA E-step of one subject: the posterior of its latent coordinates given its observed rows (all but
 * `missingRows`), M = W_oᵀW_o + σ²I (W_oᵀW_o = WᵀW − W_mᵀW_m), E[z] = M⁻¹W_oᵀ(x_o − μ_o). Shared by the EM
 * iterations and the final scores. */
struct LatentPosterior
{
  Eigen::MatrixXd              MissingRows; // W_m
  Eigen::LDLT<Eigen::MatrixXd> M;
  Eigen::VectorXd              Mean; // E[z]
};

LatentPosterior
ComputeLatentPosterior(const Eigen::MatrixXd & W, const Eigen::MatrixXd & WtW,
                       const Eigen::Ref<const Eigen::VectorXd> & x, const Eigen::VectorXd & mu,
                       const std::vector<ShapeRepresenter::IndexType> & missingRows, double sigma2)
{
  LatentPosterior p;
  Eigen::VectorXd r = x - mu;
  p.MissingRows.resize(static_cast<Eigen::Index>(missingRows.size()), W.cols());
  for (size_t k = 0; k < missingRows.size(); ++k)
  {
    r[missingRows[k]] = 0.0;
    p.MissingRows.row(static_cast<Eigen::Index>(k)) = W.row(missingRows[k]);
  }
  Eigen::MatrixXd M = WtW - p.MissingRows.transpose() * p.MissingRows;
  M.diagonal().array() += sigma2;
  p.M.compute(M);
  p.Mean = p.M.solve(W.transpose() * r);
  return p;
}
} // namespace

PCAShapeModelEstimator::PCAShapeModelEstimator()
{
  this->SetNumberOfRequiredInputs(1);
  this->SetNumberOfRequiredOutputs(1);
  this->SetNthOutput(0, this->MakeOutput(0));
}

void
PCAShapeModelEstimator::SetInput(const ShapeSampleSet * samples)
{
  this->SetNthInput(0, const_cast<ShapeSampleSet *>(samples));
}

const ShapeSampleSet *
PCAShapeModelEstimator::GetInput() const
{
  return dynamic_cast<const ShapeSampleSet *>(this->GetPrimaryInput());
}

ShapeModel *
PCAShapeModelEstimator::GetOutput()
{
  return dynamic_cast<ShapeModel *>(this->GetPrimaryOutput());
}

itk::DataObject::Pointer
PCAShapeModelEstimator::MakeOutput(DataObjectPointerArraySizeType)
{
  return ShapeModel::New().GetPointer();
}

void
PCAShapeModelEstimator::GenerateData()
{
  const ShapeSampleSet * samples = this->GetInput();
  if (samples == nullptr)
  {
    cfThrowMacro("PCA shape model: no input samples");
  }
  auto model = this->Estimate(*samples);
  this->GetOutput()->Graft(model);
}

PCAShapeModelEstimator::IndexType
PCAShapeModelEstimator::SelectNumberOfModes(const Eigen::VectorXd & lambda, IndexType rank) const
{
  if (rank == 0)
  {
    return 0;
  }
  if (m_ModeSelection == ModeSelectionType::NumberOfModes)
  {
    if (m_NumberOfModes == 0)
    {
      cfThrowMacro("PCA shape model: number of modes must be at least 1");
    }
    return std::min<IndexType>(m_NumberOfModes, rank);
  }
  if (!(m_RetainedVariance > 0.0 && m_RetainedVariance <= 1.0))
  {
    cfThrowMacro("PCA shape model: retained variance " << m_RetainedVariance << " outside (0, 1]");
  }
  const double total = lambda.sum();
  double       cumulative = 0.0;
  for (IndexType m = 0; m < rank; ++m)
  {
    cumulative += lambda[m];
    // The small slack keeps 100 % reachable despite rounding.
    if (cumulative >= m_RetainedVariance * total * (1.0 - 1e-12))
    {
      return m + 1;
    }
  }
  return rank;
}

std::map<std::string, std::string>
PCAShapeModelEstimator::BuilderParameters() const
{
  std::map<std::string, std::string> p;
  std::ostringstream                 os;
  os << m_ModeSelection;
  p["modeSelection"] = os.str();
  p["retainedVariance"] = std::to_string(m_RetainedVariance);
  p["numberOfModes"] = std::to_string(m_NumberOfModes);
  os.str("");
  os << m_MissingDataMethod;
  p["missingDataMethod"] = os.str();
  os.str("");
  os << m_NoiseVarianceMode;
  p["noiseVarianceMode"] = os.str();
  p["noiseVariance"] = std::to_string(m_NoiseVariance);
  return p;
}

ShapeModel::Pointer
PCAShapeModelEstimator::Estimate(const ShapeSampleSet & samples)
{
  const IndexType n = samples.GetNumberOfSubjects();
  if (n < 3)
  {
    cfThrowMacro("PCA shape model: " << n << " subject(s); at least 3 are needed");
  }
  if (samples.GetRepresenter() == nullptr)
  {
    cfThrowMacro("PCA shape model: the samples have no representer (segments and topology)");
  }
  if (samples.GetDimension() != samples.GetRepresenter()->GetDimension())
  {
    cfThrowMacro("PCA shape model: samples of dimension " << samples.GetDimension() << " but the representer has "
                                                          << samples.GetRepresenter()->GetDimension());
  }
  m_NumberOfIterations = 0;
  m_Converged = true;
  this->UpdateProgress(0.0f);
  ShapeModel::Pointer model;
  if (!samples.HasMissingData())
  {
    model = this->EstimateComplete(samples.GetData(), samples.GetRepresenter(), samples.GetSubjectNames());
  }
  else if (m_MissingDataMethod == MissingDataMethodType::MinimalFittingVolume)
  {
    const auto common = samples.GetCommonValidity();
    if (common.count() < 3)
    {
      cfThrowMacro("PCA shape model: only "
                   << common.count() << " point(s) are valid in every subject; the minimal fitting volume is empty");
    }
    auto            subset = samples.GetRepresenter()->CreateSubset(common);
    const auto      ids = ShapeRepresenter::SubsetPointIds(common);
    const auto      X = samples.GetData();
    Eigen::MatrixXd Xs(3 * static_cast<Eigen::Index>(ids.size()), n);
    for (size_t i = 0; i < ids.size(); ++i)
    {
      Xs.middleRows(3 * static_cast<Eigen::Index>(i), 3) = X.middleRows(3 * ids[i], 3);
    }
    model = this->EstimateComplete(Xs, subset, samples.GetSubjectNames());
  }
  else
  {
    model = this->EstimateWithMissingData(
      samples.GetData(), samples.GetValidity(), samples.GetRepresenter(), samples.GetSubjectNames());
  }
  this->UpdateProgress(1.0f);
  return model;
}

ShapeModel::Pointer
PCAShapeModelEstimator::EstimateComplete(const Eigen::Ref<const Eigen::MatrixXd> & X,
                                         const ShapeRepresenter * representer, const std::vector<std::string> & names)
{
  const IndexType d = X.rows();
  const IndexType n = X.cols();
  Eigen::VectorXd mean;
  Eigen::MatrixXd X0;
  CenterColumns(X, mean, X0);
  this->UpdateProgress(0.1f);
  Eigen::MatrixXd G = ComputeGram(X0);
  G /= static_cast<double>(n - 1);
  this->UpdateProgress(0.5f);
  Eigen::VectorXd lambda;
  Eigen::MatrixXd V;
  SortedEigen(G, lambda, V);
  this->UpdateProgress(0.6f);
  // Centring removes one dimension, so at most n − 1 eigenvalues are meaningful; the relative threshold drops
  // those that are rounding noise of the centring.
  IndexType rank = 0;
  while (rank < n - 1 && lambda[rank] > 1e-12 * lambda[0])
  {
    ++rank;
  }
  m_SampleEigenvalues = lambda.head(rank);
  const IndexType m = this->SelectNumberOfModes(lambda.head(rank), rank);
  double          sigma2 = m_NoiseVariance;
  if (m_NoiseVarianceMode == NoiseVarianceModeType::MaximumLikelihood)
  {
    sigma2 = d > m ? lambda.segment(m, rank - m).sum() / static_cast<double>(d - m) : 0.0;
  }
  else if (sigma2 < 0.0)
  {
    cfThrowMacro("PCA shape model: negative noise variance " << sigma2);
  }
  Eigen::VectorXd scale(m);
  for (IndexType j = 0; j < m; ++j)
  {
    scale[j] = 1.0 / std::sqrt(static_cast<double>(n - 1) * lambda[j]);
  }
  const Eigen::MatrixXd W = V.leftCols(m) * scale.asDiagonal();
  Eigen::MatrixXd       U = MultiplyByRowBlocks(X0, W);
  X0.resize(0, 0);
  this->UpdateProgress(0.9f);

  Eigen::VectorXd variance = lambda.head(m);
  if (m_NoiseVarianceMode == NoiseVarianceModeType::MaximumLikelihood)
  {
    variance.array() -= sigma2;
    variance = variance.cwiseMax(0.0);
  }
  // Scores without a second pass over the data: u_jᵀ x0_i = √((n−1)λ_j)·V_ij.
  Eigen::MatrixXd scores(m, n);
  for (IndexType j = 0; j < m; ++j)
  {
    const double y = std::sqrt(static_cast<double>(n - 1) * lambda[j]);
    const double dj = std::sqrt(variance[j]);
    const double shrink = (variance[j] + sigma2) > 0.0 ? dj / (variance[j] + sigma2) : 0.0;
    scores.row(j) = (y * shrink) * V.col(j).transpose();
  }
  auto model = ShapeModel::New();
  model->SetParameters(representer, mean, std::move(U), variance, sigma2);
  model->SetScores(std::move(scores), names);
  auto parameters = this->BuilderParameters();
  parameters["method"] = "PCA (Gram matrix)";
  parameters["numberOfSubjects"] = std::to_string(n);
  model->SetBuilderInfo("cf::PCAShapeModelEstimator", parameters, CurrentTime());
  return model;
}

ShapeModel::Pointer
PCAShapeModelEstimator::EstimateWithMissingData(const Eigen::Ref<const Eigen::MatrixXd> &  Xin,
                                                const ShapeSampleSet::ValidityMatrixType & Vin,
                                                const ShapeRepresenter *                   representerIn,
                                                const std::vector<std::string> &           names)
{
  const IndexType n = Xin.cols();
  // Points seen by nobody cannot be estimated: drop them.
  ShapeRepresenter::ValidityType seen = Vin.rowwise().any();
  if (seen.count() < 3)
  {
    cfThrowMacro("PCA shape model: fewer than 3 points are valid in any subject");
  }
  ShapeRepresenter::ConstPointer     representer = representerIn;
  Eigen::MatrixXd                    X;
  ShapeSampleSet::ValidityMatrixType V;
  if (!seen.all())
  {
    itkWarningMacro(<< (seen.size() - seen.count()) << " point(s) valid in no subject are left out of the model");
    representer = representerIn->CreateSubset(seen);
    const auto ids = ShapeRepresenter::SubsetPointIds(seen);
    X.resize(3 * static_cast<Eigen::Index>(ids.size()), n);
    V.resize(static_cast<Eigen::Index>(ids.size()), n);
    for (size_t i = 0; i < ids.size(); ++i)
    {
      X.middleRows(3 * static_cast<Eigen::Index>(i), 3) = Xin.middleRows(3 * ids[i], 3);
      V.row(static_cast<Eigen::Index>(i)) = Vin.row(ids[i]);
    }
  }
  else
  {
    X = Xin;
    V = Vin;
  }
  const IndexType d = X.rows();
  const IndexType p = V.rows();

  // Observed-coordinate mean; work on data centred on it so sums of squares keep their digits.
  Eigen::VectorXd mu0 = Eigen::VectorXd::Zero(d);
  for (IndexType i = 0; i < p; ++i)
  {
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    IndexType       c = 0;
    for (IndexType j = 0; j < n; ++j)
    {
      if (V(i, j))
      {
        s += X.col(j).segment<3>(3 * i);
        ++c;
      }
    }
    mu0.segment<3>(3 * i) = s / static_cast<double>(c);
  }
  Eigen::MatrixXd                     Xc = X.colwise() - mu0;
  std::vector<std::vector<IndexType>> missingRows(static_cast<size_t>(n));
  for (IndexType j = 0; j < n; ++j)
  {
    for (IndexType i = 0; i < p; ++i)
    {
      if (!V(i, j))
      {
        Xc.col(j).segment<3>(3 * i).setZero();
        for (int c = 0; c < 3; ++c)
        {
          missingRows[static_cast<size_t>(j)].push_back(3 * i + c);
        }
      }
    }
  }

  // Start: PCA of the mean-imputed data (imputed entries are 0 in Xc).
  Eigen::VectorXd lambda;
  Eigen::MatrixXd Vg;
  {
    Eigen::MatrixXd G = ComputeGram(Xc.colwise() - Xc.rowwise().mean());
    G /= static_cast<double>(n - 1);
    SortedEigen(G, lambda, Vg);
  }
  IndexType rank = 0;
  while (rank < n - 1 && lambda[rank] > 1e-12 * lambda[0])
  {
    ++rank;
  }
  // q ≤ n − 2 keeps σ² estimable.
  IndexType q = std::max<IndexType>(1, std::min<IndexType>(this->SelectNumberOfModes(lambda.head(rank), rank), n - 2));
  const double floor2 = 1e-12 * lambda[0];
  double       sigma2 = std::max(floor2, d > q ? lambda.segment(q, rank - q).sum() / static_cast<double>(d - q) : 0.0);
  Eigen::MatrixXd W;
  {
    Eigen::VectorXd s(q);
    for (IndexType j = 0; j < q; ++j)
    {
      s[j] = std::sqrt(std::max(lambda[j] - sigma2, floor2)) / std::sqrt(static_cast<double>(n - 1) * lambda[j]);
    }
    W = MultiplyByRowBlocks(Xc.colwise() - Xc.rowwise().mean(), Vg.leftCols(q) * s.asDiagonal());
  }
  Eigen::VectorXd mu = Xc.rowwise().mean();

  Eigen::MatrixXd              Z(q, n);
  std::vector<Eigen::MatrixXd> Sigma(static_cast<size_t>(n));
  Eigen::MatrixXd              Xhat = Xc;
  m_Converged = false;
  unsigned iteration = 0;
  for (; iteration < m_MaximumNumberOfIterations; ++iteration)
  {
    const Eigen::MatrixXd        WtW = W.transpose() * W;
    Eigen::VectorXd              extraSquares = Eigen::VectorXd::Zero(n);
    std::vector<Eigen::MatrixXd> WmSigma(static_cast<size_t>(n));
    // E-step, one subject per task (independent, so the result does not depend on the thread count).
    cf::ParallelFor(n, [&](Eigen::Index j) {
      const auto &            rows = missingRows[static_cast<size_t>(j)];
      const LatentPosterior   posterior = ComputeLatentPosterior(W, WtW, Xc.col(j), mu, rows, sigma2);
      const Eigen::MatrixXd & Wm = posterior.MissingRows;
      const Eigen::VectorXd & z = posterior.Mean;
      Sigma[static_cast<size_t>(j)] = sigma2 * posterior.M.solve(Eigen::MatrixXd::Identity(q, q));
      Z.col(j) = z;
      Xhat.col(j) = Xc.col(j);
      if (!rows.empty())
      {
        const Eigen::VectorXd xm = Wm * z;
        for (size_t k = 0; k < rows.size(); ++k)
        {
          Xhat(rows[k], j) = mu[rows[k]] + xm[static_cast<Eigen::Index>(k)];
        }
        WmSigma[static_cast<size_t>(j)] = Wm * Sigma[static_cast<size_t>(j)];
        extraSquares[j] =
          (WmSigma[static_cast<size_t>(j)].cwiseProduct(Wm)).sum() + static_cast<double>(rows.size()) * sigma2;
      }
    });
    // M-step with the mean as an extra latent coordinate fixed at 1: [W μ] = Ã B̃⁻¹.
    Eigen::MatrixXd Zt(q + 1, n);
    Zt.topRows(q) = Z;
    Zt.row(q).setOnes();
    Eigen::MatrixXd Bt = Zt * Zt.transpose();
    for (IndexType j = 0; j < n; ++j)
    {
      Bt.topLeftCorner(q, q) += Sigma[static_cast<size_t>(j)];
    }
    Eigen::MatrixXd At = MultiplyByRowBlocks(Xhat, Zt.transpose());
    for (IndexType j = 0; j < n; ++j)
    {
      const auto & rows = missingRows[static_cast<size_t>(j)];
      for (size_t k = 0; k < rows.size(); ++k)
      {
        At.block(rows[k], 0, 1, q) += WmSigma[static_cast<size_t>(j)].row(static_cast<Eigen::Index>(k));
      }
    }
    const Eigen::MatrixXd Wt = Bt.ldlt().solve(At.transpose()).transpose();
    const double          sumSquares = Xhat.squaredNorm() + extraSquares.sum();
    const double newSigma2 = std::max(floor2, (sumSquares - (Wt.cwiseProduct(At)).sum()) / static_cast<double>(n * d));
    const Eigen::MatrixXd Wnew = Wt.leftCols(q);
    // W is identified only up to a rotation, so convergence is judged on the covariance WWᵀ (through q×q
    // products: ‖AAᵀ − BBᵀ‖² = ‖AᵀA‖² − 2‖AᵀB‖² + ‖BᵀB‖²), the mean and σ².
    const Eigen::MatrixXd BtB = W.transpose() * W;
    const double          covChange2 =
      (Wnew.transpose() * Wnew).squaredNorm() - 2.0 * (Wnew.transpose() * W).squaredNorm() + BtB.squaredNorm();
    const double change = std::sqrt(std::max(0.0, covChange2)) / std::max(BtB.norm(), 1e-300) +
                          (Wt.col(q) - mu).norm() / std::sqrt(std::max(BtB.trace(), 1e-300));
    const double sigmaChange = std::abs(newSigma2 - sigma2) / sigma2;
    // Parameter expansion (PX-EM, Liu, Rubin & Wu 1998): the M-step is also taken over the latent mean m and
    // covariance S, then folded back (μ += W·m, W ← W·chol(S)). Plain EM crawls along exactly those directions
    // when data are missing (on the partial-vault test cohort it did not converge at all).
    const Eigen::VectorXd       m = Z.rowwise().mean();
    Eigen::MatrixXd             S = Bt.topLeftCorner(q, q) / static_cast<double>(n) - m * m.transpose();
    Eigen::LLT<Eigen::MatrixXd> llt(S);
    W = Wnew;
    mu = Wt.col(q) + Wnew * m;
    if (llt.info() == Eigen::Success)
    {
      W = Wnew * Eigen::MatrixXd(llt.matrixL());
    }
    sigma2 = newSigma2;
    this->UpdateProgress(0.1f +
                         0.8f * static_cast<float>(iteration + 1) / static_cast<float>(m_MaximumNumberOfIterations));
    if (change < m_Tolerance && sigmaChange < m_Tolerance)
    {
      m_Converged = true;
      ++iteration;
      break;
    }
  }
  m_NumberOfIterations = iteration;

  // Orthonormalise: W = U·S·Rᵀ from the q×q eigen-decomposition of WᵀW.
  Eigen::VectorXd s2;
  Eigen::MatrixXd R;
  SortedEigen(W.transpose() * W, s2, R);
  Eigen::VectorXd inv(q);
  for (IndexType j = 0; j < q; ++j)
  {
    inv[j] = s2[j] > 0.0 ? 1.0 / std::sqrt(s2[j]) : 0.0;
  }
  Eigen::MatrixXd U = W * R * inv.asDiagonal();
  // Final coefficients: the posterior means under the final parameters (as statismo's ComputeCoefficients).
  Eigen::MatrixXd scores(q, n);
  {
    const Eigen::MatrixXd WtW = W.transpose() * W;
    cf::ParallelFor(n, [&](Eigen::Index j) {
      scores.col(j) =
        R.transpose() * ComputeLatentPosterior(W, WtW, Xc.col(j), mu, missingRows[static_cast<size_t>(j)], sigma2).Mean;
    });
  }
  double noise = sigma2;
  if (m_NoiseVarianceMode == NoiseVarianceModeType::Fixed)
  {
    noise = m_NoiseVariance;
  }
  m_SampleEigenvalues = (s2.array() + sigma2).matrix();
  auto model = ShapeModel::New();
  model->SetParameters(representer, mu + mu0, std::move(U), s2, noise);
  model->SetScores(std::move(scores), names);
  auto parameters = this->BuilderParameters();
  parameters["method"] = "PPCA with missing data (EM)";
  parameters["numberOfSubjects"] = std::to_string(n);
  parameters["iterations"] = std::to_string(m_NumberOfIterations);
  parameters["converged"] = m_Converged ? "true" : "false";
  model->SetBuilderInfo("cf::PCAShapeModelEstimator", parameters, CurrentTime());
  if (!m_Converged)
  {
    itkWarningMacro(<< "PPCA with missing data did not converge in " << m_MaximumNumberOfIterations << " iterations");
  }
  return model;
}

void
PCAShapeModelEstimator::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "ModeSelection: " << m_ModeSelection << '\n';
  os << indent << "RetainedVariance: " << m_RetainedVariance << '\n';
  os << indent << "NumberOfModes: " << m_NumberOfModes << '\n';
  os << indent << "MissingDataMethod: " << m_MissingDataMethod << '\n';
  os << indent << "NoiseVarianceMode: " << m_NoiseVarianceMode << '\n';
  os << indent << "NoiseVariance: " << m_NoiseVariance << '\n';
  os << indent << "MaximumNumberOfIterations: " << m_MaximumNumberOfIterations << '\n';
  os << indent << "Tolerance: " << m_Tolerance << '\n';
  os << indent << "NumberOfIterations: " << m_NumberOfIterations << '\n';
  os << indent << "Converged: " << (m_Converged ? "true" : "false") << '\n';
}

std::ostream &
operator<<(std::ostream & os, PCAShapeModelEstimator::ModeSelectionType v)
{
  return os << (v == PCAShapeModelEstimator::ModeSelectionType::RetainedVariance ? "RetainedVariance"
                                                                                 : "NumberOfModes");
}
std::ostream &
operator<<(std::ostream & os, PCAShapeModelEstimator::MissingDataMethodType v)
{
  return os << (v == PCAShapeModelEstimator::MissingDataMethodType::MinimalFittingVolume ? "MinimalFittingVolume"
                                                                                         : "PPCA");
}
std::ostream &
operator<<(std::ostream & os, PCAShapeModelEstimator::NoiseVarianceModeType v)
{
  return os << (v == PCAShapeModelEstimator::NoiseVarianceModeType::MaximumLikelihood ? "MaximumLikelihood" : "Fixed");
}
} // namespace cf
