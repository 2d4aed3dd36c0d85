#ifndef cfSyntheticRegistrationPairs_h
#define cfSyntheticRegistrationPairs_h

// The synthetic template/subject pairs of the registration benchmarks, of the sizes the issue names:
//   cranium-like: closed 3.5k-vertex sphere template onto a ≈180k-vertex bumpy ellipsoid;
//   face-like:    open 5.7k-vertex template (front half of a sphere) onto a ≈60k-vertex bumpy ellipsoid.
#include "cfMeshMeasures.h"
#include "cfVTKMeshBridge.h"

#include <vtkPolyData.h>
#include <vtkSphereSource.h>

#include <cmath>
#include <vector>

namespace cf
{
namespace bench
{
inline TriangleMesh::Pointer
Sphere(double radius, int resolution)
{
  auto sphere = vtkSmartPointer<vtkSphereSource>::New();
  sphere->SetRadius(radius);
  sphere->SetThetaResolution(resolution);
  sphere->SetPhiResolution(resolution);
  sphere->Update();
  return PolyDataToTriangleMesh(sphere->GetOutput());
}

inline TriangleMesh::Pointer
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

inline TriangleMesh::Pointer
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

struct RegistrationPair
{
  TriangleMesh::Pointer Template, Subject;
};

/** 0: cranium-like pair, 1: face-like pair. */
inline RegistrationPair
MakeRegistrationPair(int which)
{
  if (which == 0)
  {
    return { Sphere(40.0, 60), BumpyEllipsoid(426) };
  }
  return { FrontHalf(*Sphere(40.0, 108)), BumpyEllipsoid(246) };
}
} // namespace bench
} // namespace cf

#endif
