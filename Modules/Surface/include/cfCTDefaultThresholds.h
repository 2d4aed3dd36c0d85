#ifndef cfCTDefaultThresholds_h
#define cfCTDefaultThresholds_h

namespace cf
{
/** The iso-values of bone and skin in a head CT (Hounsfield units) that every CranioFace stage uses unless told
 * otherwise: 300 HU lies between soft tissue and the thin bone of the orbits and the maxilla, −500 HU halfway
 * between air and soft tissue. For uncalibrated data CTThresholdsCalculator maps them through the histogram's
 * peaks. \ingroup CranioFaceSurface */
constexpr double DefaultBoneThresholdHU = 300.0;
constexpr double DefaultSkinThresholdHU = -500.0;
} // namespace cf

#endif
