#ifndef cfShapeModelEvaluation_h
#define cfShapeModelEvaluation_h

#include "cfCSVTable.h"
#include "cfFaceFromSkullReconstructor.h"
#include "cfPCAShapeModelEstimator.h"
#include "cfShapeModel.h"
#include "cfShapeSampleSet.h"

#include <string>
#include <vector>

namespace cf
{
/** \defgroup CranioFaceShapeModelEvaluation Shape-model evaluation
 * Model metrics as commonly defined (compactness, generalisation, specificity), the paper's reconstruction
 * error against the number of modes (Fig. 6) and leave-one-out face prediction per subject and region
 * (Fig. 7) with the per-vertex mean error (Fig. 8). Distances are Euclidean per vertex in mm, averaged over the
 * vertices that are valid (and modelled); every function returns a CSVTable.
 * \ingroup CranioFacePrediction
 */

/** Re-expresses samples on another representer with the same segment names (e.g. a minimal-fitting-volume
 * model's subset): each target point is read from the source point with the same template id; points that
 * the source lacks are marked invalid. \ingroup CranioFaceShapeModelEvaluation */
ShapeSampleSet::Pointer
MapSamplesToRepresenter(const ShapeSampleSet & samples, const ShapeRepresenter * target);

/** Columns modes, variance, cumulative_fraction (of the total variance Σvar + σ²·d).
 * \ingroup CranioFaceShapeModelEvaluation */
CSVTable
ComputeCompactness(const ShapeModel & model);

/** Paper Fig. 6: each subject is reconstructed from all its valid points with k = 0..K modes (least squares)
 * and the error measured on `segment` (empty: all). Columns modes, mean_error_mm, max_error_mm.
 * \ingroup CranioFaceShapeModelEvaluation */
CSVTable
ComputeReconstructionErrorVersusModes(const ShapeModel & model, const ShapeSampleSet & samples,
                                      const std::string & segment = "", unsigned maximumModes = 0);

/** Generalisation: for each subject, a model from the others (`estimator`'s settings) reconstructs it from its
 * valid points with k = 1..K modes; the error is measured on its valid points of `segment` that the model
 * covers, restricted to `evaluationMask` (over the samples' points; empty = all), e.g. the region every subject
 * covers or the part some subjects miss. Columns modes, mean_error_mm, sd_error_mm, coverage (fraction of the
 * valid evaluated segment points the model covers; a model covering none of them gives NaN errors).
 * \ingroup CranioFaceShapeModelEvaluation */
CSVTable
ComputeGeneralization(const ShapeSampleSet & samples, PCAShapeModelEstimator * estimator,
                      const std::string & segment = "", unsigned maximumModes = 0,
                      const ShapeRepresenter::ValidityType & evaluationMask = ShapeRepresenter::ValidityType());

/** The random model shapes ComputeSpecificity draws by default. */
constexpr unsigned DefaultSpecificitySamples = 100;

/** Specificity: mean distance of `numberOfSamples` random model shapes (k modes) to the closest training shape,
 * on `segment`, for k = 1..K. Columns modes, mean_error_mm, sd_error_mm. Deterministic for a seed.
 * \ingroup CranioFaceShapeModelEvaluation */
CSVTable
ComputeSpecificity(const ShapeModel & model, const ShapeSampleSet & samples, const std::string & segment = "",
                   unsigned maximumModes = 0, unsigned numberOfSamples = DefaultSpecificitySamples, unsigned seed = 1);

/** Face prediction results: one row per subject and a per-vertex summary. */
struct FacePredictionEvaluation
{
  /** subject, mean_error_mm, max_error_mm, one mean_error_<region> column per region label, within_2sd
   * (fraction of target vertices with |n·e| ≤ 2·PredictedStd; empty when no std), mean_predicted_std_mm,
   * mahalanobis, outside_model, noise_variance. */
  CSVTable PerSubject;
  /** One row: the means over subjects of PerSubject's numeric columns. */
  CSVTable Summary;
  /** The target template with point data "MeanError" (mean over subjects, mm) and, when available,
   * "MeanPredictedStd" (Fig. 8). */
  TriangleMesh::Pointer ErrorMesh;
};

/** Predicts the target segment of every subject with `model` (the subjects may be the training ones: the error on
 * training subjects). `reconstructor` carries the method and settings, and the model's calibration when it has one
 * (FaceFromSkullReconstructor::SetCalibration). \ingroup CranioFaceShapeModelEvaluation */
FacePredictionEvaluation
EvaluateFacePrediction(const ShapeModel & model, const ShapeSampleSet & samples,
                       FaceFromSkullReconstructor * reconstructor);

/** Leave-one-out face prediction (paper Fig. 7): for each subject a model from the others (`estimator`), then
 * the prediction of its target segment from its known segments (`reconstructor`). The subjects must already be
 * aligned (GeneralizedProcrustesFilter on the whole cohort, as in the paper). `calibrationFolds` > 0: each
 * left-out model is calibrated as BuildCraniofacialModel calibrates a model (FacePredictionCalibrator on the other
 * subjects, that many folds), so that a posterior with the default σ² selection is evaluated as it is used; with 0,
 * the left-out models have no calibration. `reconstructor` is left with the last left-out model and its calibration.
 * \ingroup CranioFaceShapeModelEvaluation */
FacePredictionEvaluation
EvaluateLeaveOneOutFacePrediction(const ShapeSampleSet & samples, PCAShapeModelEstimator * estimator,
                                  FaceFromSkullReconstructor * reconstructor, unsigned calibrationFolds = 0);
/** The same with the subjects' covariates (in the samples' order): each left-out model gets the FaceCovariateModel
 * of the others (of `covariateDesign`) and, with `calibrationFolds` > 0, a calibration for every set in
 * `covariateSets` (from the same folds); each subject's face is then predicted once per set, given the covariates
 * of the set it has: one evaluation per set, in that order (an empty set: the skull alone). \ingroup
 * CranioFaceShapeModelEvaluation */
std::vector<FacePredictionEvaluation>
EvaluateLeaveOneOutFacePrediction(const ShapeSampleSet & samples, const std::vector<FaceCovariateValues> & covariates,
                                  const std::vector<std::vector<std::string>> & covariateSets,
                                  PCAShapeModelEstimator * estimator, FaceFromSkullReconstructor * reconstructor,
                                  unsigned calibrationFolds = 0, const FaceCovariateDesign & covariateDesign = {});
/** The covariate sets a leave-one-out evaluation reports: the skull alone, each covariate of `available` alone and,
 * when there are several, all of them together (FaceCovariateName order). \ingroup CranioFaceShapeModelEvaluation */
std::vector<std::vector<std::string>>
EvaluatedCovariateSets(const std::vector<std::string> & available);
/** One row per covariate set (given: the names joined by '+', "skull only" for the empty set): the columns of the
 * evaluations' summaries, with change_vs_skull_only (relative change of mean_error_mm against the first set, which
 * must be the empty one). \ingroup CranioFaceShapeModelEvaluation */
CSVTable
CovariateEvaluationTable(const std::vector<std::vector<std::string>> & sets,
                         const std::vector<FacePredictionEvaluation> & evaluations);
} // namespace cf

#endif
