#include "cfIsoSurfaceMeshFilter.h"
#include "cfMeshMeasures.h"
#include "cfSurfaceTestUtilities.h"

#include "itkCommand.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>

namespace
{
using FloatImage = itk::Image<float, 3>;
using ShortImage = itk::Image<short, 3>;

constexpr double Pi = 3.14159265358979323846;

// Signed distance to a sphere, positive inside: linear interpolation reproduces its zero set to second
// order, which is what lets the test demand 0.02 voxel.
struct Sphere
{
  double cx{ 3.0 }, cy{ -7.0 }, cz{ 11.0 }, r{ 14.0 };
  double
  operator()(const FloatImage::PointType & p) const
  {
    return r - std::sqrt((p[0] - cx) * (p[0] - cx) + (p[1] - cy) * (p[1] - cy) + (p[2] - cz) * (p[2] - cz));
  }
};

// An ellipsoid (semi-axes 18, 13, 10 mm, tilted) as a scaled implicit function, positive inside.
double
Ellipsoid(const FloatImage::PointType & p)
{
  const double x = p[0] - 2.0, y = p[1] + 1.0, z = p[2] - 4.0;
  // rotate by 20 degrees about z so that the object is not aligned with any grid
  const double c = std::cos(0.35), s = std::sin(0.35);
  const double u = c * x + s * y, v = -s * x + c * y;
  return 12.0 * (1.0 - std::sqrt(u * u / (18.0 * 18.0) + v * v / (13.0 * 13.0) + z * z / (10.0 * 10.0)));
}

FloatImage::DirectionType
Identity()
{
  FloatImage::DirectionType d;
  d.SetIdentity();
  return d;
}

cf::TriangleMesh::Pointer
Contour(const FloatImage * image, double iso)
{
  auto filter = cf::IsoSurfaceMeshFilter<FloatImage>::New();
  filter->SetInput(image);
  filter->SetIsoValue(iso);
  filter->Update();
  return filter->GetOutput();
}

// Covers [-30, 30] mm around the ellipsoid's centre with a grid of the given direction, so that every
// orientation samples the same physical object.
FloatImage::Pointer
EllipsoidVolume(const FloatImage::DirectionType & direction, double spacing = 0.8)
{
  FloatImage::SizeType    size = { { 76, 76, 76 } };
  FloatImage::SpacingType sp;
  sp.Fill(spacing);
  // centre of the grid at the ellipsoid's centre whatever the direction
  FloatImage::PointType centre;
  centre[0] = 2.0;
  centre[1] = -1.0;
  centre[2] = 4.0;
  FloatImage::PointType origin;
  for (unsigned r = 0; r < 3; ++r)
  {
    origin[r] = centre[r];
    for (unsigned c = 0; c < 3; ++c)
    {
      origin[r] -= direction(r, c) * sp[c] * 0.5 * (size[c] - 1);
    }
  }
  return cf::test::SampleField<FloatImage>(size, sp, origin, direction, Ellipsoid);
}
} // namespace

TEST(IsoSurfaceMeshFilter, SphereVerticesAndVolumeMatchTheAnalyticSurface)
{
  FloatImage::SizeType    size = { { 40, 36, 44 } };
  FloatImage::SpacingType spacing;
  spacing[0] = 0.9;
  spacing[1] = 1.1;
  spacing[2] = 0.8;
  FloatImage::PointType origin;
  origin[0] = 3.0 - 0.5 * 39 * 0.9 + 0.13;
  origin[1] = -7.0 - 0.5 * 35 * 1.1 - 0.21;
  origin[2] = 11.0 - 0.5 * 43 * 0.8 + 0.05;
  const Sphere sphere;
  auto         image = cf::test::SampleField<FloatImage>(size, spacing, origin, Identity(), sphere);
  auto         mesh = Contour(image, 0.0);

  ASSERT_GT(mesh->GetNumberOfPoints(), 1000);
  const double voxel = 0.8; // the smallest spacing
  double       worst = 0.0;
  for (Eigen::Index i = 0; i < mesh->GetNumberOfPoints(); ++i)
  {
    FloatImage::PointType p;
    for (unsigned d = 0; d < 3; ++d)
    {
      p[d] = mesh->GetPoints()(i, d);
    }
    worst = std::max(worst, std::abs(sphere(p)));
  }
  EXPECT_LT(worst, 0.02 * voxel) << "largest vertex distance to the analytic sphere, mm";

  const double analytic = 4.0 / 3.0 * Pi * std::pow(sphere.r, 3);
  const double volume = cf::ComputeEnclosedVolume(*mesh);
  std::cout << "sphere: worst vertex error " << worst / voxel << " voxel, volume ratio " << volume / analytic << '\n';
  EXPECT_NEAR(volume / analytic, 1.0, 0.005) << "enclosed " << volume << " mm3, analytic " << analytic;
}

TEST(IsoSurfaceMeshFilter, ClosedManifoldWithOutwardNormalsAndNoDuplicates)
{
  auto       mesh = Contour(EllipsoidVolume(Identity()), 0.0);
  const auto topology = cf::ComputeEdgeTopology(*mesh);
  EXPECT_TRUE(topology.IsClosedManifold())
    << topology.BoundaryEdges << " boundary, " << topology.NonManifoldEdges << " non-manifold edges";
  EXPECT_EQ(topology.InconsistentEdges, 0);
  EXPECT_EQ(cf::CountDuplicatePoints(*mesh, 1e-6), 0);
  EXPECT_GT(cf::ComputeEnclosedVolume(*mesh), 0.0);

  // Outward: every vertex normal points away from the centre of this convex object.
  const auto   normals = cf::ComputeVertexNormals(*mesh);
  Eigen::Index inward = 0;
  for (Eigen::Index i = 0; i < mesh->GetNumberOfPoints(); ++i)
  {
    const Eigen::RowVector3d radial = mesh->GetPoints().row(i) - Eigen::RowVector3d(2.0, -1.0, 4.0);
    inward += normals.row(i).dot(radial) <= 0;
  }
  EXPECT_EQ(inward, 0);
}

TEST(IsoSurfaceMeshFilter, ObliqueAndMirroredScansGiveTheSamePhysicalSurface)
{
  auto axial = Contour(EllipsoidVolume(Identity()), 0.0);

  // Rotation by 50 degrees about an axis that is aligned with nothing.
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.87, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  FloatImage::DirectionType oblique;
  for (unsigned i = 0; i < 3; ++i)
  {
    for (unsigned j = 0; j < 3; ++j)
    {
      oblique(i, j) = r(i, j);
    }
  }
  auto         obliqueMesh = Contour(EllipsoidVolume(oblique), 0.0);
  const double hausdorff = cf::test::HausdorffDistance(*axial, *obliqueMesh);
  std::cout << "axial vs oblique Hausdorff " << hausdorff << " mm\n";
  EXPECT_LT(hausdorff, 0.05);
  EXPECT_GT(cf::ComputeEnclosedVolume(*obliqueMesh), 0.0);

  // det(direction) = -1 (one axis flipped, as between LPS and a left-handed scanner frame).
  FloatImage::DirectionType mirrored = oblique;
  for (unsigned r = 0; r < 3; ++r)
  {
    mirrored(r, 1) = -mirrored(r, 1);
  }
  auto mirroredMesh = Contour(EllipsoidVolume(mirrored), 0.0);
  EXPECT_LT(cf::test::HausdorffDistance(*axial, *mirroredMesh), 0.05);
  EXPECT_GT(cf::ComputeEnclosedVolume(*mirroredMesh), 0.0) << "normals must stay outward when det(direction) < 0";
  EXPECT_NEAR(cf::ComputeEnclosedVolume(*mirroredMesh) / cf::ComputeEnclosedVolume(*axial), 1.0, 0.005);
}

TEST(IsoSurfaceMeshFilter, HonoursABufferedRegionThatDoesNotStartAtZero)
{
  // A short image whose region starts at index (5, -3, 2): the surface must still land where the
  // physical field puts it.
  auto                  image = ShortImage::New();
  ShortImage::IndexType start = { { 5, -3, 2 } };
  ShortImage::SizeType  size = { { 30, 30, 30 } };
  image->SetRegions(ShortImage::RegionType(start, size));
  image->Allocate();
  const Sphere sphere{ 20.0, 12.0, 17.0, 9.0 };
  for (itk::ImageRegionIteratorWithIndex<ShortImage> it(image, image->GetBufferedRegion()); !it.IsAtEnd(); ++it)
  {
    ShortImage::PointType p;
    image->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    FloatImage::PointType q;
    q.CastFrom(p);
    it.Set(static_cast<short>(std::lround(100.0 * sphere(q))));
  }
  auto filter = cf::IsoSurfaceMeshFilter<ShortImage>::New();
  filter->SetInput(image);
  filter->SetIsoValue(0.5);
  filter->Update();
  const auto b = filter->GetOutput()->GetBounds();
  EXPECT_NEAR(0.5 * (b[0] + b[1]), 20.0, 0.05);
  EXPECT_NEAR(0.5 * (b[2] + b[3]), 12.0, 0.05);
  EXPECT_NEAR(0.5 * (b[4] + b[5]), 17.0, 0.05);
  EXPECT_NEAR(b[1] - b[0], 18.0, 0.1);
}

TEST(IsoSurfaceMeshFilter, ValueOutsideTheDataGivesAnEmptyMeshAndBadInputThrows)
{
  auto image = EllipsoidVolume(Identity(), 1.0);
  EXPECT_EQ(Contour(image, 1.0e6)->GetNumberOfPoints(), 0);

  auto filter = cf::IsoSurfaceMeshFilter<FloatImage>::New();
  filter->SetInput(image);
  filter->SetInputName("head.nrrd");
  filter->SetIsoValue(std::nan(""));
  try
  {
    filter->Update();
    FAIL() << "a NaN iso-value must be rejected";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_EQ(std::string(e.GetDescription()), "head.nrrd: the iso-value is not a finite number");
  }

  auto flat = FloatImage::New();
  flat->SetRegions(FloatImage::SizeType{ { 10, 10, 1 } });
  flat->Allocate(true);
  auto flatFilter = cf::IsoSurfaceMeshFilter<FloatImage>::New();
  flatFilter->SetInput(flat);
  EXPECT_THROW(flatFilter->Update(), itk::ExceptionObject);
}

TEST(IsoSurfaceMeshFilter, ReportsProgressAndRunsOnlyWhenSomethingChanged)
{
  auto image = EllipsoidVolume(Identity(), 1.0);
  auto filter = cf::IsoSurfaceMeshFilter<FloatImage>::New();
  auto starts = cf::test::CountEvents(filter, itk::StartEvent());
  auto progress = cf::test::CountEvents(filter, itk::ProgressEvent());
  filter->SetInput(image);
  filter->SetIsoValue(0.0);
  filter->Update();
  filter->Update();
  EXPECT_EQ(starts->Count, 1);
  EXPECT_DOUBLE_EQ(progress->LastProgress, 1.0);
  EXPECT_GT(progress->Count, 2);
  filter->SetIsoValue(0.0); // same value: not a modification
  filter->Update();
  EXPECT_EQ(starts->Count, 1);
  filter->SetIsoValue(2.0);
  filter->Update();
  EXPECT_EQ(starts->Count, 2);
  EXPECT_LT(cf::ComputeEnclosedVolume(*filter->GetOutput()), 4.0 / 3.0 * Pi * 18 * 13 * 10);
}
