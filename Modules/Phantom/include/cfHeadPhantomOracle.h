#ifndef cfHeadPhantomOracle_h
#define cfHeadPhantomOracle_h

#include "cfHeadPhantomGroundTruth.h"

#include <array>

namespace cf
{
/** \class HeadPhantomOracle
 * \brief The limit of face-from-skull prediction on the phantom: the conditional mean face given the skull.
 *
 * The skull determines every skull factor of the latent vector (and the sex); the face factors are
 * independent of it. The best prediction of the face from the skull in the mean-squared sense is therefore
 * E[face | skull] = E over the face factors (prior N(0, I)) of the face-template vertices, estimated by
 * Monte Carlo with `draws` samples (common random numbers keyed by `seed`, so results are reproducible).
 * The oracle error of a subject is the distance of its true face vertices from that conditional mean:
 * no method that sees only the skull can do better on average.
 * \ingroup CranioFacePhantom
 */
class HeadPhantomOracle
{
public:
  struct Result
  {
    TriangleMesh::PointArrayType            ConditionalMean; ///< face-template vertices (subject space)
    TriangleMesh::PointArrayType            TrueFace;
    Eigen::VectorXd                         VertexError; ///< mm per face-template vertex
    double                                  MeanError{ 0.0 };
    std::array<double, NumberOfFaceRegions> RegionError{}; ///< mean error per HeadPhantomFaceRegion
    std::array<long, NumberOfFaceRegions>   RegionCount{};
  };

  /** Throws when draws is zero. */
  static Result
  Estimate(const HeadPhantomSubject & subject, unsigned int draws = 32, std::uint64_t seed = 0);
};
} // namespace cf

#endif
