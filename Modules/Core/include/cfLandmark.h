#ifndef cfLandmark_h
#define cfLandmark_h

#include <array>
#include <string>
#include <vector>

namespace cf
{
/** A named point in physical LPS millimetres: a Slicer markup control point, a template's or a subject's
 * landmark. The one landmark type of CranioFace; lists of them pair by label (PairLandmarksByLabel).
 * \ingroup CranioFaceCore */
struct Landmark
{
  std::string           Label;
  std::array<double, 3> Position{ { 0.0, 0.0, 0.0 } };
  std::string           Description;
};
using LandmarkList = std::vector<Landmark>;

/** Two landmark lists paired by label. \ingroup CranioFaceCore */
struct LandmarkPairs
{
  LandmarkList First;  ///< the landmarks of the first list that the second has, in the first's order
  LandmarkList Second; ///< their partners: Second[k] has First[k]'s label
  /** The labels of either list the other lacks: the first's in its order, then the second's in label order. */
  std::vector<std::string> Unpaired;
};

/** Pairs `first` and `second` by label. A label that pairs and appears twice in one list is ambiguous: throws naming
 * the list (`firstName`, `secondName`, e.g. the files) and the label. The one pairing rule of CranioFace: the fits
 * pair template and subject landmarks with it, the templates split a subject's landmarks by part with it. */
LandmarkPairs
PairLandmarksByLabel(const LandmarkList & first, const LandmarkList & second,
                     const std::string & firstName = "first landmarks",
                     const std::string & secondName = "second landmarks");
} // namespace cf

#endif
