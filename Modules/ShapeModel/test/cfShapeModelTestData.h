#ifndef cfShapeModelTestData_h
#define cfShapeModelTestData_h

// Synthetic cohorts for the ShapeModel and Prediction tests and the CLI regression cohort (the library
// cfShapeModelTestData): template meshes (latitude–longitude patches of spheres) for "cranium", "mandible" and
// "face", and subjects drawn from a known linear Gaussian model, so that every statistic has a known truth.

#include "cfShapeModel.h"
#include "cfShapeSampleSet.h"

#include <Eigen/Core>

#include <random>

namespace cf
{
namespace test
{
/** A patch of a sphere: nu × nv grid between the given latitudes (radians), "Region" = latitude band (0..2). */
TriangleMesh::Pointer
MakeSpherePatch(int nu, int nv, double radius, const Eigen::Vector3d & center, double lat0, double lat1,
                double lon0 = 0.0, double lon1 = 6.283185307179586);

/** A representer with cranium (nu×nv points), mandible and face patches; `scale` multiplies the resolution. */
ShapeRepresenter::Pointer
MakeCraniofacialRepresenter(int resolution = 10);

/** A known linear Gaussian model: x = mean + W·z + ε, z ~ N(0, I_q), ε ~ N(0, noise²). */
struct GaussianShapeModel
{
  ShapeRepresenter::Pointer Representer;
  Eigen::VectorXd           Mean;
  Eigen::MatrixXd           W;
  double                    NoiseSD{ 0.0 };

  Eigen::VectorXd
  Draw(std::mt19937_64 & generator) const;
  /** n subjects as a sample set (all points valid). */
  ShapeSampleSet::Pointer
  DrawSamples(int n, std::mt19937_64 & generator) const;
};

/** A model whose q latent factors move every segment smoothly (low-frequency fields with decaying scales). */
GaussianShapeModel
MakeGaussianShapeModel(const ShapeRepresenter * representer, int q, double noiseSD, unsigned seed);

/** Latent factors shared by skull and face, skull-only factors (which do not predict the face) and face-only
 * factors (which nothing predicts): the cohort where least squares over many modes overfits. */
GaussianShapeModel
MakeSkullFaceModel(const ShapeRepresenter * rep, int shared, int skullOnly, int faceOnly, double noise, unsigned seed);

/** A line-mesh model like statismo's hand example: one segment "shape", a closed ellipse of `points` points
 * (2-point cells i → i+1, the last back to 0), two modes (x of point 0 with variance 4, y of point 1 with 1), σ² 0.01.
 */
ShapeModel::Pointer
MakeContourModel(int points = 40);

/** PCA of `samples` (no alignment): `modes` modes, or every mode with non-zero variance when 0. */
ShapeModel::Pointer
BuildModel(const ShapeSampleSet * samples, unsigned modes = 0);

/** Marks the points of `segment` above height z (the "vault") invalid in every second subject. */
void
RemoveVaultInHalf(ShapeSampleSet & samples, const std::string & segment, double z);

/** max |a − b| / max |b|. */
double
RelativeDifference(const Eigen::MatrixXd & a, const Eigen::MatrixXd & b);
} // namespace test
} // namespace cf

#endif
