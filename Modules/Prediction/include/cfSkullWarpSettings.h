#ifndef cfSkullWarpSettings_h
#define cfSkullWarpSettings_h

#include <iosfwd>

namespace cf
{
/** \class SkullWarpSettings
 * \brief The settings of the posterior face prediction's skull warp: a thin-plate spline on the model mean that
 * carries the part of a new skull's deviation the modes do not explain onto the face (FaceFromSkullReconstructor).
 *
 * The defaults here are the method's defaults for the reconstructor, the calibrator (FacePredictionCalibrator,
 * which records the settings it calibrated with), the evaluation and the model builder; the measurements behind
 * them are in Modules/Prediction/README.md.
 * \ingroup CranioFacePrediction
 */
struct SkullWarpSettings
{
  bool     Enabled{ true };      ///< the posterior only: LeastSquares stays the paper's method, without it
  unsigned ControlPoints{ 200 }; ///< farthest-point samples of the valid skull points (at least 10 are used)
  double   Smoothing{ 0.0 };     ///< λ (mm) on the spline's diagonal; 0 interpolates

  /** What a calibration made without the warp records (the model file's skullWarpControlPoints 0). */
  static SkullWarpSettings
  Disabled()
  {
    return { false, 0u, 0.0 };
  }
};

bool
operator==(const SkullWarpSettings & a, const SkullWarpSettings & b);
bool
operator!=(const SkullWarpSettings & a, const SkullWarpSettings & b);
/** "on (200 control points, smoothing 0)" or "off (…)", for PrintSelf. */
std::ostream &
operator<<(std::ostream & os, const SkullWarpSettings & settings);
} // namespace cf

#endif
