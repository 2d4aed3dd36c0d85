#include "cfDirectedEdgeMap.h"
#include "cfMeshMeasures.h"
#include "cfTriangleMesh.h"

#include <gtest/gtest.h>

#include <cmath>

namespace
{
// Unit cube [0,1]^3 as 12 outward-oriented triangles.
cf::TriangleMesh::Pointer
MakeCube(double side = 1.0)
{
  auto                             mesh = cf::TriangleMesh::New();
  cf::TriangleMesh::PointArrayType p(8, 3);
  for (int i = 0; i < 8; ++i)
  {
    p.row(i) << side * (i & 1), side * ((i >> 1) & 1), side * ((i >> 2) & 1);
  }
  cf::TriangleMesh::TriangleArrayType t(12, 3);
  t << 0, 2, 1, 1, 2, 3, // z = 0, normal -z
    4, 5, 6, 5, 7, 6,    // z = 1, normal +z
    0, 1, 4, 1, 5, 4,    // y = 0, normal -y
    2, 6, 3, 3, 6, 7,    // y = 1, normal +y
    0, 4, 2, 2, 4, 6,    // x = 0, normal -x
    1, 3, 5, 3, 7, 5;    // x = 1, normal +x
  mesh->SetPoints(p);
  mesh->SetTriangles(t);
  return mesh;
}
} // namespace

TEST(TriangleMesh, CubeMeasuresAreExact)
{
  auto mesh = MakeCube(2.0);
  EXPECT_NEAR(cf::ComputeEnclosedVolume(*mesh), 8.0, 1e-12);
  EXPECT_NEAR(cf::ComputeSurfaceArea(*mesh), 24.0, 1e-12);
  const auto topo = cf::ComputeEdgeTopology(*mesh);
  EXPECT_TRUE(topo.IsClosedManifold());
  EXPECT_EQ(topo.NumberOfEdges, 18);
  EXPECT_EQ(topo.InconsistentEdges, 0);
  EXPECT_EQ(cf::CountDuplicatePoints(*mesh), 0);
  const auto b = mesh->GetBounds();
  EXPECT_DOUBLE_EQ(b[1], 2.0);
  EXPECT_DOUBLE_EQ(b[4], 0.0);
}

TEST(TriangleMesh, FlippedTriangleIsInconsistentAndNormalsPointOutward)
{
  auto       mesh = MakeCube();
  const auto n = cf::ComputeVertexNormals(*mesh);
  // Vertex 7 = (1,1,1): its normal points along (1,1,1).
  EXPECT_GT(n.row(7).dot(Eigen::RowVector3d(1, 1, 1).normalized()), 0.99);
  mesh->GetTriangles().row(0) << 0, 1, 2;
  mesh->Modified();
  EXPECT_EQ(cf::ComputeEdgeTopology(*mesh).InconsistentEdges, 3);
}

TEST(TriangleMesh, PointDataFollowsPointsAndRejectsWrongSize)
{
  auto                            mesh = MakeCube();
  cf::TriangleMesh::DataArrayType labels = cf::TriangleMesh::DataArrayType::Constant(8, 1, 3.0);
  mesh->SetPointData("Region", labels, true);
  EXPECT_TRUE(mesh->HasPointData("Region"));
  EXPECT_THROW(mesh->SetPointData("Bad", cf::TriangleMesh::DataArrayType::Zero(7, 1)), itk::ExceptionObject);
  EXPECT_THROW(mesh->GetPointData("Missing"), itk::ExceptionObject);
  // Removing a triangle keeps all points in ExtractTriangles only when they are still used.
  auto sub = cf::ExtractTriangles(*mesh, { 0, 1 });
  EXPECT_EQ(sub->GetNumberOfPoints(), 4);
  EXPECT_EQ(sub->GetNumberOfTriangles(), 2);
  EXPECT_EQ(sub->GetPointData("Region").rows(), 4);
  EXPECT_DOUBLE_EQ(sub->GetPointData("Region")(3, 0), 3.0);
  // New points with another count drop arrays that no longer fit.
  mesh->SetPoints(cf::TriangleMesh::PointArrayType::Zero(3, 3));
  EXPECT_FALSE(mesh->HasPointData("Region"));
}

TEST(TriangleMesh, FinsAndUnusedPointsAreRemoved)
{
  // The cube with a fin on the edge 0-1 (a third triangle on it, through a new point 8) and an unused point 9.
  auto                             cube = MakeCube();
  cf::TriangleMesh::PointArrayType p(10, 3);
  p.topRows(8) = cube->GetPoints();
  p.row(8) << 0.5, -0.5, -0.5;
  p.row(9) << 5.0, 5.0, 5.0;
  cf::TriangleMesh::TriangleArrayType t(13, 3);
  t.topRows(12) = cube->GetTriangles();
  t.row(12) << 0, 1, 8;
  auto mesh = cf::TriangleMesh::New();
  mesh->SetPoints(p);
  mesh->SetTriangles(t);
  ASSERT_EQ(cf::ComputeEdgeTopology(*mesh).NonManifoldEdges, 1);

  const auto used = cf::WithoutUnusedPoints(*mesh);
  EXPECT_EQ(used->GetNumberOfPoints(), 9);
  EXPECT_EQ(used->GetNumberOfTriangles(), 13);
  const auto finless = cf::WithoutFinTriangles(used);
  EXPECT_EQ(finless->GetNumberOfTriangles(), 12);
  EXPECT_TRUE(cf::ComputeEdgeTopology(*finless).IsClosedManifold());
  EXPECT_DOUBLE_EQ(cf::ComputeEnclosedVolume(*finless), 1.0);
  // A mesh without fins comes back as it is.
  EXPECT_EQ(cf::WithoutFinTriangles(cube).GetPointer(), cube.GetPointer());
}

TEST(DirectedEdgeMap, FindsTheTriangleAcrossAnEdgeAndFlipsOnlyWhereTheSurfaceStaysSimple)
{
  // A square 0-1-2-3 in two triangles along the diagonal 0-2.
  cf::TriangleMesh::TriangleArrayType t(2, 3);
  t << 0, 1, 2, 0, 2, 3;
  cf::DirectedEdgeMap edges(t);
  EXPECT_EQ(edges.Holder(2, 0), 0);
  EXPECT_EQ(edges.Holder(0, 2), 1);
  EXPECT_EQ(edges.Holder(1, 0), -1) << "the square's border is open";
  cf::TriangleMesh::IndexType g = -1, d = -1;
  EXPECT_FALSE(edges.FlipCandidate(t, 0, 0, g, d)) << "an open edge has nothing across it";
  ASSERT_TRUE(edges.FlipCandidate(t, 0, 2, g, d)); // edge 2 -> 0 of triangle 0
  EXPECT_EQ(g, 1);
  EXPECT_EQ(d, 3);
  edges.Flip(t, 0, 2, g, d);
  EXPECT_EQ(t.row(0), (Eigen::Matrix<cf::TriangleMesh::IndexType, 1, 3>(1, 2, 3)));
  EXPECT_EQ(t.row(1), (Eigen::Matrix<cf::TriangleMesh::IndexType, 1, 3>(1, 3, 0)));
  EXPECT_FALSE(edges.Contains(0, 2));
  EXPECT_FALSE(edges.Contains(2, 0));
  EXPECT_EQ(edges.Holder(3, 1), 0);
  EXPECT_EQ(edges.Holder(1, 3), 1);

  // On a tetrahedron every flip would make an edge that is there already.
  cf::TriangleMesh::TriangleArrayType tetra(4, 3);
  tetra << 0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2;
  const cf::DirectedEdgeMap tetraEdges(tetra);
  for (cf::TriangleMesh::IndexType f = 0; f < tetra.rows(); ++f)
  {
    for (int k = 0; k < 3; ++k)
    {
      EXPECT_GE(tetraEdges.Holder(tetra(f, (k + 1) % 3), tetra(f, k)), 0) << "the tetrahedron is closed";
      EXPECT_FALSE(tetraEdges.FlipCandidate(tetra, f, k, g, d));
    }
  }
}

TEST(TriangleMesh, ValidateNamesTheProblem)
{
  auto empty = cf::TriangleMesh::New();
  try
  {
    empty->Validate("skin.vtk");
    FAIL() << "an empty mesh was accepted";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("skin.vtk: empty mesh"), std::string::npos);
  }
  auto mesh = MakeCube();
  mesh->GetPoints()(5, 1) = std::nan("");
  EXPECT_THROW(mesh->Validate("m"), itk::ExceptionObject);
  mesh = MakeCube();
  mesh->GetTriangles()(2, 2) = 8;
  EXPECT_THROW(mesh->Validate("m"), itk::ExceptionObject);
  EXPECT_NO_THROW(MakeCube()->Validate("m"));
}

TEST(TriangleMesh, GraftSharesArraysAndSurvivesReinitialisation)
{
  auto src = MakeCube();
  src->SetPointData("d", cf::TriangleMesh::DataArrayType::Ones(8, 2));
  auto dst = cf::TriangleMesh::New();
  dst->Graft(src);
  EXPECT_EQ(dst->GetNumberOfTriangles(), 12);
  EXPECT_EQ(dst->GetPointData("d").cols(), 2);
  EXPECT_EQ(dst->GetPoints().data(), src->GetPoints().data()); // shared, not copied
  // The upstream filter re-running initialises its output: the grafted mesh keeps its arrays.
  src->Initialize();
  EXPECT_EQ(src->GetNumberOfPoints(), 0);
  EXPECT_EQ(dst->GetNumberOfPoints(), 8);
  auto copy = cf::TriangleMesh::New();
  copy->DeepCopy(dst);
  EXPECT_NE(copy->GetPoints().data(), dst->GetPoints().data());
  EXPECT_EQ(copy->GetPoints(), dst->GetPoints());
}

// Meshes of one topology (posterior samples) share one triangle array; changing it in one copies it first, so the
// others keep theirs. A deep copy behaves the same way.
TEST(TriangleMesh, SharedTrianglesAreCopiedWhenOneMeshChangesThem)
{
  const auto cube = MakeCube();
  auto       sample = cf::TriangleMesh::New();
  sample->SetPoints(cube->GetPoints());
  sample->ShareTriangles(cube);
  const cf::TriangleMesh * constSample = sample;
  const cf::TriangleMesh * constCube = cube;
  EXPECT_EQ(constSample->GetTriangles().data(), constCube->GetTriangles().data()); // one array
  sample->GetTriangles()(0, 0) = 7;
  EXPECT_EQ(constCube->GetTriangles()(0, 0), 0) << "the shared array was changed in place";
  EXPECT_EQ(constSample->GetTriangles()(0, 0), 7);
  EXPECT_NE(constSample->GetTriangles().data(), constCube->GetTriangles().data());

  auto copy = cf::TriangleMesh::New();
  copy->DeepCopy(cube);
  copy->GetTriangles()(1, 1) = 5;
  EXPECT_EQ(constCube->GetTriangles()(1, 1), 2);
  EXPECT_EQ(copy->GetTriangles().rows(), 12);
  // A mesh grafted from another still shares everything, changes included.
  auto grafted = cf::TriangleMesh::New();
  grafted->Graft(cube);
  grafted->GetTriangles()(2, 0) = 6;
  EXPECT_EQ(constCube->GetTriangles()(2, 0), 6);
}

// Control points spread over what they sample: on a line, the ends first, then the middle; only the candidates are
// taken, never more than there are.
TEST(MeshMeasures, FarthestPointSamplesSpreadFromTheFirstCandidate)
{
  cf::TriangleMesh::PointArrayType points(11, 3);
  for (Eigen::Index i = 0; i < 11; ++i)
  {
    points.row(i) << static_cast<double>(i), 0.0, 0.0;
  }
  const std::vector<cf::TriangleMesh::IndexType> all{ 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10 };
  EXPECT_EQ(cf::FarthestPointSamples(points, all, 3), (std::vector<cf::TriangleMesh::IndexType>{ 0, 10, 5 }));
  const std::vector<cf::TriangleMesh::IndexType> some{ 2, 3, 9 };
  EXPECT_EQ(cf::FarthestPointSamples(points, some, 2), (std::vector<cf::TriangleMesh::IndexType>{ 2, 9 }));
  EXPECT_EQ(cf::FarthestPointSamples(points, some, 10).size(), 3u);
  EXPECT_TRUE(cf::FarthestPointSamples(points, {}, 4).empty());
}

// The correspondence error of a mesh against itself moved: the mean of the vertices' displacements; meshes whose
// vertices cannot correspond are refused.
TEST(MeshMeasures, MeanVertexDistanceIsTheMeanDisplacementOfCorrespondingVertices)
{
  const auto cube = MakeCube();
  auto       moved = cf::TriangleMesh::New();
  moved->SetPoints(cube->GetPoints());
  moved->SetTriangles(cube->GetTriangles());
  moved->GetPoints().col(0).array() += 3.0;                       // every vertex 3 mm along x
  moved->GetPoints().row(0) += Eigen::RowVector3d(0.0, 4.0, 0.0); // and the first one 4 mm more along y: 5 mm
  EXPECT_NEAR(cf::MeanVertexDistance(*cube, *moved), (7.0 * 3.0 + 5.0) / 8.0, 1e-12);
  EXPECT_EQ(cf::MeanVertexDistance(*cube, *cube), 0.0);
  // Twice the size about the corner at the origin: each vertex moves by its own distance from that corner.
  EXPECT_NEAR(
    cf::MeanVertexDistance(*cube, *MakeCube(2.0)), (3.0 + 3.0 * std::sqrt(2.0) + std::sqrt(3.0)) / 8.0, 1e-12);
  EXPECT_THROW(cf::MeanVertexDistance(*cube, *cf::TriangleMesh::New()), itk::ExceptionObject);
  auto fewer = cf::TriangleMesh::New();
  fewer->SetPoints(cube->GetPoints().topRows(7));
  EXPECT_THROW(cf::MeanVertexDistance(*cube, *fewer), itk::ExceptionObject);
}
