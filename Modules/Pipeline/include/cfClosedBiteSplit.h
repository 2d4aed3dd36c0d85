#ifndef cfClosedBiteSplit_h
#define cfClosedBiteSplit_h

// cfTriangleMesh.h first: it includes the system Eigen before any ITK header (Documentation/Architecture.md).
#include "cfTriangleMesh.h"

#include "cfCraniofacialTemplates.h"
#include "cfFieldOfView.h"
#include "cfTemplateBoneSplitFilter.h"

#include <string>

namespace cf
{
/** The cranium and mandible surfaces of a CT and how the mandible was separated (CraniofacialSurfaces' report). */
struct BoneSeparation
{
  const TriangleMesh * Cranium{ nullptr };
  const TriangleMesh * Mandible{ nullptr };
  std::string          Method;
};

/** A closed bite, where CraniofacialSurfacesFilter separated no mandible (`bone.Mandible` empty): the cranium and
 * mandible templates fitted together onto the skull split it. `split` (its observers and options the caller's) gets
 * the bone, the other bone the filter kept apart, the templates, the CT's field of view (for the pose search) and the
 * input's name for its errors; the result holds its outputs. \ingroup CranioFacePipeline */
BoneSeparation
SplitClosedBite(TemplateBoneSplitFilter & split, const BoneSeparation & bone, const TriangleMesh * otherBone,
                const CraniofacialTemplates & templates, const FieldOfView & field, const std::string & inputName);
} // namespace cf

#endif
