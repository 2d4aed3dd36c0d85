#ifndef cfFaceCovariateModel_h
#define cfFaceCovariateModel_h

#include "cfFaceCovariates.h"
#include "cfShapeModel.h"

#include <Eigen/Core>

#include <iosfwd>
#include <string>
#include <vector>

namespace cf
{
/** \class FaceCovariateModel
 * \brief The joint Gaussian of a ShapeModel's coordinates and the subjects' covariates (sex, age, BMI), and the
 * model conditioned on known covariates.
 *
 * With y = Uᵀ(x − μ) the model's coordinates (Cov y = D²) and z the standardised covariates ((c − mean) / scale), the
 * model holds Σ_z = Cov z (q×q, q ≤ 3 covariates) and C = Cov(y, z) (m×q), estimated from the training subjects
 * (pairwise over the subjects that have each value, so that missing values are allowed). Knowing z_S (any subset S),
 * the shape is again Gaussian: y | z_S ~ N(C_S A⁻¹ z_S, D² − C_S A⁻¹ C_Sᵀ) with A = Σ_SS + ν I, i.e. a ShapeModel
 * with the same representer, mean μ + U·C_S A⁻¹ z_S and the eigenvectors of the conditional covariance as modes
 * (Condition). Any face predictor works on it unchanged; unknown covariates are marginalised. ν = 0 conditions
 * exactly: the same estimator as regressing the shape on the covariates and modelling the residual by PCA. ν > 0
 * (DefaultNoiseVariance) treats the covariates as observed with noise, as appending them (weighted) to the shape
 * vector of one joint PCA does; Documentation/Covariates.md derives both and compares them. Written to and read from
 * the model file (group /cranioface/covariates) by FacePredictionCalibrationHDF5IO. \ingroup CranioFacePrediction
 */
struct FaceCovariateModel
{
  using IndexType = ShapeModel::IndexType;

  std::vector<std::string> Names;            ///< the covariates the model has (FaceCovariateName), q of them
  Eigen::VectorXd          Mean;             ///< q, raw units
  Eigen::VectorXd          Scale;            ///< q, the training standard deviation, raw units
  Eigen::VectorXd          Minimum, Maximum; ///< q, the training range, raw units
  Eigen::MatrixXd          Covariance;       ///< Σ_z, q×q (standardised)
  Eigen::MatrixXd          ShapeCovariance;  ///< C = Cov(y, z), m×q
  /** The training subjects' standardised covariates (q×n, NaN where unknown), in the model's score order: the
   * conditional model's scores are their residuals. */
  Eigen::MatrixXd SubjectValues;
  /** The default ν, the better of the two designs on the phantom (Documentation/Covariates.md has the comparison). */
  static constexpr double DefaultNoiseVariance = 0.3;
  /** ν: the variance (standardised units) with which known covariates are taken as observed; 0 = exactly. */
  double NoiseVariance{ DefaultNoiseVariance };

  /** The smallest number of subjects with a value (and two different values) for a covariate to enter a model. */
  static constexpr unsigned MinimumNumberOfSubjects = 5;

  /** Estimates the model of `model`'s training subjects (its scores, in its subject order) and their covariates
   * (one entry per subject). Covariates with fewer than MinimumNumberOfSubjects values, or without variation, are
   * left out (GetNote says which and why). Throws one line when the counts differ or the model has no scores. */
  static FaceCovariateModel
  Estimate(const ShapeModel & model, const std::vector<FaceCovariateValues> & subjects);

  bool
  Has(const std::string & name) const;
  bool
  Empty() const
  {
    return Names.empty();
  }
  /** Why covariates were left out by Estimate (empty when none was). */
  const std::string &
  GetNote() const
  {
    return m_Note;
  }
  /** Throws one line when the model cannot belong to `model` (sizes, non-finite values, Σ_z not a correlation
   * matrix, an unknown or repeated name, ν < 0). */
  void
  Validate(const ShapeModel & model) const;
  /** Throws one line naming the covariates `known` gives that this model does not have (a model built without
   * them). */
  void
  RequireCovariates(const FaceCovariateValues & known) const;
  /** One line per known covariate outside the training range (empty when none): the prediction extrapolates the
   * linear relation. */
  std::vector<std::string>
  RangeWarnings(const FaceCovariateValues & known) const;
  /** The model's first `numberOfModes` modes (0 = all) conditioned on the known covariates: mean, modes, variances
   * (modes without variance left out) and the training subjects' scores in it; noise variance, representer,
   * landmarks and builder information as `model`'s. With nothing known: the truncated model itself. */
  ShapeModel::Pointer
  Condition(const ShapeModel & model, const FaceCovariateValues & known, IndexType numberOfModes = 0) const;

  /** The conditional model's mean for `known`, μ + U_k·C_S A⁻¹ z_S: what changes when only the values do (the modes
   * depend on which covariates are known, not on their values). */
  Eigen::VectorXd
  ConditionalMean(const ShapeModel & model, const FaceCovariateValues & known, IndexType numberOfModes = 0) const;

  /** Standardised value of covariate `index` (into Names). */
  double
  Standardise(Eigen::Index index, double value) const
  {
    return (value - Mean[index]) / Scale[index];
  }

private:
  /** The known covariates' standardised values, and their indices into Names; throws for one the model lacks. */
  Eigen::VectorXd
  KnownStandardised(const FaceCovariateValues & known, std::vector<Eigen::Index> & indices) const;

  std::string m_Note;
};

/** One line: the covariates, their means and ranges, ν. */
std::ostream &
operator<<(std::ostream & os, const FaceCovariateModel & model);
} // namespace cf

#endif
