#include "cfSkullFaceModelSkull.h"

#include "cfMacro.h"

namespace cf
{
namespace
{
constexpr CraniofacialPart BoneParts[] = { CraniofacialPart::Cranium, CraniofacialPart::Mandible };
}

void
RequireSkullFaceModel(const ShapeRepresenter & model, const std::string & modelName)
{
  for (const char * segment : { "cranium", "face" })
  {
    if (model.GetSegmentIndex(segment) < 0)
    {
      cfThrowMacro(modelName << ": not a skull-face model (no segment '" << segment << "')");
    }
  }
}

std::vector<CraniofacialPart>
ModelBoneParts(const ShapeRepresenter & model)
{
  std::vector<CraniofacialPart> parts;
  for (const CraniofacialPart part : BoneParts)
  {
    if (model.GetSegmentIndex(CraniofacialPartName(part)) >= 0)
    {
      parts.push_back(part);
    }
  }
  return parts;
}

void
RequireModelTemplates(const CraniofacialTemplates & templates, const ShapeRepresenter & model)
{
  for (const CraniofacialPart part : ModelBoneParts(model))
  {
    const auto s = static_cast<unsigned>(model.GetSegmentIndex(CraniofacialPartName(part)));
    templates.RequireNumberOfPoints(part, model.GetSegmentTemplateNumberOfPoints(s), "the model's");
  }
}

void
SetModelFittedNumberOfPoints(CraniofacialSurfacesFittingFilter & fitter, const ShapeRepresenter & model)
{
  for (const CraniofacialPart part : BoneParts)
  {
    if (fitter.GetSurface(part))
    {
      const unsigned s = model.RequireSegment(CraniofacialPartName(part));
      fitter.SetFittedNumberOfPoints(part, model.GetSegmentTemplateNumberOfPoints(s));
    }
  }
}

std::map<std::string, TriangleMesh::Pointer>
ModelSkullSegments(CraniofacialSurfacesFittingFilter & fitter)
{
  std::map<std::string, TriangleMesh::Pointer> skull;
  for (const CraniofacialPart part : BoneParts)
  {
    if (fitter.GetSurface(part))
    {
      skull[CraniofacialPartName(part)] = fitter.GetOutput(part);
    }
  }
  return skull;
}
} // namespace cf
