#include "cfCraniofacialPart.h"

#include "cfMacro.h"

namespace cf
{
const char *
CraniofacialPartName(CraniofacialPart part)
{
  switch (part)
  {
    case CraniofacialPart::Cranium:
      return "cranium";
    case CraniofacialPart::Mandible:
      return "mandible";
    case CraniofacialPart::Face:
      return "face";
  }
  return "?";
}

CraniofacialPart
CraniofacialPartFromName(const std::string & name)
{
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    if (name == CraniofacialPartName(CraniofacialPart(p)))
    {
      return CraniofacialPart(p);
    }
  }
  cfThrowMacro("'" << name << "' is not a part (cranium, mandible or face)");
}
} // namespace cf
