#ifndef cfSyntheticMeshes_h
#define cfSyntheticMeshes_h

// Synthetic meshes shared by the module tests, the regression tests and the benchmarks. Each generator always
// makes the same mesh (same vertices in the same order), so the figures the tests print stay comparable.
#include "cfTriangleMesh.h"

namespace cf
{
namespace test
{
/** vtkSphereSource's sphere of `radius` around the origin with `resolution` steps in theta and in phi
 * (single-precision points, as VTK makes them, and its Normals array). */
TriangleMesh::Pointer
Sphere(double radius, int resolution);

/** Sphere(radius, resolution) with every point scaled by 1 + amplitude · sin(xWaves · x / radius) ·
 * cos(yWaves · y / radius): a closed surface with smooth bumps. */
TriangleMesh::Pointer
BumpySphere(double radius, int resolution, double amplitude, double xWaves, double yWaves);

/** A head-sized bumpy ellipsoid (semi-axes about 46, 40 and 34 mm, centred at (2, -1, 3)): the unit sphere's
 * points moved radially by a smooth field, then stretched. */
TriangleMesh::Pointer
BumpyEllipsoid(int resolution);

/** The triangles of `mesh` whose three vertices have x > 0: an open surface, like a face template. */
TriangleMesh::Pointer
FrontHalf(const TriangleMesh & mesh);

/** An open spherical cap of radius 90 mm (polar angle up to 1.2 rad), centred 20 mm below the origin: head-sized,
 * but no cranium (the bad-input tests of the template builder). */
TriangleMesh::Pointer
SphereCap(int n = 50);
} // namespace test
} // namespace cf

#endif
