#ifndef cfVoxelConnectivity_h
#define cfVoxelConnectivity_h

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

namespace cf
{
/** \brief A view of a contiguous 8-bit volume (x fastest, as ITK stores images), edited in place by the
 * functions below.
 *
 * Why not itk::ConnectedComponentImageFilter: on a 512×512×300 CT its label image alone is 8 bytes a voxel
 * (630 MB, four times the CT itself), against the 2.5× budget of CraniofacialSurfaces. These functions work
 * in the one 8-bit mask, marking states by value. Single-threaded and in index order, hence deterministic.
 * \ingroup CranioFaceSurface */
struct VoxelVolume
{
  std::uint8_t *              Data{ nullptr };
  std::array<std::int64_t, 3> Size{ { 0, 0, 0 } };
  std::int64_t
  NumberOfVoxels() const
  {
    return Size[0] * Size[1] * Size[2];
  }
};

enum class VoxelConnectivity
{
  Face, ///< 6 neighbours
  Full  ///< 26 neighbours
};

/** Replaces `from` by `to` in every voxel reachable from the seeds through voxels holding `from`; seeds not
 * holding `from` are skipped. Returns the number of voxels changed. \ingroup CranioFaceSurface */
std::int64_t
FloodFill(VoxelVolume & volume, const std::vector<std::int64_t> & seeds, std::uint8_t from, std::uint8_t to,
          VoxelConnectivity connectivity);

/** One connected component: a voxel of it (the first in index order), its size, the mean of its voxel
 * indices and its index bounding box {imin, imax, jmin, jmax, kmin, kmax}. */
struct VoxelComponent
{
  std::int64_t                Seed{ -1 };
  std::int64_t                Size{ 0 };
  std::array<double, 3>       Centroid{ { 0.0, 0.0, 0.0 } };
  std::array<std::int64_t, 6> Bounds{ { 0, -1, 0, -1, 0, -1 } };
};

/** Finds the connected components of the voxels holding `value`, marking each visited voxel `visited`
 * (≠ value). Returns the components by decreasing size (ties: smaller seed first). \ingroup CranioFaceSurface */
std::vector<VoxelComponent>
FindComponents(VoxelVolume & volume, std::uint8_t value, std::uint8_t visited, VoxelConnectivity connectivity);

/** Grows labels into the voxels holding `unassigned` (breadth-first, from every voxel whose value is in
 * `labels`): each such voxel takes the label that reaches it first, i.e. a geodesic Voronoi partition.
 * Returns the number of voxels assigned. \ingroup CranioFaceSurface */
std::int64_t
GrowLabels(VoxelVolume & volume, const std::vector<std::uint8_t> & labels, std::uint8_t unassigned,
           VoxelConnectivity connectivity);

/** Which thin parts of the tissue (detached from the head by the skin's opening) are not the head. Either test
 * true removes the part; with neither set, every detached part is removed. \ingroup CranioFaceSurface */
struct ThinPartRule
{
  /** Is this voxel (index) too far from the head's bone? */
  std::function<bool(std::int64_t)> FarFromHead;
  /** Is this whole part too large to be an ear or a nostril rim? */
  std::function<bool(const VoxelComponent &)> TooLarge;
};

/** The outer-skin mask, computed in place: on entry 1 marks tissue (voxels at or above the skin threshold)
 * and 0 the rest; on return 1 marks the inside of the outer skin and 0 the outside. Keeps the largest
 * 26-connected tissue part (after an opening by the ellipsoid of `openingRadius` voxels along each axis, when
 * not all 0, that detaches a head-rest, a tube or a wire; what the opening shaved off within that radius of the kept
 * part is put back, and with a `thinParts` rule set, so is every thin part it took away that the rule does not
 * reject: ears and nostril rims stay, what reaches away from the head or is too large goes) and, with
 * `fillCavities`, counts whatever a face-connected flood of the background from the volume border does not reach as
 * inside. Returns the voxels of the kept part (before filling). `progress`, when set, receives fractions
 * in [0, 1]. Needs no memory beyond the mask itself unless the opening is asked for.
 * Shared by OuterSkinMaskImageFilter and OuterSkinGreyImageFilter. \ingroup CranioFaceSurface */
std::int64_t
OuterSkinMaskInPlace(VoxelVolume & volume, const std::array<unsigned int, 3> & openingRadius, bool fillCavities,
                     const std::function<void(float)> & progress = {}, const ThinPartRule & thinParts = {});

/** A radius in mm as whole voxels along each axis of a grid with this spacing (0 where it is under half a voxel). */
inline std::array<unsigned int, 3>
VoxelRadii(double millimetres, const double spacing[3])
{
  std::array<unsigned int, 3> r{ { 0, 0, 0 } };
  for (unsigned a = 0; a < 3; ++a)
  {
    r[a] = millimetres > 0.0 ? static_cast<unsigned int>(std::lround(millimetres / spacing[a])) : 0u;
  }
  return r;
}

/** Index of voxel (i, j, k). */
inline std::int64_t
VoxelIndex(const VoxelVolume & v, std::int64_t i, std::int64_t j, std::int64_t k)
{
  return i + v.Size[0] * (j + v.Size[1] * k);
}
} // namespace cf

#endif
