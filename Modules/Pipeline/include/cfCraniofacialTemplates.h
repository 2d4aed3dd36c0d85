#ifndef cfCraniofacialTemplates_h
#define cfCraniofacialTemplates_h

// cfTriangleMesh.h first: it includes the system Eigen before any ITK header (Documentation/Architecture.md).
#include "cfTriangleMesh.h"

#include "cfMeshToMeshRegistrationFilter.h"

#include <array>
#include <string>

namespace cf
{
/** The three parts a subject is described by, in the order of every CranioFace cohort and model. */
enum class CraniofacialPart : unsigned int
{
  Cranium = 0,
  Mandible = 1,
  Face = 2
};
constexpr unsigned int NumberOfCraniofacialParts = 3;

/** "cranium", "mandible", "face". */
const char *
CraniofacialPartName(CraniofacialPart part);

/** \class CraniofacialTemplates
 * \brief The generic template meshes (cranium, mandible, face) and the landmarks placed on each.
 *
 * Read from a templates folder as `HeadPhantom --template` writes it (cranium_template.vtk, mandible_template.vtk,
 * face_template.vtk, landmarks.mrk.json and template.json, which says on which mesh each landmark lies). Landmarks
 * pair with a subject's by label, one part at a time: a soft-tissue landmark guides only the face fit.
 * \ingroup CranioFacePipeline
 */
struct CraniofacialTemplates
{
  std::array<TriangleMesh::Pointer, NumberOfCraniofacialParts> Meshes;
  std::array<LandmarkList, NumberOfCraniofacialParts>          Landmarks;
  std::string                                                  Folder; ///< where they were read from

  const TriangleMesh *
  GetMesh(CraniofacialPart part) const
  {
    return Meshes[static_cast<unsigned int>(part)];
  }
  const LandmarkList &
  GetLandmarks(CraniofacialPart part) const
  {
    return Landmarks[static_cast<unsigned int>(part)];
  }

  /** Reads a templates folder; throws itk::ExceptionObject naming the file and the problem (missing mesh, a mesh
   * that is not triangles, template.json naming a mesh that is not one of the three). */
  static CraniofacialTemplates
  Read(const std::string & folder);
};

/** The landmarks of `subject` whose labels are among `templateLandmarks`' (same order as the subject's). */
LandmarkList
SelectLandmarksByLabel(const LandmarkList & subject, const LandmarkList & templateLandmarks);
} // namespace cf

#endif
