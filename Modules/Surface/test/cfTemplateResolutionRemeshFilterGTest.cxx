// TemplateResolutionRemeshFilter on the kind of surface it is for: a staircase iso-surface of a binary volume (a
// bumpy head-sized ellipsoid, 200k+ vertices) down to a template's resolution.
#include "cfDecimateMeshFilter.h"
#include "cfMeshMeasures.h"
#include "cfPlaneClipMeshFilter.h"
#include "cfSampleStatistics.h"
#include "cfSurfaceTestUtilities.h"
#include "cfTemplateResolutionRemeshFilter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>

namespace
{
using FloatImage = itk::Image<float, 3>;
using cf::test::SortedQuantile;

/** Inside of a bumpy ellipsoid (semi-axes 62, 48, 55 mm, bumps of ±5 %): the radius varies with direction. */
bool
InsideBumpyEllipsoid(double x, double y, double z)
{
  const double r = std::sqrt(x * x / (62.0 * 62.0) + y * y / (48.0 * 48.0) + z * z / (55.0 * 55.0));
  const double theta = std::atan2(y, x), phi = std::acos(std::clamp(z / std::max(1e-9, std::hypot(x, y, z)), -1., 1.));
  return r < 1.0 + 0.05 * std::sin(3.0 * theta) * std::sin(2.0 * phi);
}

/** The staircase iso-surface of a shape given by its inside, sampled as a binary volume over the bumpy ellipsoid's
 * box at 0.45 mm (no partial volume: terraces like a thresholded CT's). */
cf::TriangleMesh::Pointer
StaircaseSurface(const std::function<bool(double, double, double)> & inside)
{
  const double spacing = 0.45;
  const auto   n = [spacing](double extent) { return static_cast<itk::SizeValueType>(std::ceil(extent / spacing)); };
  FloatImage::SizeType size = { { n(140.0), n(110.0), n(124.0) } };
  return cf::test::ZeroIsoSurfaceOfField<FloatImage>(
    size, spacing, { -70.0, -55.0, -62.0 }, [&inside](const FloatImage::PointType & p) {
      return inside(p[0], p[1], p[2]) ? 1.0 : -1.0;
    });
}

/** The bumpy ellipsoid, 200k+ vertices. */
const cf::TriangleMesh::Pointer &
StaircaseHead()
{
  static const cf::TriangleMesh::Pointer mesh = StaircaseSurface(InsideBumpyEllipsoid);
  return mesh;
}

/** A skull-like shell: the bumpy ellipsoid minus a copy shrunk by 2.5 mm, open below z = -25 mm (one closed surface,
 * outer and inner sides joined at the rim). At template resolution its edges are longer than the shell is thick:
 * a decimation that ignores topology pinches the two sides together. */
const cf::TriangleMesh::Pointer &
StaircaseShell()
{
  static const cf::TriangleMesh::Pointer mesh = StaircaseSurface([](double x, double y, double z) {
    const double s = 1.0 - 2.5 / 50.0;
    return z > -25.0 && InsideBumpyEllipsoid(x, y, z) && !InsideBumpyEllipsoid(x / s, y / s, z / s);
  });
  return mesh;
}

/** Minimum angle (degrees) of every triangle, sorted. */
std::vector<double>
SortedMinimumAngles(const cf::TriangleMesh & mesh)
{
  const auto &        p = mesh.GetPoints();
  const auto &        t = mesh.GetTriangles();
  std::vector<double> angles;
  for (Eigen::Index f = 0; f < t.rows(); ++f)
  {
    double smallest = 180.0;
    for (int k = 0; k < 3; ++k)
    {
      const Eigen::RowVector3d u = p.row(t(f, (k + 1) % 3)) - p.row(t(f, k)),
                               v = p.row(t(f, (k + 2) % 3)) - p.row(t(f, k));
      smallest =
        std::min(smallest, std::acos(std::clamp(u.normalized().dot(v.normalized()), -1.0, 1.0)) * 180.0 / M_PI);
    }
    angles.push_back(smallest);
  }
  std::sort(angles.begin(), angles.end());
  return angles;
}

/** Edges whose two triangles face opposite ways (a fold or a turned-over sliver). */
long
FoldedEdges(const cf::TriangleMesh & mesh)
{
  const auto                                                    n = cf::ComputeTriangleNormals(mesh);
  const auto &                                                  t = mesh.GetTriangles();
  std::map<std::pair<Eigen::Index, Eigen::Index>, Eigen::Index> owner;
  long                                                          folded = 0;
  for (Eigen::Index f = 0; f < t.rows(); ++f)
  {
    for (int k = 0; k < 3; ++k)
    {
      const auto a = t(f, k), b = t(f, (k + 1) % 3);
      const auto it = owner.find({ b, a });
      if (it != owner.end())
      {
        folded += n.row(f).dot(n.row(it->second)) < 0.0;
      }
      owner[{ a, b }] = f;
    }
  }
  return folded;
}

/** Longest over shortest edge, per triangle, median: 1.15 for equilateral-ish meshes, larger when stretched. */
double
MedianEdgeRatio(const cf::TriangleMesh & mesh)
{
  const auto &        p = mesh.GetPoints();
  const auto &        t = mesh.GetTriangles();
  std::vector<double> r;
  for (Eigen::Index f = 0; f < t.rows(); ++f)
  {
    double lo = 1e300, hi = 0.0;
    for (int k = 0; k < 3; ++k)
    {
      const double l = (p.row(t(f, k)) - p.row(t(f, (k + 1) % 3))).norm();
      lo = std::min(lo, l);
      hi = std::max(hi, l);
    }
    r.push_back(hi / lo);
  }
  std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
  return r[r.size() / 2];
}
} // namespace

TEST(TemplateResolutionRemeshFilter, RemeshesAStaircaseIsoSurfaceToTemplateResolution)
{
  const auto & input = StaircaseHead();
  ASSERT_GT(input->GetNumberOfPoints(), 200000);
  auto remesh = cf::TemplateResolutionRemeshFilter::New();
  remesh->SetInput(input);
  remesh->SetTargetNumberOfPoints(3500);
  auto starts = cf::test::CountEvents(remesh, itk::StartEvent());
  remesh->Update();
  const cf::TriangleMesh & out = *remesh->GetOutput();

  EXPECT_NEAR(static_cast<double>(out.GetNumberOfPoints()), 3500.0, 0.03 * 3500);
  const auto topology = cf::ComputeEdgeTopology(out);
  EXPECT_TRUE(topology.IsClosedManifold());
  EXPECT_EQ(topology.InconsistentEdges, 0);
  EXPECT_EQ(cf::CountDuplicatePoints(out, 1e-6), 0);
  EXPECT_NEAR(cf::ComputeEnclosedVolume(out) / cf::ComputeEnclosedVolume(*input), 1.0, 0.01);

  // On the surface: within the terraces' half-height of the staircase (0.45 mm voxels), and exactly on the smoothed
  // reference surface; the input's surface no farther than the chord error of ~5 mm edges away.
  const double toInput = cf::test::MaxDistanceToSurface(out, *input);
  const double toReference = cf::test::MaxDistanceToSurface(out, *remesh->GetReferenceSurface());
  const double fromInput = cf::test::MaxDistanceToSurface(*input, out);
  EXPECT_LT(toInput, 0.4);
  EXPECT_LT(toReference, 1e-3);
  EXPECT_LT(fromInput, 1.0);

  // Near-isotropic: the triangle quality a quadric decimation alone does not reach.
  const auto angles = SortedMinimumAngles(out);
  auto       decimate = cf::DecimateMeshFilter::New();
  decimate->SetInput(input);
  decimate->SetTargetNumberOfPoints(3500);
  decimate->Update();
  const auto decimated = SortedMinimumAngles(*decimate->GetOutput());
  std::cout << "remeshed " << out.GetNumberOfPoints() << " vertices; to input " << toInput << " mm, input to it "
            << fromInput << " mm; min angle p1 / p5 / p50 " << SortedQuantile(angles, 0.01) << " / "
            << SortedQuantile(angles, 0.05) << " / " << SortedQuantile(angles, 0.5) << " deg (quadric only "
            << SortedQuantile(decimated, 0.01) << " / " << SortedQuantile(decimated, 0.05) << " / "
            << SortedQuantile(decimated, 0.5) << "); median edge ratio " << MedianEdgeRatio(out) << " (quadric only "
            << MedianEdgeRatio(*decimate->GetOutput()) << ")\n";
  EXPECT_GT(SortedQuantile(angles, 0.01), 20.0);
  EXPECT_GT(SortedQuantile(angles, 0.05), 30.0);
  EXPECT_GT(SortedQuantile(angles, 0.5), 45.0);
  EXPECT_GT(angles.front(), 10.0);
  EXPECT_EQ(FoldedEdges(out), 0);
  EXPECT_LT(MedianEdgeRatio(out), 1.4);
  EXPECT_GT(SortedQuantile(angles, 0.05), SortedQuantile(decimated, 0.05) + 5.0);

  remesh->Update(); // nothing changed: no second run
  EXPECT_EQ(starts->Count, 1);
}

TEST(TemplateResolutionRemeshFilter, KeepsAnOpenSurfaceOpenAndItsBorderInPlace)
{
  auto clip = cf::PlaneClipMeshFilter::New();
  clip->SetInput(StaircaseHead());
  cf::PlaneClipMeshFilter::PointType origin;
  origin.Fill(0.0);
  origin[1] = -10.0;
  cf::PlaneClipMeshFilter::VectorType normal;
  normal.Fill(0.0);
  normal[1] = -1.0; // keep the part in front of y = -10 (a face-like patch)
  clip->SetPlaneOrigin(origin);
  clip->SetPlaneNormal(normal);
  clip->Update();
  const auto * patch = clip->GetOutput();
  ASSERT_GT(cf::ComputeEdgeTopology(*patch).BoundaryEdges, 0);

  auto remesh = cf::TemplateResolutionRemeshFilter::New();
  remesh->SetInput(patch);
  remesh->SetTargetNumberOfPoints(2000);
  remesh->Update();
  const auto & out = *remesh->GetOutput();
  EXPECT_NEAR(static_cast<double>(out.GetNumberOfPoints()), 2000.0, 0.03 * 2000);
  const auto topology = cf::ComputeEdgeTopology(out);
  EXPECT_GT(topology.BoundaryEdges, 0);
  EXPECT_EQ(topology.NonManifoldEdges, 0);
  EXPECT_EQ(topology.InconsistentEdges, 0);
  EXPECT_LT(cf::test::MaxDistanceToSurface(out, *patch), 0.4);
  // The border stays where the patch was cut: every patch vertex lies within a template edge of the output.
  EXPECT_LT(cf::test::MaxDistanceToSurface(*patch, out), 2.0);
  const auto angles = SortedMinimumAngles(out);
  EXPECT_GT(SortedQuantile(angles, 0.05), 25.0);
  EXPECT_EQ(FoldedEdges(out), 0);
}

TEST(TemplateResolutionRemeshFilter, KeepsAThinShellManifold)
{
  const auto & input = StaircaseShell();
  ASSERT_TRUE(cf::ComputeEdgeTopology(*input).IsClosedManifold());
  auto remesh = cf::TemplateResolutionRemeshFilter::New();
  remesh->SetInput(input);
  remesh->SetTargetNumberOfPoints(3500);
  remesh->Update();
  const auto & out = *remesh->GetOutput();
  EXPECT_NEAR(static_cast<double>(out.GetNumberOfPoints()), 3500.0, 0.03 * 3500);
  const auto topology = cf::ComputeEdgeTopology(out);
  EXPECT_TRUE(topology.IsClosedManifold())
    << topology.NonManifoldEdges << " non-manifold, " << topology.BoundaryEdges << " boundary edges";
  EXPECT_LT(cf::test::MaxDistanceToSurface(out, *input), 0.5);
  const auto angles = SortedMinimumAngles(out);
  std::cout << "thin shell: min angle p1 / p5 / p50 " << SortedQuantile(angles, 0.01) << " / "
            << SortedQuantile(angles, 0.05) << " / " << SortedQuantile(angles, 0.5) << " deg, " << FoldedEdges(out)
            << " folded edges\n";
  EXPECT_GT(SortedQuantile(angles, 0.05), 25.0);
}

TEST(TemplateResolutionRemeshFilter, RefinesACoarseSurfaceUpToTheTarget)
{
  auto coarse = cf::DecimateMeshFilter::New();
  coarse->SetInput(StaircaseHead());
  coarse->SetTargetNumberOfPoints(600);
  coarse->Update();
  auto remesh = cf::TemplateResolutionRemeshFilter::New();
  remesh->SetInput(coarse->GetOutput());
  remesh->SetTargetNumberOfPoints(2500);
  remesh->SetSmoothingIterations(0); // a meshed surface: stay on it exactly
  remesh->Update();
  EXPECT_NEAR(static_cast<double>(remesh->GetOutput()->GetNumberOfPoints()), 2500.0, 0.03 * 2500);
  EXPECT_TRUE(cf::ComputeEdgeTopology(*remesh->GetOutput()).IsClosedManifold());
  EXPECT_LT(cf::test::MaxDistanceToSurface(*remesh->GetOutput(), *coarse->GetOutput()), 1e-3);
}

TEST(TemplateResolutionRemeshFilter, BadInputNamesTheInput)
{
  auto remesh = cf::TemplateResolutionRemeshFilter::New();
  remesh->SetInput(cf::TriangleMesh::New());
  remesh->SetInputName("skull.vtk");
  remesh->SetTargetNumberOfPoints(100);
  try
  {
    remesh->Update();
    FAIL() << "an empty mesh must be an error";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("skull.vtk"), std::string::npos) << e.GetDescription();
  }
  remesh->SetInput(StaircaseHead());
  remesh->SetTargetNumberOfPoints(3);
  EXPECT_THROW(remesh->Update(), itk::ExceptionObject);
}
