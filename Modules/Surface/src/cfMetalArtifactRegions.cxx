#include "cfMetalArtifactRegions.h"

#include "cfMeshMeasures.h"
#include "cfVoxelConnectivity.h"

#include <algorithm>

namespace cf
{
template <typename TImage>
std::vector<MetalArtifactRegion>
FindMetalArtifactRegions(const TImage * image, double metalThreshold, double inPlaneRadius, double sliceMargin)
{
  std::vector<MetalArtifactRegion> regions;
  const auto *                     v = image->GetBufferPointer();
  const auto                       region = image->GetBufferedRegion();
  const auto                       n = static_cast<std::int64_t>(region.GetNumberOfPixels());
  if (v == nullptr ||
      !std::any_of(v, v + n, [metalThreshold](auto x) { return static_cast<double>(x) >= metalThreshold; }))
  {
    return regions;
  }
  std::vector<std::uint8_t> mask(static_cast<size_t>(n));
  for (std::int64_t i = 0; i < n; ++i)
  {
    mask[static_cast<size_t>(i)] = static_cast<double>(v[i]) >= metalThreshold ? 1 : 0;
  }
  const auto  size = region.GetSize();
  VoxelVolume vol{
    mask.data(),
    { { static_cast<std::int64_t>(size[0]), static_cast<std::int64_t>(size[1]), static_cast<std::int64_t>(size[2]) } }
  };
  const auto & spacing = image->GetSpacing();
  const double widen[3] = { inPlaneRadius / spacing[0], inPlaneRadius / spacing[1], sliceMargin / spacing[2] };
  for (const auto & c : FindComponents(vol, 1, 2, VoxelConnectivity::Full))
  {
    if (c.Size < 3)
    {
      continue; // noise
    }
    MetalArtifactRegion r;
    r.NumberOfMetalVoxels = c.Size;
    for (unsigned a = 0; a < 2; ++a)
    {
      r.Low[a] = static_cast<double>(region.GetIndex(a) + c.Bounds[2 * a]) - widen[a];
      r.High[a] = static_cast<double>(region.GetIndex(a) + c.Bounds[2 * a + 1]) + widen[a];
    }
    // Across the slices: the metal's own slices, at most a filling's height (8 mm) about its centre; what else reaches
    // the threshold there (enamel brightened by the streaks) does not throw streaks of its own.
    const double halfHeight = std::min(0.5 * static_cast<double>(c.Bounds[5] - c.Bounds[4]), 4.0 / spacing[2]);
    r.Low[2] = static_cast<double>(region.GetIndex(2)) + c.Centroid[2] - halfHeight - widen[2];
    r.High[2] = static_cast<double>(region.GetIndex(2)) + c.Centroid[2] + halfHeight + widen[2];
    regions.push_back(r);
  }
  return regions;
}

template <typename TImage>
TriangleMesh::Pointer
RemoveMetalArtifactRegions(const TriangleMesh & mesh, const TImage * image,
                           const std::vector<MetalArtifactRegion> & regions)
{
  using IndexType = TriangleMesh::IndexType;
  std::vector<char> inside(static_cast<size_t>(mesh.GetNumberOfPoints()), 0);
  for (IndexType i = 0; i < mesh.GetNumberOfPoints(); ++i)
  {
    typename TImage::PointType p;
    for (unsigned a = 0; a < 3; ++a)
    {
      p[a] = mesh.GetPoints()(i, a);
    }
    const auto ci = image->template TransformPhysicalPointToContinuousIndex<double>(p);
    inside[static_cast<size_t>(i)] = std::any_of(regions.begin(), regions.end(), [&ci](const MetalArtifactRegion & r) {
      return ci[0] >= r.Low[0] && ci[0] <= r.High[0] && ci[1] >= r.Low[1] && ci[1] <= r.High[1] && ci[2] >= r.Low[2] &&
             ci[2] <= r.High[2];
    });
  }
  std::vector<IndexType> kept;
  const auto &           t = mesh.GetTriangles();
  for (IndexType f = 0; f < t.rows(); ++f)
  {
    if (!inside[static_cast<size_t>(t(f, 0))] && !inside[static_cast<size_t>(t(f, 1))] &&
        !inside[static_cast<size_t>(t(f, 2))])
    {
      kept.push_back(f);
    }
  }
  return ExtractTriangles(mesh, kept);
}

#define CF_INSTANTIATE_METAL(T)                                                                                        \
  template std::vector<MetalArtifactRegion> FindMetalArtifactRegions(                                                  \
    const itk::Image<T, 3> *, double, double, double);                                                                 \
  template TriangleMesh::Pointer RemoveMetalArtifactRegions(                                                           \
    const TriangleMesh &, const itk::Image<T, 3> *, const std::vector<MetalArtifactRegion> &);
CF_INSTANTIATE_METAL(short)
CF_INSTANTIATE_METAL(unsigned short)
CF_INSTANTIATE_METAL(float)
#undef CF_INSTANTIATE_METAL
} // namespace cf
