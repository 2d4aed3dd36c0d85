#ifndef cfSoftTissueDepth_h
#define cfSoftTissueDepth_h

// cfTriangleMesh.h first: it includes the system Eigen before any ITK header (Documentation/Architecture.md).
#include "cfTriangleMesh.h"

#include <cstddef>
#include <vector>

namespace cf
{
/** \brief The median depth of the bone under the skin: over at most `maximumSamples` skin vertices (evenly spread in
 * the mesh's order), the distance to the closest point of the bone surfaces; infinite when there is no bone or no
 * skin.
 *
 * A head CT has soft tissue between skin and bone everywhere, so its median depth is several millimetres; in an MR
 * image the brightest tissue taken for bone (fat) lies right under the skin. Measured depths: CraniofacialSurfaces.md,
 * "Is it a head CT?".
 * \ingroup CranioFaceSurface */
double
MedianSoftTissueDepth(const TriangleMesh & skin, const std::vector<const TriangleMesh *> & bone,
                      std::size_t maximumSamples = 5000);
} // namespace cf

#endif
