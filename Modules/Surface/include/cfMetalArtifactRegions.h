#ifndef cfMetalArtifactRegions_h
#define cfMetalArtifactRegions_h

// cfTriangleMesh.h first: it includes the system Eigen before any ITK header (Documentation/Architecture.md).
#include "cfTriangleMesh.h"

#include "itkImage.h"

#include <array>
#include <vector>

namespace cf
{
/** \brief Where metal (dental fillings, crowns, implants) may have thrown streaks: a box in the image's continuous
 * index space around one piece of metal, widened by a radius within the slices and a margin across them (streaks run
 * in the acquisition plane, i.e. within the slices the metal lies in). \ingroup CranioFaceSurface */
struct MetalArtifactRegion
{
  std::array<double, 3> Low{ { 0.0, 0.0, 0.0 } }, High{ { 0.0, 0.0, 0.0 } };
  std::int64_t          NumberOfMetalVoxels{ 0 };
};

/** The metal of `image` (26-connected pieces of at least 3 voxels at or above `metalThreshold`, in the data's units)
 * and the region around each: `inPlaneRadius` mm along the first two index axes, `sliceMargin` mm along the third.
 * Needs one byte a voxel while it runs, and nothing when no voxel reaches the threshold. */
template <typename TImage>
std::vector<MetalArtifactRegion>
FindMetalArtifactRegions(const TImage * image, double metalThreshold, double inPlaneRadius, double sliceMargin);

/** `mesh` without the triangles that have a vertex inside one of the regions (physical points mapped into `image`'s
 * index space). Point data follows the kept points. */
template <typename TImage>
TriangleMesh::Pointer
RemoveMetalArtifactRegions(const TriangleMesh & mesh, const TImage * image,
                           const std::vector<MetalArtifactRegion> & regions);

extern template std::vector<MetalArtifactRegion>
FindMetalArtifactRegions(const itk::Image<short, 3> *, double, double, double);
extern template std::vector<MetalArtifactRegion>
FindMetalArtifactRegions(const itk::Image<unsigned short, 3> *, double, double, double);
extern template std::vector<MetalArtifactRegion>
FindMetalArtifactRegions(const itk::Image<float, 3> *, double, double, double);
extern template TriangleMesh::Pointer
RemoveMetalArtifactRegions(const TriangleMesh &, const itk::Image<short, 3> *,
                           const std::vector<MetalArtifactRegion> &);
extern template TriangleMesh::Pointer
RemoveMetalArtifactRegions(const TriangleMesh &, const itk::Image<unsigned short, 3> *,
                           const std::vector<MetalArtifactRegion> &);
extern template TriangleMesh::Pointer
RemoveMetalArtifactRegions(const TriangleMesh &, const itk::Image<float, 3> *,
                           const std::vector<MetalArtifactRegion> &);
} // namespace cf

#endif
