#ifndef cfCraniofacialPart_h
#define cfCraniofacialPart_h

#include <string>

namespace cf
{
/** The three parts a subject is described by, in the order of every CranioFace cohort, model and templates folder:
 * the cranium, the mandible and the face (the soft tissue: the skin's surface, of which the face template covers the
 * front). The one vocabulary of the parts; their names are CraniofacialPartName's. \ingroup CranioFaceCore */
enum class CraniofacialPart : unsigned int
{
  Cranium = 0,
  Mandible = 1,
  Face = 2
};
constexpr unsigned int NumberOfCraniofacialParts = 3;

/** "cranium", "mandible", "face": the names of the parts in files, models (segments) and messages. */
const char *
CraniofacialPartName(CraniofacialPart part);
/** The part named `name` (CraniofacialPartName's); throws naming the valid names otherwise. */
CraniofacialPart
CraniofacialPartFromName(const std::string & name);
} // namespace cf

#endif
