#include "cfFacePredictionCalibration.h"

#include "cfFaceCovariates.h"
#include "cfMacro.h"

#include <cmath>
#include <ostream>

namespace cf
{
void
FacePredictionCalibration::Validate(const ShapeModel & model) const
{
  const ShapeRepresenter * representer = model.GetRepresenter();
  if (representer == nullptr)
  {
    cfThrowMacro("prediction calibration: set the model's parameters first");
  }
  representer->RequireSegment(TargetSegment);
  for (const auto & s : KnownSegments)
  {
    if (s == TargetSegment)
    {
      cfThrowMacro("prediction calibration: segment '" << s << "' is both known and the target");
    }
    representer->RequireSegment(s);
  }
  for (const auto & c : KnownCovariates)
  {
    FaceCovariateFromName(c);
  }
  if (!(std::isfinite(NoiseVariance) && NoiseVariance >= 0.0) ||
      !(std::isfinite(UncertaintyScale) && UncertaintyScale > 0.0) || !std::isfinite(MeanError) ||
      !(std::isfinite(SkullWarp.Smoothing) && SkullWarp.Smoothing >= 0.0) || NumberOfModes < 1 ||
      NumberOfModes > model.GetNumberOfModes())
  {
    cfThrowMacro("prediction calibration: σ² " << NoiseVariance << ", uncertainty scale " << UncertaintyScale
                                               << ", modes " << NumberOfModes << " of " << model.GetNumberOfModes()
                                               << ", skull warp smoothing " << SkullWarp.Smoothing
                                               << ": σ² ≥ 0, scale > 0, smoothing ≥ 0 and 1 ≤ modes ≤ the model's "
                                                  "are required");
  }
}

bool
FacePredictionCalibration::IsFor(const std::string & target, const std::vector<std::string> & known,
                                 IndexType numberOfModes, const SkullWarpSettings & skullWarp,
                                 const std::vector<std::string> & knownCovariates) const
{
  // The control points a prediction records are 0 without the warp; the smoothing matters only with it.
  const unsigned recorded = SkullWarp.Enabled ? SkullWarp.ControlPoints : 0u;
  const bool     sameWarp = recorded == (skullWarp.Enabled ? skullWarp.ControlPoints : 0u) &&
                        (!skullWarp.Enabled || SkullWarp.Smoothing == skullWarp.Smoothing);
  return TargetSegment == target && KnownSegments == known && NumberOfModes == numberOfModes && sameWarp &&
         KnownCovariates == knownCovariates;
}

std::ostream &
operator<<(std::ostream & os, const FacePredictionCalibration & c)
{
  os << c.TargetSegment << " from " << c.KnownSegments.size() << " segment(s)";
  for (size_t i = 0; i < c.KnownCovariates.size(); ++i)
  {
    os << (i ? ", " : " and ") << c.KnownCovariates[i];
  }
  return os << ", σ² " << c.NoiseVariance << ", uncertainty scale " << c.UncertaintyScale << ", " << c.NumberOfFolds
            << " folds, mean error " << c.MeanError << " mm, skull warp " << c.SkullWarp;
}
} // namespace cf
