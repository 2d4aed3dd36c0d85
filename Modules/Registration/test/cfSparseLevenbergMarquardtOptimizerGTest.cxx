#include "cfSparseLevenbergMarquardtOptimizer.h"

#include <gtest/gtest.h>

#include <cmath>

using Optimizer = cf::SparseLevenbergMarquardtOptimizer;

namespace
{
// Exponential decay y = a·exp(-b·t) + c fitted to exact samples: a classic nonlinear least-squares problem.
bool
DecayResiduals(const Optimizer::VectorType & x, Optimizer::VectorType & r, Optimizer::SparseMatrixType * J)
{
  const int n = 40;
  r.resize(n);
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i)
  {
    const double ti = 0.1 * i;
    const double truth = 3.0 * std::exp(-1.5 * ti) + 0.5;
    const double e = std::exp(-x[1] * ti);
    r[i] = x[0] * e + x[2] - truth;
    t.emplace_back(i, 0, e);
    t.emplace_back(i, 1, -x[0] * ti * e);
    t.emplace_back(i, 2, 1.0);
  }
  if (J)
  {
    J->resize(n, 3);
    J->setFromTriplets(t.begin(), t.end());
  }
  return true;
}
} // namespace

TEST(SparseLevenbergMarquardtOptimizer, FitsAnExponentialDecay)
{
  auto optimizer = Optimizer::New();
  optimizer->SetCostFunction(DecayResiduals);
  optimizer->SetFunctionTolerance(1e-14);
  optimizer->SetMaximumNumberOfIterations(200);
  unsigned int calls = 0;
  double       lastCost = 1e300;
  bool         monotone = true;
  optimizer->SetIterationCallback([&](const Optimizer::IterationReport & report) {
    ++calls;
    monotone = monotone && report.Cost < lastCost;
    lastCost = report.Cost;
    return Optimizer::CallbackAction::Continue;
  });
  Optimizer::VectorType x(3);
  x << 1.0, 0.2, 0.0;
  optimizer->Optimize(x);
  EXPECT_NEAR(x[0], 3.0, 1e-6);
  EXPECT_NEAR(x[1], 1.5, 1e-6);
  EXPECT_NEAR(x[2], 0.5, 1e-6);
  EXPECT_LT(optimizer->GetFinalCost(), 1e-14);
  EXPECT_EQ(calls, optimizer->GetNumberOfIterations());
  EXPECT_TRUE(monotone);
}

TEST(SparseLevenbergMarquardtOptimizer, StopsWhenTheCallbackAsks)
{
  auto optimizer = Optimizer::New();
  optimizer->SetCostFunction(DecayResiduals);
  optimizer->SetIterationCallback([](const Optimizer::IterationReport & report) {
    return report.Iteration >= 2 ? Optimizer::CallbackAction::Stop : Optimizer::CallbackAction::Continue;
  });
  Optimizer::VectorType x(3);
  x << 1.0, 0.2, 0.0;
  EXPECT_EQ(optimizer->Optimize(x), Optimizer::StopCondition::StoppedByCallback);
  EXPECT_EQ(optimizer->GetNumberOfIterations(), 2u);
}

TEST(SparseLevenbergMarquardtOptimizer, RejectsInfeasibleStepsAndStaysFeasible)
{
  // Minimise (x - 3)² subject to x < 2 expressed as infeasibility: the optimizer must end at x < 2, close to 2.
  auto optimizer = Optimizer::New();
  optimizer->SetCostFunction(
    [](const Optimizer::VectorType & x, Optimizer::VectorType & r, Optimizer::SparseMatrixType * J) {
      if (x[0] >= 2.0)
      {
        return false;
      }
      r.resize(1);
      r[0] = x[0] - 3.0;
      if (J)
      {
        J->resize(1, 1);
        J->insert(0, 0) = 1.0;
      }
      return true;
    });
  optimizer->SetMaximumNumberOfIterations(100);
  optimizer->SetFunctionTolerance(0);
  Optimizer::VectorType x(1);
  x << 0.0;
  optimizer->Optimize(x);
  EXPECT_LT(x[0], 2.0);
  EXPECT_GT(x[0], 1.9);
}

TEST(SparseLevenbergMarquardtOptimizer, LargeSparseSystemUsesConjugateGradient)
{
  // A chain of n unknowns with x_i - x_{i+1} = 0 and x_0 = 1: the solution is all ones, solved through CG.
  const int n = 3000;
  auto      optimizer = Optimizer::New();
  optimizer->SetDirectSolverLimit(100);
  optimizer->SetCostFunction(
    [n](const Optimizer::VectorType & x, Optimizer::VectorType & r, Optimizer::SparseMatrixType * J) {
      r.resize(n);
      std::vector<Eigen::Triplet<double>> t;
      r[0] = x[0] - 1.0;
      t.emplace_back(0, 0, 1.0);
      for (int i = 1; i < n; ++i)
      {
        r[i] = x[i] - x[i - 1];
        t.emplace_back(i, i, 1.0);
        t.emplace_back(i, i - 1, -1.0);
      }
      if (J)
      {
        J->resize(n, n);
        J->setFromTriplets(t.begin(), t.end());
      }
      return true;
    });
  optimizer->SetMaximumNumberOfIterations(30);
  Optimizer::VectorType x = Optimizer::VectorType::Zero(n);
  optimizer->Optimize(x);
  EXPECT_LT(optimizer->GetFinalCost(), 1e-3 * optimizer->GetInitialCost());
}

TEST(SparseLevenbergMarquardtOptimizer, ThrowsWithoutACostFunctionOrOnANonFiniteStart)
{
  auto                  optimizer = Optimizer::New();
  Optimizer::VectorType x(1);
  x << 0.0;
  EXPECT_THROW(optimizer->Optimize(x), itk::ExceptionObject);
  optimizer->SetCostFunction(
    [](const Optimizer::VectorType &, Optimizer::VectorType & r, Optimizer::SparseMatrixType *) {
      r.resize(1);
      r[0] = std::nan("");
      return true;
    });
  EXPECT_THROW(optimizer->Optimize(x), itk::ExceptionObject);
}
