#ifndef cfTemplateTestMeshes_h
#define cfTemplateTestMeshes_h

// Meshes that are not head parts, for the bad-input tests of the template builder (Modules/Pipeline/test) and of
// BuildCraniofacialTemplates (Testing/Regression/Templates). Header-only, tests only.
#include "cfTriangleMesh.h"

#include <cmath>

namespace cf
{
namespace test
{
/** An open spherical cap of radius 90 mm (polar angle up to 1.2 rad), centred 20 mm below the origin: head-sized,
 * but no cranium. */
inline TriangleMesh::Pointer
SphereCap(int n = 50)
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

#endif
