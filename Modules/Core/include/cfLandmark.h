#ifndef cfLandmark_h
#define cfLandmark_h

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace cf
{
/** A named point in physical LPS millimetres: a Slicer markup control point, a template's or a subject's
 * landmark, a shape model's landmark, a phantom's ground-truth landmark. The one landmark type of CranioFace; lists
 * of them pair by label (PairLandmarksByLabel).
 *
 * A landmark may be bound to a vertex, so that it is the same anatomical point on every mesh in correspondence:
 * Segment names the mesh (a part's name, CraniofacialPartName's, or a shape model's segment) and Vertex is the
 * vertex's index in it. A free point (a markup, a subject's landmark) has an empty Segment and Vertex -1. A shape
 * model's landmarks are bound only (their position is that of the vertex in whichever shape); the phantom's give the
 * vertex and its position in the subject.
 * \ingroup CranioFaceCore */
struct Landmark
{
  std::string           Label;
  std::array<double, 3> Position{ { 0.0, 0.0, 0.0 } };
  std::string           Description;
  std::string           Segment;      ///< the mesh or model segment it is a vertex of; empty for a free point
  std::int64_t          Vertex{ -1 }; ///< its vertex index in Segment; -1 when not bound to a vertex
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

/** The same labels at the same positions, in the same order: setting `a` where `b` is set changes nothing. */
bool
SameLabelsAndPositions(const LandmarkList & a, const LandmarkList & b);
} // namespace cf

#endif
