#include "cfDecimateMeshFilter.h"
#include "cfMeshConnectivityFilter.h"
#include "cfMeshMeasures.h"
#include "cfPlaneClipMeshFilter.h"
#include "cfSurfaceTestUtilities.h"
#include "cfWindowedSincSmoothMeshFilter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace
{
using FloatImage = itk::Image<float, 3>;
constexpr double Pi = 3.14159265358979323846;

// Two balls (radius 12 mm at x = -15 and 5 mm at x = +15) in one volume, with optional noise in the field.
cf::TriangleMesh::Pointer
TwoBalls(double noise = 0.0, double spacing = 1.0)
{
  const auto                       n = static_cast<itk::SizeValueType>(std::lround(70.0 / spacing));
  FloatImage::SizeType             size = { { n,
                                              static_cast<itk::SizeValueType>(std::lround(40.0 / spacing)),
                                              static_cast<itk::SizeValueType>(std::lround(40.0 / spacing)) } };
  std::mt19937                     rng(7);
  std::normal_distribution<double> gauss(0.0, noise);
  return cf::test::ZeroIsoSurfaceOfField<FloatImage>(
    size, spacing, { -35.0, -20.0, -20.0 }, [&](const FloatImage::PointType & p) {
      const double a = 12.0 - std::sqrt((p[0] + 15) * (p[0] + 15) + p[1] * p[1] + p[2] * p[2]);
      const double b = 5.0 - std::sqrt((p[0] - 15) * (p[0] - 15) + p[1] * p[1] + p[2] * p[2]);
      return std::max(a, b) + (noise > 0 ? gauss(rng) : 0.0);
    });
}

cf::TriangleMesh::Pointer
BigBall(double noise = 0.0, double spacing = 1.0)
{
  auto c = cf::MeshConnectivityFilter::New();
  c->SetInput(TwoBalls(noise, spacing));
  c->Update();
  return c->GetOutput();
}

// Spread of the distance from the big ball's centre: a measure of roughness.
double
RadiusStdDev(const cf::TriangleMesh & mesh)
{
  const Eigen::RowVector3d c(-15.0, 0.0, 0.0);
  const Eigen::VectorXd    r = (mesh.GetPoints().rowwise() - c).rowwise().norm();
  return std::sqrt((r.array() - r.mean()).square().mean());
}
} // namespace

TEST(MeshConnectivityFilter, KeepsTheLargestOrEveryComponentAboveASize)
{
  auto both = TwoBalls();
  auto largest = cf::MeshConnectivityFilter::New();
  largest->SetInput(both);
  largest->Update();
  EXPECT_EQ(largest->GetNumberOfComponents(), 2);
  const auto b = largest->GetOutput()->GetBounds();
  EXPECT_NEAR(b[0], -27.0, 0.1);
  EXPECT_NEAR(b[1], -3.0, 0.1);
  EXPECT_TRUE(cf::ComputeEdgeTopology(*largest->GetOutput()).IsClosedManifold());
  EXPECT_NEAR(cf::ComputeEnclosedVolume(*largest->GetOutput()), 4.0 / 3.0 * Pi * 12 * 12 * 12, 0.01 * 7238);

  auto above = cf::MeshConnectivityFilter::New();
  above->SetInput(both);
  above->SetMode(cf::MeshConnectivityFilter::ModeType::ComponentsAboveSize);
  above->SetMinimumNumberOfTriangles(10);
  above->Update();
  EXPECT_EQ(above->GetOutput()->GetNumberOfTriangles(), both->GetNumberOfTriangles());
  // Between the two sizes: only the big ball survives.
  above->SetMinimumNumberOfTriangles(largest->GetOutput()->GetNumberOfTriangles());
  above->Update();
  EXPECT_EQ(above->GetOutput()->GetNumberOfTriangles(), largest->GetOutput()->GetNumberOfTriangles());
}

TEST(MeshConnectivityFilter, EmptyInputNamesTheInput)
{
  auto c = cf::MeshConnectivityFilter::New();
  c->SetInput(cf::TriangleMesh::New());
  c->SetInputName("skin surface");
  try
  {
    c->Update();
    FAIL() << "an empty mesh must be rejected";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_EQ(std::string(e.GetDescription()).rfind("skin surface: empty mesh", 0), 0u) << e.GetDescription();
  }
}

TEST(WindowedSincSmoothMeshFilter, SmoothsWithoutShrinking)
{
  auto noisy = BigBall(0.25);
  auto smooth = cf::WindowedSincSmoothMeshFilter::New();
  smooth->SetInput(noisy);
  smooth->Update();
  const auto * out = smooth->GetOutput();
  EXPECT_EQ(out->GetNumberOfPoints(), noisy->GetNumberOfPoints());
  EXPECT_TRUE((out->GetTriangles().array() == noisy->GetTriangles().array()).all());
  // Light smoothing: the default settings about halve the radial noise (0.21 -> 0.11 mm here).
  EXPECT_LT(RadiusStdDev(*out), 0.6 * RadiusStdDev(*noisy)) << "smoothing must remove much of the noise";
  const double before = cf::ComputeEnclosedVolume(*noisy);
  const double after = cf::ComputeEnclosedVolume(*out);
  EXPECT_NEAR(after / before, 1.0, 0.005) << "windowed sinc must not shrink the surface";
}

TEST(DecimateMeshFilter, ReachesTheTargetVertexCountAndKeepsTheShape)
{
  auto ball = BigBall(0.0, 0.5);
  ASSERT_GT(ball->GetNumberOfPoints(), 5000);
  auto dec = cf::DecimateMeshFilter::New();
  dec->SetInput(ball);
  dec->SetTargetNumberOfPoints(1100);
  dec->Update();
  const auto * out = dec->GetOutput();
  EXPECT_NEAR(static_cast<double>(out->GetNumberOfPoints()), 1100.0, 0.02 * 1100);
  EXPECT_TRUE(cf::ComputeEdgeTopology(*out).IsClosedManifold());
  EXPECT_NEAR(cf::ComputeEnclosedVolume(*out) / cf::ComputeEnclosedVolume(*ball), 1.0, 0.01);
  EXPECT_LT(cf::test::MaxDistanceToSurface(*out, *ball), 0.2);

  dec->SetTargetNumberOfPoints(0);
  dec->Update();
  EXPECT_EQ(dec->GetOutput()->GetNumberOfPoints(), ball->GetNumberOfPoints());
}

TEST(PlaneClipMeshFilter, KeepsWhatLiesAboveThePlane)
{
  auto ball = BigBall();
  auto clip = cf::PlaneClipMeshFilter::New();
  clip->SetInput(ball);
  cf::PlaneClipMeshFilter::PointType o;
  o.Fill(0.0);
  o[2] = 3.0;
  clip->SetPlaneOrigin(o);
  clip->Update();
  const auto b = clip->GetOutput()->GetBounds();
  EXPECT_NEAR(b[4], 3.0, 1e-6);
  EXPECT_NEAR(b[5], 12.0, 0.1);
  // The cap above z = 3 of a 12 mm sphere: area 2·π·R·h.
  EXPECT_NEAR(cf::ComputeSurfaceArea(*clip->GetOutput()), 2 * Pi * 12 * 9, 0.01 * 2 * Pi * 12 * 9);

  cf::PlaneClipMeshFilter::VectorType zero;
  zero.Fill(0.0);
  clip->SetPlaneNormal(zero);
  EXPECT_THROW(clip->Update(), itk::ExceptionObject);
}
