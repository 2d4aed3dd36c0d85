#include "cfMeshToMeshRegistrationFilter.h"
#include "cfMeshMeasures.h"
#include "cfTriangleMeshPointLocator.h"
#include "cfVTKMeshBridge.h"

#include "itkCommand.h"

#include <vtkConeSource.h>
#include <vtkPolyData.h>
#include <vtkSphereSource.h>
#include <vtkTriangleFilter.h>
#include <vtkLinearSubdivisionFilter.h>

#include <gtest/gtest.h>

#include <cmath>

namespace
{
using Filter = cf::MeshToMeshRegistrationFilter;

cf::TriangleMesh::Pointer
Sphere(double radius, int resolution)
{
  auto sphere = vtkSmartPointer<vtkSphereSource>::New();
  sphere->SetRadius(radius);
  sphere->SetThetaResolution(resolution);
  sphere->SetPhiResolution(resolution);
  sphere->Update();
  return cf::PolyDataToTriangleMesh(sphere->GetOutput());
}

/** A bumpy ellipsoid: the sphere's points moved radially by a smooth field. */
cf::TriangleMesh::Pointer
BumpyEllipsoid(int resolution)
{
  auto   mesh = Sphere(1.0, resolution);
  auto & p = mesh->GetPoints();
  for (Eigen::Index i = 0; i < p.rows(); ++i)
  {
    const double x = p(i, 0), y = p(i, 1), z = p(i, 2);
    const double bump = 1.0 + 0.06 * std::sin(3 * x + 1) * std::cos(2 * y) + 0.04 * std::sin(4 * z);
    p(i, 0) = 46 * x * bump + 2;
    p(i, 1) = 40 * y * bump - 1;
    p(i, 2) = 34 * z * bump + 3;
  }
  mesh->Modified();
  return mesh;
}

double
MeanDistance(const cf::TriangleMesh & from, const cf::TriangleMesh & to)
{
  auto locator = cf::TriangleMeshPointLocator::New();
  locator->Build(to);
  std::vector<cf::TriangleMeshPointLocator::Result> res;
  locator->FindClosestPoints(from.GetPoints(), res);
  double sum = 0;
  for (const auto & r : res)
    sum += std::sqrt(r.SquaredDistance);
  return sum / static_cast<double>(res.size());
}
} // namespace

TEST(MeshToMeshRegistrationFilter, FitsASphereTemplateOntoABumpyEllipsoid)
{
  auto templ = Sphere(40.0, 60); // 3482 vertices
  auto subject = BumpyEllipsoid(160);
  auto filter = Filter::New();
  filter->SetMovingMesh(templ);
  filter->SetFixedMesh(subject);
  filter->Update();
  const auto & s = filter->GetSummary();
  std::cout << "t->s mean " << s.TemplateToSubjectMean << " p95 " << s.TemplateToSubjectP95 << " max "
            << s.TemplateToSubjectMax << "; s->t mean " << s.SubjectToTemplateMean << " max " << s.SubjectToTemplateMax
            << "; iterations " << s.Iterations << " evaluations " << s.Evaluations << " parameters "
            << s.NumberOfParameters << " min det " << s.MinimumJacobianDeterminant << " in " << s.Seconds << " s\n";
  const auto * out = filter->GetOutput();
  ASSERT_EQ(out->GetNumberOfPoints(), templ->GetNumberOfPoints());
  EXPECT_TRUE(out->GetTriangles() == templ->GetTriangles());
  ASSERT_TRUE(out->HasPointData("Distance"));
  ASSERT_TRUE(out->HasPointData("Valid"));
  EXPECT_LT(s.TemplateToSubjectMean, 0.3);
  EXPECT_LT(s.TemplateToSubjectMax, 1.5);
  EXPECT_LT(s.SubjectToTemplateMean, 0.3);
  EXPECT_EQ(s.ValidVertices, templ->GetNumberOfPoints());
  EXPECT_GT(s.MinimumJacobianDeterminant, 0.0);
  EXPECT_EQ(s.FlippedTriangles, 0);
  EXPECT_GT(cf::ComputeEnclosedVolume(*out), 0.0); // still oriented outward: nothing turned inside out
}
