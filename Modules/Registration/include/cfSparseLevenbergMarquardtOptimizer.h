#ifndef cfSparseLevenbergMarquardtOptimizer_h
#define cfSparseLevenbergMarquardtOptimizer_h

// Debian's ITK 5.2 bundles an unmangled Eigen 3.3.9 (itkeigen) that its transforms include; the system
// Eigen 3.4 modules must come first so that one Eigen version is used throughout.
#include <Eigen/Dense>
#include <Eigen/Sparse>

#include "itkObject.h"
#include "itkObjectFactory.h"

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <functional>
#include <string>

namespace cf
{
/** \class SparseLevenbergMarquardtOptimizer
 * \brief Levenberg–Marquardt on sparse normal equations (JᵀJ + λ·diag(JᵀJ)) δ = −Jᵀr with an analytic
 * sparse Jacobian supplied by the problem.
 *
 * The problem is a function filling the residual vector r(x) and, when asked, the sparse Jacobian J(x)
 * (m × n, column-major). It may declare a trial point infeasible (return false): the optimizer treats that like
 * a cost increase, which is how the registration keeps the transform fold-free (step control).
 * Damping: multiplied by DampingDecrease after an accepted step and by DampingIncrease after a rejected one
 * (Nielsen-like, without the gain-ratio refinement). Stops on: maximum iterations, relative cost decrease below
 * FunctionTolerance, step infinity norm below StepTolerance, gradient infinity norm below GradientTolerance,
 * damping above MaximumDamping (no acceptable step), or the callback asking to stop.
 *
 * The normal equations are solved with Eigen's SimplicialLDLT up to DirectSolverLimit unknowns and with
 * ConjugateGradient (Jacobi preconditioner) above; both are serial, hence deterministic.
 * \ingroup CranioFaceRegistration
 */
class SparseLevenbergMarquardtOptimizer : public itk::Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(SparseLevenbergMarquardtOptimizer);

  using Self = SparseLevenbergMarquardtOptimizer;
  using Superclass = itk::Object;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(SparseLevenbergMarquardtOptimizer, Object);

  using VectorType = Eigen::VectorXd;
  using SparseMatrixType = Eigen::SparseMatrix<double>;

  /** Fills r (resized by the function) and, when J is not null, J. Returns false for an infeasible x. */
  using CostFunctionType = std::function<bool(const VectorType & x, VectorType & r, SparseMatrixType * J)>;

  enum class StopCondition
  {
    NotStarted,
    MaximumIterations,
    FunctionTolerance,
    StepTolerance,
    GradientTolerance,
    MaximumDamping,
    StoppedByCallback,
    InfeasibleStart
  };

  /** What the callback sees after each accepted step. */
  struct IterationReport
  {
    unsigned int Iteration{ 0 };
    double       Cost{ 0 };         ///< ½|r|² at the accepted point
    double       PreviousCost{ 0 }; ///< ½|r|² before the step
    double       Damping{ 0 };
    double       StepNorm{ 0 }; ///< infinity norm of the step
  };
  enum class CallbackAction
  {
    Continue,
    ProblemChanged, ///< the callback changed the cost function (e.g. new correspondences): re-evaluate at x
    Stop
  };
  using IterationCallbackType = std::function<CallbackAction(const IterationReport &)>;

  void
  SetCostFunction(CostFunctionType f)
  {
    m_CostFunction = std::move(f);
    this->Modified();
  }
  void
  SetIterationCallback(IterationCallbackType f)
  {
    m_IterationCallback = std::move(f);
    this->Modified();
  }

  itkSetMacro(MaximumNumberOfIterations, unsigned int);
  itkGetConstMacro(MaximumNumberOfIterations, unsigned int);
  itkSetMacro(InitialDamping, double);
  itkGetConstMacro(InitialDamping, double);
  itkSetMacro(DampingIncrease, double);
  itkGetConstMacro(DampingIncrease, double);
  itkSetMacro(DampingDecrease, double);
  itkGetConstMacro(DampingDecrease, double);
  itkSetMacro(MaximumDamping, double);
  itkGetConstMacro(MaximumDamping, double);
  itkSetMacro(FunctionTolerance, double);
  itkGetConstMacro(FunctionTolerance, double);
  itkSetMacro(StepTolerance, double);
  itkGetConstMacro(StepTolerance, double);
  itkSetMacro(GradientTolerance, double);
  itkGetConstMacro(GradientTolerance, double);
  itkSetMacro(DirectSolverLimit, unsigned int);
  itkGetConstMacro(DirectSolverLimit, unsigned int);
  /** Threads for JᵀJ (0 = ITK's default); the result does not depend on it. */
  itkSetMacro(NumberOfThreads, unsigned int);
  itkGetConstMacro(NumberOfThreads, unsigned int);

  /** Minimises ½|r(x)|² from x (updated in place). Throws when no cost function is set or r(x) has a non-finite
   * value at the start. */
  StopCondition
  Optimize(VectorType & x);

  itkGetConstMacro(NumberOfIterations, unsigned int);
  itkGetConstMacro(NumberOfEvaluations, unsigned int);
  itkGetConstMacro(InitialCost, double);
  itkGetConstMacro(FinalCost, double);
  StopCondition
  GetStopCondition() const
  {
    return m_StopCondition;
  }
  static std::string
  StopConditionToString(StopCondition c);

protected:
  SparseLevenbergMarquardtOptimizer() = default;
  ~SparseLevenbergMarquardtOptimizer() override = default;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  bool
  Solve(const SparseMatrixType & A, const VectorType & b, VectorType & x) const;
  SparseMatrixType
  NormalMatrix(const SparseMatrixType & J) const;

  CostFunctionType      m_CostFunction;
  IterationCallbackType m_IterationCallback;
  unsigned int          m_MaximumNumberOfIterations{ 50 };
  double                m_InitialDamping{ 1e-3 };
  double                m_DampingIncrease{ 10.0 };
  double                m_DampingDecrease{ 0.3 };
  double                m_MaximumDamping{ 1e8 };
  double                m_FunctionTolerance{ 1e-6 };
  double                m_StepTolerance{ 1e-9 };
  double                m_GradientTolerance{ 1e-12 };
  unsigned int          m_DirectSolverLimit{ 20000 };
  unsigned int          m_NumberOfThreads{ 0 };

  unsigned int  m_NumberOfIterations{ 0 };
  unsigned int  m_NumberOfEvaluations{ 0 };
  double        m_InitialCost{ 0 };
  double        m_FinalCost{ 0 };
  StopCondition m_StopCondition{ StopCondition::NotStarted };
};
} // namespace cf

#endif
