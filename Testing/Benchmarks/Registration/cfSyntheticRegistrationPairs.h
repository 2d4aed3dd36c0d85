#ifndef cfSyntheticRegistrationPairs_h
#define cfSyntheticRegistrationPairs_h

// The synthetic template/subject pairs of the registration benchmarks, of the sizes the issue names:
//   cranium-like: closed 3.5k-vertex sphere template onto a ≈180k-vertex bumpy ellipsoid;
//   face-like:    open 5.7k-vertex template (front half of a sphere) onto a ≈60k-vertex bumpy ellipsoid.
#include "cfSyntheticMeshes.h"

namespace cf
{
namespace bench
{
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
    return { test::Sphere(40.0, 60), test::BumpyEllipsoid(426) };
  }
  return { test::FrontHalf(*test::Sphere(40.0, 108)), test::BumpyEllipsoid(246) };
}
} // namespace bench
} // namespace cf

#endif
