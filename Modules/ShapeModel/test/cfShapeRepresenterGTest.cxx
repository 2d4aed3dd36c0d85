#include "cfShapeModelTestData.h"
#include "cfShapeSampleSet.h"

#include "itkMacro.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace cf;

namespace
{
std::string
ErrorOf(const std::function<void()> & f)
{
  try
  {
    f();
  }
  catch (const itk::ExceptionObject & e)
  {
    return e.GetDescription();
  }
  return "";
}
} // namespace

TEST(ShapeRepresenter, MeshVectorRoundTripIsExact)
{
  auto rep = test::MakeCraniofacialRepresenter(8);
  ASSERT_EQ(rep->GetNumberOfSegments(), 3u);
  std::vector<TriangleMesh::Pointer> meshes;
  std::vector<const TriangleMesh *>  raw;
  for (unsigned s = 0; s < 3; ++s)
  {
    auto m = TriangleMesh::New();
    m->DeepCopy(rep->GetSegmentMesh(s));
    m->GetPoints().array() += 0.25 * (s + 1);
    meshes.push_back(m);
    raw.push_back(m);
  }
  ShapeRepresenter::VectorType   x;
  ShapeRepresenter::ValidityType valid;
  rep->MeshesToVector(raw, "subject", x, valid);
  EXPECT_EQ(x.size(), rep->GetDimension());
  EXPECT_TRUE(valid.all());
  for (unsigned s = 0; s < 3; ++s)
  {
    auto back = rep->VectorToMesh(x, s);
    EXPECT_EQ((back->GetPoints() - meshes[s]->GetPoints()).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_TRUE(back->GetTriangles() == meshes[s]->GetTriangles());
    EXPECT_TRUE(back->HasPointData(ShapeRepresenter::RegionArrayName));
  }
  // point p of segment s sits at rows 3·(offset(s)+p)..+2
  const auto o = rep->GetSegmentPointOffset(2);
  EXPECT_EQ(x[3 * (o + 5) + 1], meshes[2]->GetPoints()(5, 1));
}

TEST(ShapeRepresenter, RejectsMeshesNotInCorrespondence)
{
  auto                           rep = test::MakeCraniofacialRepresenter(8);
  ShapeRepresenter::VectorType   x;
  ShapeRepresenter::ValidityType valid;
  auto                           wrongCount = test::MakeSpherePatch(5, 5, 80, Eigen::Vector3d::Zero(), -0.3, 1.4);
  const std::string              e1 = ErrorOf([&] { rep->SegmentToVector(0, wrongCount, "s1 cranium", x, valid); });
  EXPECT_NE(e1.find("s1 cranium"), std::string::npos) << e1;
  EXPECT_NE(e1.find("points"), std::string::npos) << e1;

  auto flipped = TriangleMesh::New();
  flipped->DeepCopy(rep->GetSegmentMesh(0));
  flipped->GetTriangles().col(0).swap(flipped->GetTriangles().col(1));
  const std::string e2 = ErrorOf([&] { rep->SegmentToVector(0, flipped, "s2 cranium", x, valid); });
  EXPECT_NE(e2.find("topology"), std::string::npos) << e2;

  auto withNaN = TriangleMesh::New();
  withNaN->DeepCopy(rep->GetSegmentMesh(0));
  withNaN->GetPoints()(3, 1) = std::numeric_limits<double>::quiet_NaN();
  const std::string e3 = ErrorOf([&] { rep->SegmentToVector(0, withNaN, "s3 cranium", x, valid); });
  EXPECT_NE(e3.find("point 3"), std::string::npos) << e3;

  // A NaN on a point marked invalid is a partial scan, not an error.
  TriangleMesh::DataArrayType v = TriangleMesh::DataArrayType::Ones(withNaN->GetNumberOfPoints(), 1);
  v(3, 0) = 0;
  withNaN->SetPointData(ShapeRepresenter::ValidityArrayName, v, true);
  EXPECT_EQ(ErrorOf([&] { rep->SegmentToVector(0, withNaN, "s3 cranium", x, valid); }), "");
  EXPECT_FALSE(valid[3]);
  EXPECT_EQ(valid.count(),
            rep->GetNumberOfPoints() - 1 - (rep->GetNumberOfPoints() - rep->GetSegmentNumberOfPoints(0)));
}

TEST(ShapeRepresenter, SubsetReadsTemplateResolutionMeshes)
{
  auto                           rep = test::MakeCraniofacialRepresenter(8);
  ShapeRepresenter::ValidityType keep = ShapeRepresenter::ValidityType::Constant(rep->GetNumberOfPoints(), true);
  keep.head(20) = false; // drop cranium points 0..19
  auto sub = rep->CreateSubset(keep);
  EXPECT_EQ(sub->GetNumberOfPoints(), rep->GetNumberOfPoints() - 20);
  EXPECT_EQ(sub->GetSegmentTemplatePointIds(0).front(), 20);
  auto m = TriangleMesh::New();
  m->DeepCopy(rep->GetSegmentMesh(0));
  ShapeRepresenter::VectorType   x;
  ShapeRepresenter::ValidityType valid;
  sub->SegmentToVector(0, m, "cranium", x, valid);
  EXPECT_EQ(x.segment<3>(0).transpose(), m->GetPoints().row(20));
  // triangles touching a dropped point are gone
  EXPECT_LT(sub->GetSegmentMesh(0)->GetNumberOfTriangles(), rep->GetSegmentMesh(0)->GetNumberOfTriangles());
  EXPECT_LT(sub->GetSegmentMesh(0)->GetTriangles().maxCoeff(), sub->GetSegmentNumberOfPoints(0));
}

TEST(ShapeSampleSet, RejectsBadSubjects)
{
  auto rep = test::MakeCraniofacialRepresenter(6);
  auto samples = ShapeSampleSet::New();
  samples->SetRepresenter(rep);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(rep->GetDimension());
  x[7] = std::numeric_limits<double>::quiet_NaN();
  const std::string e = ErrorOf([&] { samples->AddSubjectVector("bob", x); });
  EXPECT_NE(e.find("bob"), std::string::npos) << e;
  EXPECT_NE(e.find("point 2"), std::string::npos) << e;
  const std::string e2 = ErrorOf([&] { samples->AddSubjectVector("eve", Eigen::VectorXd::Zero(9)); });
  EXPECT_NE(e2.find("eve"), std::string::npos) << e2;
  EXPECT_EQ(samples->GetNumberOfSubjects(), 0);
}

// statismo models of contours (its hand example) are line meshes: the representer holds their 2-point cells and
// gives them back, and whatever needs triangles refuses it in one line.
TEST(ShapeRepresenter, HoldsLineMeshesAndRefusesThemWhereTrianglesAreNeeded)
{
  const int                       n = 12;
  TriangleMesh::PointArrayType    P(n, 3);
  ShapeRepresenter::LineArrayType L(n, 2);
  for (int i = 0; i < n; ++i)
  {
    P.row(i) << std::cos(0.5 * i), std::sin(0.5 * i), 0.0;
    L.row(i) << i, (i + 1) % n; // a closed contour
  }
  auto contour = TriangleMesh::New();
  contour->SetPoints(P);
  auto rep = ShapeRepresenter::New();
  rep->AddLineSegment("outline", contour, L);
  EXPECT_EQ(rep->GetCellSize(), 2u);
  EXPECT_TRUE(rep->GetSegmentLines(0) == L);
  const auto cells = rep->CreateUnionCells();
  ASSERT_EQ(cells.cols(), 2);
  EXPECT_TRUE(cells == ShapeRepresenter::CellArrayType(L));
  const std::string e = ErrorOf([&] { rep->RequireTriangleCells("hand.h5"); });
  EXPECT_EQ(e, "hand.h5 is a line-mesh model (2-point cells); a skull–face model of triangle meshes is needed");

  // the vectors work as for triangles
  ShapeRepresenter::VectorType   x;
  ShapeRepresenter::ValidityType valid;
  rep->MeshesToVector({ contour.GetPointer() }, "contour", x, valid);
  EXPECT_EQ((rep->VectorToMesh(x, 0)->GetPoints() - P).cwiseAbs().maxCoeff(), 0.0);

  // a subset keeps the lines between kept points, re-indexed
  ShapeRepresenter::ValidityType keep = ShapeRepresenter::ValidityType::Constant(n, true);
  keep[3] = false;
  const auto sub = rep->CreateSubset(keep);
  EXPECT_EQ(sub->GetCellSize(), 2u);
  ASSERT_EQ(sub->GetSegmentLines(0).rows(), n - 2);
  EXPECT_EQ(sub->GetSegmentLines(0)(2, 0), 3); // old 4 → 5, the first line after the dropped point
  EXPECT_EQ(sub->GetSegmentLines(0)(2, 1), 4);
  EXPECT_FALSE(sub->IsEquivalentTo(*rep));

  // a triangle representer is unchanged and passes; the two kinds do not mix
  auto tri = test::MakeCraniofacialRepresenter(6);
  EXPECT_EQ(tri->GetCellSize(), 3u);
  EXPECT_EQ(tri->CreateUnionCells().cols(), 3);
  EXPECT_EQ(ErrorOf([&] { tri->RequireTriangleCells("model.h5"); }), "");
  EXPECT_NE(ErrorOf([&] { rep->AddSegment("face", tri->GetSegmentMesh(2)); }).find("not both"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { tri->AddLineSegment("outline", contour, L); }).find("not both"), std::string::npos);
  ShapeRepresenter::LineArrayType outside = L;
  outside(0, 1) = n;
  EXPECT_NE(ErrorOf([&] { ShapeRepresenter::New()->AddLineSegment("outline", contour, outside); }).find("outside"),
            std::string::npos);
}
