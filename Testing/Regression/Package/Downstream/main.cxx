// A downstream program built against an installed CranioFace: a 2 mm cube as a TriangleMesh.
#include "cfMeshMeasures.h"
#include "cfTriangleMesh.h"

#include <iostream>

int
main()
{
  auto                             mesh = cf::TriangleMesh::New();
  cf::TriangleMesh::PointArrayType p(8, 3);
  for (int i = 0; i < 8; ++i)
  {
    p.row(i) << 2.0 * (i & 1), 2.0 * ((i >> 1) & 1), 2.0 * ((i >> 2) & 1);
  }
  cf::TriangleMesh::TriangleArrayType t(12, 3);
  t << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5;
  mesh->SetPoints(p);
  mesh->SetTriangles(t);
  std::cout << "volume " << cf::ComputeEnclosedVolume(*mesh) << std::endl;
  return cf::ComputeEdgeTopology(*mesh).IsClosedManifold() ? 0 : 1;
}
