#include "cfSyntheticMeshes.h"
#include "cfMeshMeasures.h"
#include "cfVTKMeshBridge.h"

#include <vtkPolyData.h>
#include <vtkSphereSource.h>

#include <cmath>
#include <vector>

namespace cf
{
namespace test
{
TriangleMesh::Pointer
Sphere(double radius, int resolution)
{
  auto sphere = vtkSmartPointer<vtkSphereSource>::New();
  sphere->SetRadius(radius);
  sphere->SetThetaResolution(resolution);
  sphere->SetPhiResolution(resolution);
  sphere->Update();
  return PolyDataToTriangleMesh(sphere->GetOutput());
}

TriangleMesh::Pointer
BumpySphere(double radius, int resolution, double amplitude, double xWaves, double yWaves)
{
  auto   mesh = Sphere(radius, resolution);
  auto & p = mesh->GetPoints();
  for (Eigen::Index i = 0; i < p.rows(); ++i)
  {
    p.row(i) *= 1.0 + amplitude * std::sin(xWaves * p(i, 0) / radius) * std::cos(yWaves * p(i, 1) / radius);
  }
  mesh->Modified();
  return mesh;
}

TriangleMesh::Pointer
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

TriangleMesh::Pointer
FrontHalf(const TriangleMesh & mesh)
{
  std::vector<TriangleMesh::IndexType> kept;
  const auto &                         P = mesh.GetPoints();
  const auto &                         T = mesh.GetTriangles();
  for (Eigen::Index f = 0; f < T.rows(); ++f)
  {
    if (P(T(f, 0), 0) > 0 && P(T(f, 1), 0) > 0 && P(T(f, 2), 0) > 0)
    {
      kept.push_back(f);
    }
  }
  return ExtractTriangles(mesh, kept);
}

TriangleMesh::Pointer
SphereCap(int n)
{
  TriangleMesh::PointArrayType p((n + 1) * (n + 1), 3);
  for (int i = 0; i <= n; ++i)
  {
    for (int j = 0; j <= n; ++j)
    {
      const double theta = 1.2 * i / n, phi = 2.0 * M_PI * j / n;
      p.row(i * (n + 1) + j) << 90 * std::sin(theta) * std::cos(phi), 90 * std::sin(theta) * std::sin(phi),
        90 * std::cos(theta) - 20;
    }
  }
  TriangleMesh::TriangleArrayType t(2 * n * n, 3);
  for (int i = 0; i < n; ++i)
  {
    for (int j = 0; j < n; ++j)
    {
      const int a = i * (n + 1) + j, c = a + n + 1;
      t.row(2 * (i * n + j)) << a, c, a + 1;
      t.row(2 * (i * n + j) + 1) << a + 1, c, c + 1;
    }
  }
  auto cap = TriangleMesh::New();
  cap->SetPoints(p);
  cap->SetTriangles(t);
  return cap;
}
} // namespace test
} // namespace cf
