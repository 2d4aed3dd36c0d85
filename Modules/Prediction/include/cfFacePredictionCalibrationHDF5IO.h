#ifndef cfFacePredictionCalibrationHDF5IO_h
#define cfFacePredictionCalibrationHDF5IO_h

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
 * \ingroup CranioFacePrediction
 */
class FacePredictionCalibrationHDF5IO
{
public:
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
