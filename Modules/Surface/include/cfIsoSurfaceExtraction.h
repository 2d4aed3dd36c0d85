#ifndef cfIsoSurfaceExtraction_h
#define cfIsoSurfaceExtraction_h

#include "cfTriangleMesh.h"

#include <Eigen/Core>

#include <functional>

class vtkImageData;

namespace cf
{
/** \brief Runs VTK's flying edges on a volume given in *index space* (origin 0, spacing 1, identity direction)
 * and returns the surface mapped to physical space by p = firstVoxel + indexToPhysical · ijk.
 *
 * Working in index space lets the caller wrap an ITK buffer without copying and apply ITK's full
 * index-to-physical matrix (spacing and direction cosines) once per output point. Triangles are ordered so
 * that their right-hand normals point toward values below the iso-value (outward for bone and skin), also
 * when det(indexToPhysical) < 0. Flying edges already merges the vertices shared by neighbouring cubes.
 * The result replaces the geometry of `output` (moved in, not copied: a head CT's mesh is tens of MB).
 * `progress`, when set, receives fractions in [0, 1].
 * \ingroup CranioFaceSurface */
void
ExtractIsoSurface(vtkImageData * indexSpaceImage, double isoValue, const Eigen::Matrix3d & indexToPhysical,
                  const Eigen::Vector3d & firstVoxel, TriangleMesh & output,
                  const std::function<void(double)> & progress = {});
} // namespace cf

#endif
