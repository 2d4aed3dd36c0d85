#include "cfSoftTissueDepth.h"

#include "cfMeshMeasures.h"
#include "cfTriangleMeshPointLocator.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cf
{
double
MedianSoftTissueDepth(const TriangleMesh & skin, const std::vector<const TriangleMesh *> & bone,
                      std::size_t maximumSamples)
{
  TriangleMesh::ConstPointer all;
  for (const TriangleMesh * b : bone)
  {
    if (b && b->GetNumberOfTriangles() > 0)
    {
      all = all ? TriangleMesh::ConstPointer(AppendMeshes(*all, *b)) : TriangleMesh::ConstPointer(b);
    }
  }
  const auto n = static_cast<std::size_t>(skin.GetNumberOfPoints());
  if (!all || n == 0 || maximumSamples == 0)
  {
    return std::numeric_limits<double>::infinity();
  }
  const std::size_t            samples = std::min(n, maximumSamples);
  TriangleMesh::PointArrayType queries(static_cast<Eigen::Index>(samples), 3);
  for (std::size_t k = 0; k < samples; ++k)
  {
    queries.row(static_cast<Eigen::Index>(k)) = skin.GetPoints().row(static_cast<Eigen::Index>(k * n / samples));
  }
  auto locator = TriangleMeshPointLocator::New();
  locator->Build(*all);
  std::vector<TriangleMeshPointLocator::Result> closest;
  locator->FindClosestPoints(queries, closest);
  std::vector<double> depth(samples);
  for (std::size_t k = 0; k < samples; ++k)
  {
    depth[k] = std::sqrt(closest[k].SquaredDistance);
  }
  std::nth_element(depth.begin(), depth.begin() + static_cast<std::ptrdiff_t>(samples / 2), depth.end());
  return depth[samples / 2];
}
} // namespace cf
