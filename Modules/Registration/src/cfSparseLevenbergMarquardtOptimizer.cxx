#include "cfSparseLevenbergMarquardtOptimizer.h"

#include "cfMacro.h"

#include "itkMultiThreaderBase.h"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <vector>
#include <iostream>

namespace cf
{
bool
SparseLevenbergMarquardtOptimizer::Solve(const SparseMatrixType & A, const VectorType & b, VectorType & x) const
{
  if (A.rows() <= static_cast<Eigen::Index>(m_DirectSolverLimit))
  {
    Eigen::SimplicialLDLT<SparseMatrixType> ldlt(A);
    if (ldlt.info() != Eigen::Success)
    {
      return false;
    }
    x = ldlt.solve(b);
    return ldlt.info() == Eigen::Success && x.allFinite();
  }
  Eigen::ConjugateGradient<SparseMatrixType, Eigen::Lower | Eigen::Upper> cg;
  cg.setTolerance(1e-6); // an LM step need not be exact: the damping is a trust region anyway
  cg.setMaxIterations(std::max<Eigen::Index>(200, A.rows() / 10));
  cg.compute(A);
  x = cg.solve(b);
  return x.allFinite();
}

SparseLevenbergMarquardtOptimizer::SparseMatrixType
SparseLevenbergMarquardtOptimizer::NormalMatrix(const SparseMatrixType & J) const
{
  const SparseMatrixType Jt = J.transpose();
  const Eigen::Index     n = J.cols();
  // JᵀJ was the largest serial part of a fit (15 % of a face fit's instructions). Column j of the product depends
  // only on J and column j, so fixed column blocks computed on ITK's pool give exactly the serial result, whatever
  // the number of threads.
  constexpr int Blocks = 8;
  if (n < 8 * Blocks)
  {
    SparseMatrixType A = Jt * J;
    A.makeCompressed();
    return A;
  }
  std::vector<SparseMatrixType> parts(Blocks);
  auto                          threader = itk::MultiThreaderBase::New();
  if (m_NumberOfThreads > 0)
  {
    threader->SetMaximumNumberOfThreads(m_NumberOfThreads);
    threader->SetNumberOfWorkUnits(m_NumberOfThreads);
  }
  threader->ParallelizeArray(
    0,
    Blocks,
    [&](itk::SizeValueType k) {
      const Eigen::Index begin = static_cast<Eigen::Index>(k) * n / Blocks;
      const Eigen::Index end = static_cast<Eigen::Index>(k + 1) * n / Blocks;
      parts[k] = Jt * J.middleCols(begin, end - begin);
      parts[k].makeCompressed();
    },
    nullptr);
  Eigen::Index nnz = 0;
  for (const auto & p : parts)
  {
    nnz += p.nonZeros();
  }
  SparseMatrixType A(n, n);
  A.resizeNonZeros(nnz);
  Eigen::Index column = 0, offset = 0;
  for (const auto & p : parts)
  {
    std::copy(p.innerIndexPtr(), p.innerIndexPtr() + p.nonZeros(), A.innerIndexPtr() + offset);
    std::copy(p.valuePtr(), p.valuePtr() + p.nonZeros(), A.valuePtr() + offset);
    for (Eigen::Index c = 0; c < p.cols(); ++c)
    {
      A.outerIndexPtr()[column + c] = static_cast<SparseMatrixType::StorageIndex>(offset + p.outerIndexPtr()[c]);
    }
    column += p.cols();
    offset += p.nonZeros();
  }
  A.outerIndexPtr()[n] = static_cast<SparseMatrixType::StorageIndex>(offset);
  return A;
}

SparseLevenbergMarquardtOptimizer::StopCondition
SparseLevenbergMarquardtOptimizer::Optimize(VectorType & x)
{
  if (!m_CostFunction)
  {
    cfThrowMacro("Levenberg-Marquardt: no cost function set");
  }
  m_NumberOfIterations = 0;
  m_NumberOfEvaluations = 0;
  VectorType       r, rTrial;
  SparseMatrixType J, JTrial;
  auto             evaluate = [this](const VectorType & p, VectorType & res, SparseMatrixType * jac) {
    ++m_NumberOfEvaluations;
    const bool ok = m_CostFunction(p, res, jac);
    return ok && res.allFinite();
  };
  if (!evaluate(x, r, &J))
  {
    m_StopCondition = StopCondition::InfeasibleStart;
    cfThrowMacro("Levenberg-Marquardt: the cost is not finite (or infeasible) at the starting point");
  }
  double cost = 0.5 * r.squaredNorm();
  m_InitialCost = cost;
  m_FinalCost = cost;
  double lambda = m_InitialDamping;

  m_StopCondition = StopCondition::MaximumIterations;
  while (m_NumberOfIterations < m_MaximumNumberOfIterations)
  {
    const VectorType g = J.transpose() * r;
    if (g.size() == 0 || g.lpNorm<Eigen::Infinity>() <= m_GradientTolerance)
    {
      m_StopCondition = StopCondition::GradientTolerance;
      break;
    }
    SparseMatrixType A = this->NormalMatrix(J);
    VectorType       diag = A.diagonal();
    const double     floor = std::max(1e-12, 1e-9 * diag.maxCoeff());
    for (Eigen::Index i = 0; i < diag.size(); ++i)
    {
      diag[i] = std::max(diag[i], floor);
    }
    bool   accepted = false;
    double trialCost = cost;
    double stepNorm = 0;
    while (!accepted)
    {
      SparseMatrixType damped = A;
      for (Eigen::Index i = 0; i < diag.size(); ++i)
      {
        damped.coeffRef(i, i) += lambda * diag[i];
      }
      VectorType step;
      if (this->Solve(damped, -g, step))
      {
        stepNorm = step.lpNorm<Eigen::Infinity>();
        if (stepNorm <= m_StepTolerance * (x.lpNorm<Eigen::Infinity>() + m_StepTolerance))
        {
          m_StopCondition = StopCondition::StepTolerance;
          break;
        }
        const VectorType xTrial = x + step;
        const bool       feasible = evaluate(xTrial, rTrial, &JTrial);
        if (this->GetDebug())
        {
          std::cerr << "LM trial: lambda " << lambda << ", step " << stepNorm << ", cost " << cost << " -> "
                    << (feasible ? 0.5 * rTrial.squaredNorm() : std::nan("")) << (feasible ? "" : " (infeasible)")
                    << "\n";
        }
        if (feasible)
        {
          trialCost = 0.5 * rTrial.squaredNorm();
          if (trialCost < cost)
          {
            x = xTrial;
            r.swap(rTrial);
            J.swap(JTrial);
            accepted = true;
            lambda = std::max(lambda * m_DampingDecrease, 1e-12);
            break;
          }
        }
      }
      lambda *= m_DampingIncrease;
      if (lambda > m_MaximumDamping)
      {
        m_StopCondition = StopCondition::MaximumDamping;
        break;
      }
    }
    if (!accepted)
    {
      break;
    }
    ++m_NumberOfIterations;
    const double previous = cost;
    cost = trialCost;
    m_FinalCost = cost;
    bool problemChanged = false;
    if (m_IterationCallback)
    {
      IterationReport report;
      report.Iteration = m_NumberOfIterations;
      report.Cost = cost;
      report.PreviousCost = previous;
      report.Damping = lambda;
      report.StepNorm = stepNorm;
      const CallbackAction action = m_IterationCallback(report);
      if (action == CallbackAction::Stop)
      {
        m_StopCondition = StopCondition::StoppedByCallback;
        break;
      }
      problemChanged = (action == CallbackAction::ProblemChanged);
    }
    if ((previous - cost) <= m_FunctionTolerance * previous)
    {
      m_StopCondition = StopCondition::FunctionTolerance;
      break;
    }
    if (problemChanged)
    {
      if (!evaluate(x, r, &J))
      {
        m_StopCondition = StopCondition::InfeasibleStart;
        break;
      }
      cost = 0.5 * r.squaredNorm();
      m_FinalCost = cost;
    }
  }
  return m_StopCondition;
}

std::string
SparseLevenbergMarquardtOptimizer::StopConditionToString(StopCondition c)
{
  switch (c)
  {
    case StopCondition::NotStarted:
      return "not started";
    case StopCondition::MaximumIterations:
      return "maximum number of iterations";
    case StopCondition::FunctionTolerance:
      return "relative cost decrease below tolerance";
    case StopCondition::StepTolerance:
      return "step below tolerance";
    case StopCondition::GradientTolerance:
      return "gradient below tolerance";
    case StopCondition::MaximumDamping:
      return "no acceptable step (maximum damping)";
    case StopCondition::StoppedByCallback:
      return "stopped by the iteration callback";
    case StopCondition::InfeasibleStart:
      return "infeasible or non-finite cost";
  }
  return "unknown";
}

void
SparseLevenbergMarquardtOptimizer::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "MaximumNumberOfIterations: " << m_MaximumNumberOfIterations << '\n';
  os << indent << "InitialDamping: " << m_InitialDamping << '\n';
  os << indent << "DampingIncrease: " << m_DampingIncrease << '\n';
  os << indent << "DampingDecrease: " << m_DampingDecrease << '\n';
  os << indent << "MaximumDamping: " << m_MaximumDamping << '\n';
  os << indent << "FunctionTolerance: " << m_FunctionTolerance << '\n';
  os << indent << "StepTolerance: " << m_StepTolerance << '\n';
  os << indent << "GradientTolerance: " << m_GradientTolerance << '\n';
  os << indent << "DirectSolverLimit: " << m_DirectSolverLimit << '\n';
  os << indent << "NumberOfThreads: " << m_NumberOfThreads << '\n';
  os << indent << "NumberOfIterations: " << m_NumberOfIterations << '\n';
  os << indent << "NumberOfEvaluations: " << m_NumberOfEvaluations << '\n';
  os << indent << "StopCondition: " << StopConditionToString(m_StopCondition) << '\n';
}
} // namespace cf
