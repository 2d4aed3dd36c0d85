#include "cfMeshMeasures.h"
#include "cfSyntheticMeshes.h"
#include "cfTriangleMeshPointLocator.h"
#include "cfVTKMeshBridge.h"

#include <vtkPlaneSource.h>
#include <vtkStaticCellLocator.h>
#include <vtkGenericCell.h>
#include <vtkPolyData.h>

#include <gtest/gtest.h>

#include <random>

namespace
{
/** A 40 mm sphere with bumps of up to 10 %. */
cf::TriangleMesh::Pointer
BumpySphere(int resolution)
{
  return cf::test::BumpySphere(40.0, resolution, 0.1, 3, 2);
}

cf::TriangleMesh::PointArrayType
RandomQueries(int count, double spread, unsigned int seed)
{
  std::mt19937                     rng(seed);
  std::uniform_real_distribution<> u(-spread, spread);
  cf::TriangleMesh::PointArrayType q(count, 3);
  for (int i = 0; i < count; ++i)
  {
    q.row(i) << u(rng), u(rng), u(rng);
  }
  return q;
}
} // namespace

TEST(TriangleMeshPointLocator, MatchesBruteForceAndVTK)
{
  auto mesh = BumpySphere(40);
  auto locator = cf::TriangleMeshPointLocator::New();
  locator->Build(*mesh);
  const auto                                        queries = RandomQueries(500, 60.0, 1);
  std::vector<cf::TriangleMeshPointLocator::Result> results;
  locator->FindClosestPoints(queries, results);

  auto poly = cf::TriangleMeshToPolyData(*mesh);
  auto vtkLocator = vtkSmartPointer<vtkStaticCellLocator>::New();
  vtkLocator->SetDataSet(poly);
  vtkLocator->BuildLocator();
  auto   cell = vtkSmartPointer<vtkGenericCell>::New();
  double worst = 0.0;
  for (int i = 0; i < queries.rows(); ++i)
  {
    double    x[3] = { queries(i, 0), queries(i, 1), queries(i, 2) };
    double    closest[3], d2;
    vtkIdType cellId;
    int       subId;
    vtkLocator->FindClosestPoint(x, closest, cell, cellId, subId, d2);
    ASSERT_TRUE(results[i].Found());
    worst = std::max(worst, std::abs(std::sqrt(results[i].SquaredDistance) - std::sqrt(d2)));
    // The returned point lies on the returned triangle with the returned weights.
    const auto & tri = mesh->GetTriangles();
    for (int a = 0; a < 3; ++a)
    {
      double q = 0;
      for (int k = 0; k < 3; ++k)
      {
        q += results[i].Barycentric[k] * mesh->GetPoints()(tri(results[i].Triangle, k), a);
      }
      ASSERT_NEAR(q, results[i].Point[a], 1e-9);
    }
  }
  EXPECT_LT(worst, 1e-9);

  // Brute force over all triangles on a few queries: the exact minimum.
  for (int i = 0; i < 20; ++i)
  {
    double       best = 1e300;
    const auto & P = mesh->GetPoints();
    const auto & T = mesh->GetTriangles();
    for (Eigen::Index f = 0; f < T.rows(); ++f)
    {
      // Dense sampling of the triangle bounds the exact distance from above.
      for (int s = 0; s <= 10; ++s)
      {
        for (int r = 0; r <= 10 - s; ++r)
        {
          const double       b1 = s / 10.0, b2 = r / 10.0, b0 = 1 - b1 - b2;
          Eigen::RowVector3d q = b0 * P.row(T(f, 0)) + b1 * P.row(T(f, 1)) + b2 * P.row(T(f, 2));
          best = std::min(best, (q - queries.row(i)).squaredNorm());
        }
      }
    }
    EXPECT_LE(std::sqrt(results[i].SquaredDistance), std::sqrt(best) + 1e-12);
  }
}

TEST(TriangleMeshPointLocator, MaximumDistanceLimitsTheSearch)
{
  auto mesh = BumpySphere(20);
  auto locator = cf::TriangleMeshPointLocator::New();
  locator->Build(*mesh);
  const double                         x[3] = { 0, 0, 0 }; // ≥ 36 mm from the surface
  cf::TriangleMeshPointLocator::Result r;
  locator->FindClosestPoint(x, r, 10.0);
  EXPECT_FALSE(r.Found());
  locator->FindClosestPoint(x, r);
  EXPECT_TRUE(r.Found());
  EXPECT_GT(std::sqrt(r.SquaredDistance), 30.0);
}

TEST(TriangleMeshPointLocator, FlagsTheOpenBoundary)
{
  auto plane = vtkSmartPointer<vtkPlaneSource>::New();
  plane->SetOrigin(0, 0, 0);
  plane->SetPoint1(10, 0, 0);
  plane->SetPoint2(0, 10, 0);
  plane->SetResolution(5, 5);
  plane->Update();
  auto mesh = cf::PolyDataToTriangleMesh(plane->GetOutput());
  auto locator = cf::TriangleMeshPointLocator::New();
  locator->Build(*mesh, true);
  cf::TriangleMeshPointLocator::Result r;
  const double                         inside[3] = { 5.1, 4.3, 2.0 };
  locator->FindClosestPoint(inside, r);
  EXPECT_FALSE(r.OnBoundary);
  EXPECT_NEAR(r.SquaredDistance, 4.0, 1e-12);
  const double beyondEdge[3] = { 12.0, 4.3, 1.0 };
  locator->FindClosestPoint(beyondEdge, r);
  EXPECT_TRUE(r.OnBoundary);
  const double beyondCorner[3] = { -1.0, -2.0, 0.5 };
  locator->FindClosestPoint(beyondCorner, r);
  EXPECT_TRUE(r.OnBoundary);
  EXPECT_NEAR(r.Point[0], 0.0, 1e-12);
  EXPECT_NEAR(r.Point[1], 0.0, 1e-12);
  // Interior edges of the grid are not boundary, even when the closest point lies on one.
  const double aboveInteriorEdge[3] = { 4.0, 4.0, 3.0 };
  locator->FindClosestPoint(aboveInteriorEdge, r);
  EXPECT_FALSE(r.OnBoundary);
}

TEST(TriangleMeshPointLocator, ResultsDoNotDependOnThreadCount)
{
  auto mesh = BumpySphere(60);
  auto locator = cf::TriangleMeshPointLocator::New();
  locator->Build(*mesh);
  const auto                                        queries = RandomQueries(3000, 50.0, 2);
  std::vector<cf::TriangleMeshPointLocator::Result> one, two;
  locator->SetNumberOfThreads(1);
  locator->FindClosestPoints(queries, one);
  locator->SetNumberOfThreads(2);
  locator->FindClosestPoints(queries, two);
  for (size_t i = 0; i < one.size(); ++i)
  {
    ASSERT_EQ(one[i].Triangle, two[i].Triangle);
    ASSERT_EQ(one[i].SquaredDistance, two[i].SquaredDistance);
  }
}

TEST(TriangleMeshPointLocator, RejectsAMeshWithoutTriangles)
{
  auto                             locator = cf::TriangleMeshPointLocator::New();
  cf::TriangleMesh::PointArrayType p(3, 3);
  p.setZero();
  cf::TriangleMesh::TriangleArrayType t(0, 3);
  EXPECT_THROW(locator->Build(p, t), itk::ExceptionObject);
  t.resize(1, 3);
  t << 0, 1, 5;
  EXPECT_THROW(locator->Build(p, t), itk::ExceptionObject);
}

TEST(TriangleMeshPointLocator, RefitAfterMovingPointsMatchesARebuild)
{
  auto mesh = BumpySphere(40);
  auto refit = cf::TriangleMeshPointLocator::New();
  refit->Build(*mesh, true);
  auto & p = mesh->GetPoints();
  for (Eigen::Index i = 0; i < p.rows(); ++i)
  {
    p(i, 0) = 1.3 * p(i, 0) + 0.2 * p(i, 1) + 5.0; // a shear and stretch moves every box
    p(i, 2) += 3.0 * std::sin(p(i, 1) / 10.0);
  }
  refit->UpdatePoints(p);
  auto rebuilt = cf::TriangleMeshPointLocator::New();
  rebuilt->Build(*mesh, true);
  const auto                                        queries = RandomQueries(2000, 70.0, 3);
  std::vector<cf::TriangleMeshPointLocator::Result> a, b;
  refit->FindClosestPoints(queries, a);
  rebuilt->FindClosestPoints(queries, b);
  for (size_t i = 0; i < a.size(); ++i)
  {
    ASSERT_NEAR(a[i].SquaredDistance, b[i].SquaredDistance, 1e-9);
  }
}

namespace
{
/** Unit normal of a triangle of `mesh` (right-hand rule). */
Eigen::RowVector3d
Normal(const cf::TriangleMesh & mesh, Eigen::Index f)
{
  const auto &             P = mesh.GetPoints();
  const auto &             T = mesh.GetTriangles();
  const Eigen::RowVector3d n = (P.row(T(f, 1)) - P.row(T(f, 0))).cross(P.row(T(f, 2)) - P.row(T(f, 0)));
  return n.normalized();
}
} // namespace

// The compatible query must be the plain query on the subset of triangles that face the query's way: checked against
// a locator built on that subset alone, for a shell with an inner copy facing inward (both orientations present),
// and again after the points are mirrored (every normal flips: UpdatePoints must refresh them).
TEST(TriangleMeshPointLocator, CompatibleQueryIsTheClosestPointAmongTrianglesFacingTheSameWay)
{
  auto outer = BumpySphere(40);
  auto mesh = cf::TriangleMesh::New();
  {
    const auto &                     P = outer->GetPoints();
    const auto &                     T = outer->GetTriangles();
    cf::TriangleMesh::PointArrayType points(2 * P.rows(), 3);
    points << P, 0.85 * P;
    cf::TriangleMesh::TriangleArrayType triangles(2 * T.rows(), 3);
    triangles.topRows(T.rows()) = T;
    triangles.bottomRows(T.rows()) << T.col(0).array() + P.rows(), T.col(2).array() + P.rows(),
      T.col(1).array() + P.rows();
    mesh->SetPoints(points);
    mesh->SetTriangles(triangles);
  }
  const double                          angle = 60.0 * 3.14159265358979 / 180.0, cosine = std::cos(angle);
  const std::vector<Eigen::RowVector3d> directions = { { 1, 0, 0 }, { 0, -1, 0 }, { 0, 0, 1 }, { -0.6, 0.8, 0 } };
  const auto                            queries = RandomQueries(400, 60.0, 7);
  for (int mirrored = 0; mirrored < 2; ++mirrored)
  {
    auto locator = cf::TriangleMeshPointLocator::New();
    locator->Build(*mesh);
    if (mirrored)
    {
      mesh->GetPoints().col(0) *= -1.0;
      locator->UpdatePoints(mesh->GetPoints());
    }
    cf::TriangleMesh::PointArrayType normals(queries.rows(), 3);
    for (Eigen::Index i = 0; i < queries.rows(); ++i)
    {
      normals.row(i) = directions[static_cast<size_t>(i) % directions.size()];
    }
    std::vector<cf::TriangleMeshPointLocator::Result> results, plain, tolerated;
    locator->FindClosestCompatiblePoints(queries, normals, std::vector<double>(queries.rows(), angle), results);
    // 20° of the angle given per triangle instead of per query: the same test.
    locator->SetOrientationTolerances(std::vector<double>(mesh->GetNumberOfTriangles(), angle / 3));
    locator->FindClosestCompatiblePoints(
      queries, normals, std::vector<double>(queries.rows(), 2 * angle / 3), tolerated);
    for (size_t i = 0; i < results.size(); ++i)
    {
      ASSERT_NEAR(tolerated[i].SquaredDistance, results[i].SquaredDistance, 1e-9);
    }
    locator->FindClosestPoints(queries, plain);
    std::int64_t differs = 0;
    for (size_t d = 0; d < directions.size(); ++d)
    {
      std::vector<cf::TriangleMesh::IndexType> kept;
      for (Eigen::Index f = 0; f < mesh->GetNumberOfTriangles(); ++f)
      {
        if (Normal(*mesh, f).dot(directions[d]) > cosine)
        {
          kept.push_back(f);
        }
      }
      auto subset = cf::TriangleMeshPointLocator::New();
      subset->Build(*cf::ExtractTriangles(*mesh, kept));
      for (Eigen::Index i = static_cast<Eigen::Index>(d); i < queries.rows();
           i += static_cast<Eigen::Index>(directions.size()))
      {
        const double                         x[3] = { queries(i, 0), queries(i, 1), queries(i, 2) };
        cf::TriangleMeshPointLocator::Result expected;
        subset->FindClosestPoint(x, expected);
        const auto & r = results[static_cast<size_t>(i)];
        ASSERT_TRUE(r.Found());
        EXPECT_NEAR(r.SquaredDistance, expected.SquaredDistance, 1e-9) << "query " << i << ", mirrored " << mirrored;
        EXPECT_GT(Normal(*mesh, r.Triangle).dot(directions[d]), cosine);
        differs += r.SquaredDistance > plain[static_cast<size_t>(i)].SquaredDistance + 1e-9;
      }
    }
    EXPECT_GT(differs, queries.rows() / 4) << "the test must exercise rejected closest triangles";
    // A zero normal disables the test for its query.
    std::vector<cf::TriangleMeshPointLocator::Result> unfiltered;
    locator->FindClosestCompatiblePoints(queries,
                                         cf::TriangleMesh::PointArrayType::Zero(queries.rows(), 3),
                                         std::vector<double>(queries.rows(), angle),
                                         unfiltered);
    for (size_t i = 0; i < plain.size(); ++i)
    {
      ASSERT_EQ(unfiltered[i].SquaredDistance, plain[i].SquaredDistance);
    }
  }
}

TEST(TriangleMeshPointLocator, SegmentTestMatchesEveryTriangle)
{
  // Against a brute-force test of every triangle (the parametric plane crossing inside the triangle), for segments
  // that start inside, outside and across the bumpy sphere (radius 36-44 mm), at one and two threads.
  auto         mesh = BumpySphere(30);
  const auto & P = mesh->GetPoints();
  const auto & T = mesh->GetTriangles();
  auto         locator = cf::TriangleMeshPointLocator::New();
  locator->Build(*mesh);
  const auto   from = RandomQueries(300, 60.0, 11), to = RandomQueries(300, 60.0, 12);
  std::int64_t hits = 0;
  for (Eigen::Index i = 0; i < from.rows(); ++i)
  {
    const Eigen::RowVector3d a = from.row(i), d = to.row(i) - from.row(i);
    bool                     expected = false;
    for (Eigen::Index f = 0; f < T.rows() && !expected; ++f)
    {
      const Eigen::RowVector3d p0 = P.row(T(f, 0)), e1 = P.row(T(f, 1)) - p0, e2 = P.row(T(f, 2)) - p0;
      const Eigen::RowVector3d n = e1.cross(e2);
      const double             den = n.dot(d);
      if (std::abs(den) < 1e-12)
      {
        continue;
      }
      const double t = n.dot(p0 - a) / den;
      if (t < 0 || t > 1)
      {
        continue;
      }
      const Eigen::RowVector3d x = a + t * d - p0;
      // Barycentric coordinates of x in (e1, e2).
      const double d11 = e1.dot(e1), d12 = e1.dot(e2), d22 = e2.dot(e2), x1 = x.dot(e1), x2 = x.dot(e2);
      const double det = d11 * d22 - d12 * d12, u = (d22 * x1 - d12 * x2) / det, v = (d11 * x2 - d12 * x1) / det;
      expected = u >= -1e-9 && v >= -1e-9 && u + v <= 1 + 1e-9;
    }
    const double aa[3] = { from(i, 0), from(i, 1), from(i, 2) }, bb[3] = { to(i, 0), to(i, 1), to(i, 2) };
    EXPECT_EQ(locator->IntersectsSegment(aa, bb), expected) << "segment " << i;
    hits += expected;
  }
  EXPECT_GT(hits, 50);
  EXPECT_LT(hits, 250);
  for (unsigned int threads : { 1u, 2u })
  {
    locator->SetNumberOfThreads(threads);
    std::vector<char> batch;
    locator->IntersectSegments(from, to, batch);
    for (Eigen::Index i = 0; i < from.rows(); ++i)
    {
      const double aa[3] = { from(i, 0), from(i, 1), from(i, 2) }, bb[3] = { to(i, 0), to(i, 1), to(i, 2) };
      ASSERT_EQ(batch[static_cast<size_t>(i)] != 0, locator->IntersectsSegment(aa, bb));
    }
  }
}

TEST(TriangleMeshPointLocator, DegenerateTriangleIsNeverCompatible)
{
  // A zero-area triangle (decimation and iso-surfaces leave them) has no orientation; with a zero normal it passed
  // every compatible test and drew the CT inner table onto an outer-surface template.
  auto                             mesh = cf::TriangleMesh::New();
  cf::TriangleMesh::PointArrayType p(5, 3);
  p << 0, 0, 0, 10, 0, 0, 0, 10, 0, 0, 0, 5, 0, 0, 5;
  cf::TriangleMesh::TriangleArrayType t(2, 3);
  t << 0, 1, 2, 3, 4, 3; // a facing-up square's half at z = 0, and a collapsed triangle at (0, 0, 5)
  mesh->SetPoints(p);
  mesh->SetTriangles(t);
  auto locator = cf::TriangleMeshPointLocator::New();
  locator->Build(*mesh);
  const double                         x[3] = { 1, 1, 6 }, up[3] = { 0, 0, 1 };
  cf::TriangleMeshPointLocator::Result plain, compatible;
  locator->FindClosestPoint(x, plain);
  EXPECT_EQ(plain.Triangle, 1); // the plain query does see it
  locator->FindClosestCompatiblePoint(x, up, 80.0 * 3.14159265358979 / 180.0, compatible);
  ASSERT_TRUE(compatible.Found());
  EXPECT_EQ(compatible.Triangle, 0);
  EXPECT_NEAR(compatible.SquaredDistance, 36.0, 1e-9);
}
