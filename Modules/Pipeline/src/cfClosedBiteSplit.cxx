#include "cfClosedBiteSplit.h"

namespace cf
{
BoneSeparation
SplitClosedBite(TemplateBoneSplitFilter & split, const BoneSeparation & bone, const TriangleMesh * otherBone,
                const CraniofacialTemplates & templates, const FieldOfView & field, const std::string & inputName)
{
  split.SetInputBone(bone.Cranium, bone.Mandible, otherBone);
  split.SetInputName(inputName + " bone surface");
  split.GetRegistrationFilter()->SetSubjectFieldOfView(field);
  split.SetTemplates(templates.GetMesh(CraniofacialPart::Cranium), templates.GetMesh(CraniofacialPart::Mandible));
  split.Update();
  return { split.GetCraniumOutput(), split.GetMandibleOutput(), "templates fitted together (closed bite)" };
}
} // namespace cf
