#ifndef cfHeadPhantomLatentModel_h
#define cfHeadPhantomLatentModel_h

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace cf
{
/** \class HeadPhantomLatentModel
 * \brief The documented latent Gaussian factors from which every phantom subject is drawn.
 *
 * A subject is a vector z of NumberOfFactors independent standard normal values (clamped to ±3 so that the
 * subject map stays a diffeomorphism). Factors [0, NumberOfSkullFactors) shape the skull (and, through the
 * subject map, the face that follows it); factors [NumberOfSkullFactors, NumberOfFactors) act on the soft
 * tissue only and are independent of the skull: they are what makes face-from-skull prediction have a
 * non-zero limit (see HeadPhantomOracle). GetFactors() lists name, meaning and scale of each.
 *
 * Sampling is counter-based: Sample(seed, index) is a pure function of its arguments.
 * \ingroup CranioFacePhantom
 */
class HeadPhantomLatentModel
{
public:
  using VectorType = Eigen::VectorXd;

  struct Factor
  {
    std::string Name;
    std::string Description; ///< what one standard deviation does
    bool        Skull;       ///< true: visible in the skull; false: soft tissue only
  };

  static constexpr unsigned int NumberOfResidualCenters = 10;
  static constexpr unsigned int NumberOfSkullFactors = 13 + 3 * NumberOfResidualCenters;
  static constexpr unsigned int NumberOfFaceFactors = 7;
  static constexpr unsigned int NumberOfFactors = NumberOfSkullFactors + NumberOfFaceFactors;
  static constexpr double       ClampValue = 3.0;

  /** Names of the first factors (the residual factors are residual<k><x|y|z>). */
  enum : unsigned int
  {
    Size = 0,
    Sex,
    CranialBreadth,
    CranialLength,
    VaultHeight,
    FacialHeight,
    FacialWidth,
    Prognathism,
    OrbitSize,
    ApertureSize,
    JawWidth,
    ChinProjection,
    MouthOpening,
    FirstResidual,
    BodyMass = NumberOfSkullFactors,
    NoseProjection,
    NoseWidth,
    NoseDroop,
    LipFullness,
    CheekFullness,
    ChinSoftTissue
  };

  static const std::vector<Factor> &
  GetFactors();

  /** Index of a factor by name; throws naming the factor when unknown. */
  static unsigned int
  GetFactorIndex(const std::string & name);

  /** The latent vector of subject `index` of the cohort `seed`. */
  static VectorType
  Sample(std::uint64_t seed, std::uint64_t index);

  /** Fresh draws of the face (soft-tissue) factors only, keyed by (seed, index, draw). */
  static VectorType
  SampleFaceFactors(std::uint64_t seed, std::uint64_t index, std::uint64_t draw);

  /** The mean subject (all zeros, sex neutral). */
  static VectorType
  Mean()
  {
    return VectorType::Zero(NumberOfFactors);
  }

  /** Throws naming the problem when z has the wrong size or non-finite entries; clamps to ±ClampValue. */
  static VectorType
  Validate(const VectorType & z);
};
} // namespace cf

#endif
