#ifndef cfFacePredictionCalibration_h
#define cfFacePredictionCalibration_h

#include "cfShapeModel.h"
#include "cfSkullWarpSettings.h"

#include <iosfwd>
#include <string>
#include <vector>

namespace cf
{
/** \class FacePredictionCalibration
 * \brief How well the posterior face prediction of one ShapeModel generalises, measured by cross-validation on the
 * model's training meshes when it was built (FacePredictionCalibrator): the noise variance σ² the
 * FaceFromSkullReconstructor uses by default and the factor of its predicted covariance.
 *
 * Valid for the target, known segments, number of modes, skull warp and known covariates it names (IsFor). Stored
 * beside the model in the model file, group /cranioface/prediction (FacePredictionCalibrationHDF5IO). \ingroup
 * CranioFacePrediction
 */
struct FacePredictionCalibration
{
  using IndexType = ShapeModel::IndexType;

  std::string              TargetSegment;
  std::vector<std::string> KnownSegments;
  IndexType                NumberOfModes{ 0 };      ///< modes the predictions used
  double                   NoiseVariance{ 0.0 };    ///< σ² (mm², in the model's frame)
  double                   UncertaintyScale{ 1.0 }; ///< observed / predicted squared error along the normals
  unsigned                 NumberOfFolds{ 0 };
  double                   MeanError{ 0.0 };      ///< cross-validated mean face vertex error (mm)
  double            LeastSquaresMeanError{ 0.0 }; ///< the same for σ² = 0 (least squares; with the warp if used)
  double            FractionWithin2Sd{ 0.0 };     ///< cross-validated, after calibration, along the normals
  SkullWarpSettings SkullWarp{ SkullWarpSettings::Disabled() }; ///< the warp the predictions used
  /** The covariates the predictions were given (FaceCovariateName, in FaceCovariate order; empty = the skull alone).
   * A held-out subject without one of them was predicted without it, as a user who does not know it would be. */
  std::vector<std::string> KnownCovariates;

  /** Throws one line when the calibration cannot belong to `model`: a segment it does not have, the target among the
   * known segments, σ² < 0, a scale ≤ 0, a negative smoothing, non-finite values, or modes outside 1 … the model's. */
  void
  Validate(const ShapeModel & model) const;

  /** True when a prediction of `target` from `known` (the resolved list, ShapeRepresenter::GetKnownSegmentNames) with
   * `numberOfModes` modes and `skullWarp` may use this calibration: the same segments and modes, and the same warp
   * (both without it, or both with the same control points and smoothing), and the same known covariates. */
  bool
  IsFor(const std::string & target, const std::vector<std::string> & known, IndexType numberOfModes,
        const SkullWarpSettings & skullWarp, const std::vector<std::string> & knownCovariates = {}) const;
};

/** One line: target, segments, σ², scale, folds, mean error. */
std::ostream &
operator<<(std::ostream & os, const FacePredictionCalibration & calibration);
} // namespace cf

#endif
