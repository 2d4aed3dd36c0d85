#ifndef cfFacePredictionCalibrationHDF5IO_h
#define cfFacePredictionCalibrationHDF5IO_h

#include "cfFaceCovariateModel.h"
#include "cfFacePredictionCalibration.h"

#include <optional>
#include <string>

namespace cf
{
/** \class FacePredictionCalibrationHDF5IO
 * \brief Reads and writes a model file (ShapeModelHDF5IO's statismo layout) together with the face prediction's
 * calibration, which this module keeps in the file's group /cranioface/prediction (other tools ignore it).
 *
 * The group holds targetSegment and knownSegments (strings, the known segments newline-separated), numberOfModes
 * and numberOfFolds (32-bit integers), noiseVariance, uncertaintyScale, meanError, leastSquaresMeanError and
 * fractionWithin2Sd (doubles), skullWarpControlPoints (32-bit integer, 0 without the warp) and skullWarpSmoothing
 * (double). Files written before the skull warp lack the last two and load as calibrated without it. The group is
 * written into ShapeModelHDF5IO's temporary file before its rename, so the model and its calibration appear
 * together or not at all.
 *
 * A model built with covariates also holds the calibrations of predictions given them, one subgroup each of
 * /cranioface/prediction/givenCovariates named by the covariates joined by '+' ("sex+bmi"), with the same datasets
 * plus knownCovariates (newline-separated), and its FaceCovariateModel in the group /cranioface/covariates: names
 * (newline-separated), mean, scale, minimum, maximum (q), covariance (q×q), shapeCovariance (modes×q), subjectValues
 * (q×subjects, NaN where unknown), noiseVariance.
 * \ingroup CranioFacePrediction
 */
class FacePredictionCalibrationHDF5IO
{
public:
  /** Everything face prediction keeps beside the model. */
  struct Contents
  {
    /** The skull-only calibration first (when there is any), then those given covariates. */
    std::vector<FacePredictionCalibration> Calibrations;
    std::optional<FaceCovariateModel>      Covariates;
  };
  /** Writes `model` with `contents` (each checked against the model first). Throws naming the file on failure (or
   * when calibrations given covariates come without the skull-only one first); never leaves a partial file. */
  static void
  Write(const ShapeModel * model, const Contents & contents, const std::string & fileName);
  /** Reads a skull–face model file with its calibrations and covariate model; throws as Read below. */
  static ShapeModel::Pointer
  Read(const std::string & fileName, Contents & contents);
  static ShapeModel::Pointer
  ReadAnyModel(const std::string & fileName, Contents & contents);

  /** Writes `model` and, when given, its calibration (checked against the model first). Throws naming the file on
   * failure; never leaves a partial file at `fileName`. */
  static void
  Write(const ShapeModel * model, const std::optional<FacePredictionCalibration> & calibration,
        const std::string & fileName);
  /** Reads a skull–face model file; `calibration` receives its calibration, or std::nullopt when the file has none.
   * Throws one line naming the file when the model or the calibration is malformed or does not fit the model, or
   * when the model is of line meshes (a statismo contour model; ShapeModelHDF5IO::Read reads those). */
  static ShapeModel::Pointer
  Read(const std::string & fileName, std::optional<FacePredictionCalibration> & calibration);
  /** Like Read, for a generic use of any model (a viewer): line-mesh models are read too (without calibration: the
   * prediction is never calibrated on them). */
  static ShapeModel::Pointer
  ReadAnyModel(const std::string & fileName, std::optional<FacePredictionCalibration> & calibration);

  FacePredictionCalibrationHDF5IO() = delete;
};
} // namespace cf

#endif
