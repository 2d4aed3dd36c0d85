#ifndef cfPCAShapeModelEstimator_h
#define cfPCAShapeModelEstimator_h

#include "cfShapeModel.h"
#include "cfShapeSampleSet.h"

#include "itkProcessObject.h"

#include <iosfwd>

namespace cf
{
/** \class PCAShapeModelEstimator
 * \brief Builds a ShapeModel (probabilistic PCA) from a ShapeSampleSet of N corresponded subjects.
 *
 * Complete data: the mean, then the n×n Gram matrix of the centred data X₀ᵀX₀/(n−1) and its eigen-decomposition
 * (SelfAdjointEigenSolver), and the modes U = X₀V·Λ^{-1/2}/√(n−1). No d×d matrix is ever formed: memory is the
 * data, one centred copy and the modes. Modes are kept by retained variance (default 95 %) or by count; the
 * noise variance is probabilistic PCA's maximum-likelihood σ² = Σ_{j>m} λ_j / (d − m) (statismo's convention:
 * the stored mode variances are λ_j − σ²), or a fixed value.
 *
 * Missing data (points invalid in some subjects, see ShapeSampleSet::GetValidity):
 * - MinimalFittingVolume (the paper): the model covers only the points valid in every subject; its
 *   representer is the corresponding subset of the templates.
 * - PPCA: expectation–maximisation for probabilistic PCA with missing values, which uses every subject's
 *   valid part; the number of modes is chosen on a mean-imputed PCA, then the mean, basis and σ² are
 *   estimated jointly. Points valid in no subject are dropped.
 *
 * Deterministic at any thread count: the Gram matrix and the back-projection are computed by tiles, each by
 * one task.
 * \ingroup CranioFaceShapeModel
 */
class PCAShapeModelEstimator : public itk::ProcessObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(PCAShapeModelEstimator);

  using Self = PCAShapeModelEstimator;
  using Superclass = itk::ProcessObject;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(PCAShapeModelEstimator, ProcessObject);

  enum class ModeSelectionType
  {
    RetainedVariance,
    NumberOfModes
  };
  enum class MissingDataMethodType
  {
    MinimalFittingVolume,
    PPCA
  };
  enum class NoiseVarianceModeType
  {
    /** σ² = mean of the discarded eigenvalues over the remaining dimensions. */
    MaximumLikelihood,
    /** σ² = NoiseVariance; mode variances are then the sample eigenvalues unchanged. */
    Fixed
  };

  using IndexType = ShapeRepresenter::IndexType;

  void
  SetInput(const ShapeSampleSet * samples);
  const ShapeSampleSet *
  GetInput() const;
  ShapeModel *
  GetOutput();

  itkSetMacro(ModeSelection, ModeSelectionType);
  itkGetConstMacro(ModeSelection, ModeSelectionType);
  /** Fraction of the total variance the kept modes explain, in (0, 1]. */
  itkSetMacro(RetainedVariance, double);
  itkGetConstMacro(RetainedVariance, double);
  /** Modes kept with ModeSelection = NumberOfModes (capped at the rank, at most n − 1). */
  itkSetMacro(NumberOfModes, unsigned);
  itkGetConstMacro(NumberOfModes, unsigned);
  itkSetMacro(MissingDataMethod, MissingDataMethodType);
  itkGetConstMacro(MissingDataMethod, MissingDataMethodType);
  itkSetMacro(NoiseVarianceMode, NoiseVarianceModeType);
  itkGetConstMacro(NoiseVarianceMode, NoiseVarianceModeType);
  /** σ² in mm² with NoiseVarianceMode = Fixed. */
  itkSetMacro(NoiseVariance, double);
  itkGetConstMacro(NoiseVariance, double);
  /** EM (PPCA with missing data) stops after this many iterations ... */
  itkSetMacro(MaximumNumberOfIterations, unsigned);
  itkGetConstMacro(MaximumNumberOfIterations, unsigned);
  /** ... or when the relative changes of the covariance WWᵀ, the mean and σ² fall below this. */
  itkSetMacro(Tolerance, double);
  itkGetConstMacro(Tolerance, double);

  /** After Update(): every non-zero eigenvalue of the sample covariance (decreasing), for compactness plots. */
  const Eigen::VectorXd &
  GetSampleEigenvalues() const
  {
    return m_SampleEigenvalues;
  }
  /** After Update(): EM iterations run (0 for complete data / minimal fitting volume) and whether EM converged. */
  itkGetConstMacro(NumberOfIterations, unsigned);
  itkGetConstMacro(Converged, bool);

  /** Builds the model of a matrix without the pipeline (used by Update(); public for evaluation loops). */
  ShapeModel::Pointer
  Estimate(const ShapeSampleSet & samples);

protected:
  PCAShapeModelEstimator();
  ~PCAShapeModelEstimator() override = default;
  void
  GenerateData() override;
  itk::DataObject::Pointer
  MakeOutput(DataObjectPointerArraySizeType idx) override;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  ShapeModel::Pointer
  EstimateComplete(const Eigen::Ref<const Eigen::MatrixXd> & X, const ShapeRepresenter * representer,
                   const std::vector<std::string> & names);
  ShapeModel::Pointer
  EstimateWithMissingData(const Eigen::Ref<const Eigen::MatrixXd> & X, const ShapeSampleSet::ValidityMatrixType & V,
                          const ShapeRepresenter * representer, const std::vector<std::string> & names);
  IndexType
  SelectNumberOfModes(const Eigen::VectorXd & eigenvalues, IndexType rank) const;
  std::map<std::string, std::string>
  BuilderParameters() const;

  ModeSelectionType     m_ModeSelection{ ModeSelectionType::RetainedVariance };
  double                m_RetainedVariance{ 0.95 };
  unsigned              m_NumberOfModes{ 0 };
  MissingDataMethodType m_MissingDataMethod{ MissingDataMethodType::MinimalFittingVolume };
  NoiseVarianceModeType m_NoiseVarianceMode{ NoiseVarianceModeType::MaximumLikelihood };
  double                m_NoiseVariance{ 0.0 };
  unsigned              m_MaximumNumberOfIterations{ 500 };
  double                m_Tolerance{ 1e-6 };

  Eigen::VectorXd m_SampleEigenvalues;
  unsigned        m_NumberOfIterations{ 0 };
  bool            m_Converged{ true };
};

std::ostream &
operator<<(std::ostream & os, PCAShapeModelEstimator::ModeSelectionType v);
std::ostream &
operator<<(std::ostream & os, PCAShapeModelEstimator::MissingDataMethodType v);
std::ostream &
operator<<(std::ostream & os, PCAShapeModelEstimator::NoiseVarianceModeType v);
} // namespace cf

#endif
