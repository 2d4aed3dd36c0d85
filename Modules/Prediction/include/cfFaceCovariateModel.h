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
/** \brief How the covariates enter a FaceCovariateModel: the settings BuildCraniofacialModel, the calibration and the
 * evaluation pass on together. Documentation/Covariates.md compares the choices on the phantom. */
struct FaceCovariateDesign
{
  /** The default ν (Documentation/Covariates.md has the comparison that chose it). */
  static constexpr double DefaultNoiseVariance = 0.3;
  /** 1: every covariate linearly. Degree 2 (the squares of age and BMI as terms of their own) was no better at
   * n = 100 and worse at n = 30 on the phantom (Documentation/Covariates.md). */
  static constexpr unsigned DefaultDegree = 1;
  static constexpr unsigned MaximumDegree = 2;
  /** ν fixed (NoiseVariance) unless asked to choose it (Documentation/Covariates.md compares the two). */
  static constexpr bool DefaultChooseNoiseVariance = false;
  /** ν: the variance (standardised units) with which known covariates are taken as observed; 0 = exactly. With
   * ChooseNoiseVariance, the value used where no cross-validation can choose (a model built without calibration). */
  double NoiseVariance{ DefaultNoiseVariance };
  /** The ν a calibration chooses from: exact conditioning, and shrinking the covariates' effects more and more. */
  static std::vector<double>
  NoiseVarianceCandidates()
  {
    return { 0.0, 0.1, 0.3, 1.0 };
  }
  /** 1: every covariate linearly; 2: the continuous ones (age, BMI) also by their square, when enough subjects have
   * them (FaceCovariateModel::MinimumNumberOfSubjectsForSquare). */
  unsigned Degree{ DefaultDegree };
  /** Whether the calibration (FacePredictionCalibrator) chooses ν among NoiseVarianceCandidates() by the
   * cross-validated face error given all the model's covariates; the chosen ν is the model's. */
  bool ChooseNoiseVariance{ DefaultChooseNoiseVariance };
};

/** \class FaceCovariateModel
 * \brief The joint Gaussian of a ShapeModel's coordinates and the subjects' covariates (sex, age, BMI), and the
 * model conditioned on known covariates.
 *
 * With y = Uᵀ(x − μ) the model's coordinates (Cov y = D²) and t the covariates' terms (each covariate standardised,
 * z = (c − mean) / scale, and with FaceCovariateDesign::Degree 2 the square of age's and BMI's z standardised again),
 * the model holds Σ_t = Cov t (p×p, p terms of q ≤ 3 covariates) and C = Cov(y, t) (m×p), estimated from the training
 * subjects (pairwise over the subjects that have each value, so that missing values are allowed). Knowing the
 * covariates of a subset S (all their terms t_S), the shape is again Gaussian: y | t_S ~ N(C_S A⁻¹ t_S, D² −
 * C_S A⁻¹ C_Sᵀ) with A = Σ_SS + ν I, i.e. a ShapeModel with the same representer, mean μ + U·C_S A⁻¹ t_S and the
 * eigenvectors of the conditional covariance as modes (Condition). Any face predictor works on it unchanged; unknown
 * covariates are marginalised. ν = 0 conditions exactly: the same estimator as regressing the shape on the terms
 * (a linear or quadratic regression on the covariates) and modelling the residual by PCA. ν > 0 treats the
 * covariates as observed with noise, as appending them (weighted) to the shape vector of one joint PCA does;
 * Documentation/Covariates.md derives both and compares them. Written to and read from the model file (group
 * /cranioface/covariates) by FacePredictionCalibrationHDF5IO. \ingroup CranioFacePrediction
 */
struct FaceCovariateModel
{
  using IndexType = ShapeModel::IndexType;

  /** One term of the model: a covariate's standardised value z (Power 1), or its square standardised again (Power
   * 2: (z² − Mean) / Scale, continued along its tangent outside the training range so that it extrapolates
   * linearly). */
  struct Term
  {
    Eigen::Index Covariate{ 0 }; ///< index into Names
    unsigned     Power{ 1 };
    double       Mean{ 0.0 }, Scale{ 1.0 }; ///< of z^Power over the training subjects (0 and 1 for Power 1)
  };

  std::vector<std::string> Names;            ///< the covariates the model has (FaceCovariateName), q of them
  Eigen::VectorXd          Mean;             ///< q, raw units
  Eigen::VectorXd          Scale;            ///< q, the training standard deviation, raw units
  Eigen::VectorXd          Minimum, Maximum; ///< q, the training range, raw units
  std::vector<Term>        Terms;            ///< p ≥ q: the linear terms of the q covariates first, in Names' order
  Eigen::MatrixXd          Covariance;       ///< Σ_t, p×p (a correlation matrix)
  Eigen::MatrixXd          ShapeCovariance;  ///< C = Cov(y, t), m×p
  /** The training subjects' terms (p×n, NaN where unknown), in the model's score order: the conditional model's
   * scores are their residuals. */
  Eigen::MatrixXd SubjectValues;
  /** ν: the variance (standardised units) with which known covariates' terms are taken as observed; 0 = exactly. */
  double NoiseVariance{ FaceCovariateDesign::DefaultNoiseVariance };

  /** The smallest number of subjects with a value (and two different values) for a covariate to enter a model. */
  static constexpr unsigned MinimumNumberOfSubjects = 5;
  /** The smallest number of subjects with a value for a covariate's square to enter a model of degree 2: fewer
   * estimate its curvature with more noise than it removes, and each term takes a direction out of few modes. */
  static constexpr unsigned MinimumNumberOfSubjectsForSquare = 20;

  /** Estimates the model of `model`'s training subjects (its scores, in its subject order) and their covariates
   * (one entry per subject), with the terms and ν of `design`. Covariates with fewer than MinimumNumberOfSubjects
   * values, or without variation, are left out (GetNote says which and why). Throws one line when the counts differ,
   * the model has no scores or the design is impossible. */
  static FaceCovariateModel
  Estimate(const ShapeModel & model, const std::vector<FaceCovariateValues> & subjects,
           const FaceCovariateDesign & design = {});
  /** The polynomial degree of the model's terms (1 or 2). */
  unsigned
  GetDegree() const;
  /** The linear terms of Names, one per covariate: the terms of a model file written before terms were stored. */
  static std::vector<Term>
  LinearTerms(Eigen::Index numberOfCovariates);

  bool
  Has(const std::string & name) const;
  bool
  Empty() const
  {
    return Names.empty();
  }
  /** Why covariates, or the squares a degree-2 design asked for, were left out by Estimate (empty when none was). */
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
   * relation linearly. */
  std::vector<std::string>
  RangeWarnings(const FaceCovariateValues & known) const;
  /** The modes of the conditional covariance, as combinations of the model's first k modes: the conditional model's
   * basis is U_k·Rotation, without forming it (a predictor that works in the model's coordinates keeps the model's
   * basis and applies the k×K rotation). */
  struct ConditionalModes
  {
    Eigen::MatrixXd Rotation; ///< k×K, orthonormal columns: the K modes with variance, by decreasing variance
    Eigen::VectorXd Variance; ///< K
    /** K×n: each training subject's coordinates relative to its own conditional mean (given those of the known
     * covariates it has), in the model's subject order; empty when the model has no scores. */
    Eigen::MatrixXd TrainingCoordinates;
    std::string     Given; ///< the known covariates and their values, e.g. "sex=1,age=40"
  };
  /** The conditional modes of the model's first `numberOfModes` modes (0 = all) given the known covariates. With
   * nothing known: the model's own modes (identity rotation). */
  ConditionalModes
  ConditionModes(const ShapeModel & model, const FaceCovariateValues & known, IndexType numberOfModes = 0) const;
  /** The model's first `numberOfModes` modes (0 = all) conditioned on the known covariates, as a ShapeModel: mean
   * (ConditionalMean), basis U_k·Rotation, variances and the training subjects' scores of ConditionModes; noise
   * variance, representer, landmarks and builder information as `model`'s. With nothing known: the truncated model
   * itself. */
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
  /** The value of term `term` for covariate value `value` (raw units). */
  double
  TermValue(const Term & term, double value) const;

private:
  /** The terms of the known covariates: their values, and their indices into Terms; throws for a covariate the model
   * lacks. */
  Eigen::VectorXd
  KnownTerms(const FaceCovariateValues & known, std::vector<Eigen::Index> & indices) const;
  /** The shift of the first `modes` coordinates given `known`, C_S A⁻¹ t_S (zero when nothing is known; S: the
   * known terms), and the covariance it removes, C_S A⁻¹ C_Sᵀ, when `removed` is given. */
  Eigen::VectorXd
  ModeShift(const FaceCovariateValues & known, IndexType modes, std::vector<Eigen::Index> & S,
            Eigen::MatrixXd * removed) const;

  std::string m_Note;
};

/** One line: the covariates, their means and ranges, ν. */
std::ostream &
operator<<(std::ostream & os, const FaceCovariateModel & model);
} // namespace cf

#endif
