#ifndef cfSkullFaceModelSkull_h
#define cfSkullFaceModelSkull_h

// cfTriangleMesh.h first: it includes the system Eigen before any ITK header (Documentation/Architecture.md).
#include "cfTriangleMesh.h"

#include "cfCraniofacialSurfacesFittingFilter.h"
#include "cfCraniofacialTemplateFittingFilter.h"
#include "cfShapeRepresenter.h"

#include <map>
#include <string>
#include <vector>

namespace cf
{
/** \file
 * A subject's skull as the bone segments of a skull-face model, in the correspondence of the model's templates,
 * whether the skull comes as a CT (CraniofacialTemplateFittingFilter), as raw surfaces or as fitted meshes
 * (CraniofacialSurfacesFittingFilter). The caller sets the fitter's inputs and observers; these functions make the
 * model's decisions: which parts, which vertex counts, which outputs.
 * \ingroup CranioFacePipeline */

/** Throws naming `modelName` when the model is not a skull-face model (no cranium or no face segment). */
void
RequireSkullFaceModel(const ShapeRepresenter & model, const std::string & modelName);

/** The bone parts (cranium, mandible) the model has a segment for. */
std::vector<CraniofacialPart>
ModelBoneParts(const ShapeRepresenter & model);

/** Before a CT's fits: throws, naming the templates' folder, when a bone template has another vertex count than the
 * model's segment (the model was built with other templates). */
void
RequireModelTemplates(const CraniofacialTemplates & templates, const ShapeRepresenter & model);

/** Fitted or raw: a given surface with the model's vertex count passes through, onto another one the template is
 * fitted. Sets each given part's fitted vertex count from the model; throws when the model has no such segment. */
void
SetModelFittedNumberOfPoints(CraniofacialSurfacesFittingFilter & fitter, const ShapeRepresenter & model);

/** After Update(): the fitted bone meshes by segment name, the parts that were given. */
std::map<std::string, TriangleMesh::Pointer>
ModelSkullSegments(CraniofacialSurfacesFittingFilter & fitter);

/** After Update(): the fitted bone meshes by segment name, every bone part the model has. */
template <typename TImage>
std::map<std::string, TriangleMesh::Pointer>
ModelSkullSegments(CraniofacialTemplateFittingFilter<TImage> & fitter, const ShapeRepresenter & model)
{
  std::map<std::string, TriangleMesh::Pointer> skull;
  for (const CraniofacialPart part : ModelBoneParts(model))
  {
    skull[CraniofacialPartName(part)] = fitter.GetOutput(part);
  }
  return skull;
}
} // namespace cf

#endif
