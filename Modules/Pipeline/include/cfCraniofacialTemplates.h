#ifndef cfCraniofacialTemplates_h
#define cfCraniofacialTemplates_h

// cfTriangleMesh.h first: it includes the system Eigen before any ITK header (Documentation/Architecture.md).
#include "cfTriangleMesh.h"

#include "cfCraniofacialPart.h"
#include "cfMeshToMeshRegistrationFilter.h"

#include <array>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace cf
{
/** \class CraniofacialTemplates
 * \brief The generic template meshes (cranium, mandible, face) and the landmarks placed on each.
 *
 * Read from a templates folder as `HeadPhantom --templates` and `BuildCraniofacialTemplates` write it
 * (cranium_template.vtk, mandible_template.vtk, face_template.vtk, landmarks.mrk.json and template.json, which says
 * on which mesh each landmark lies and names the face regions). Landmarks pair with a subject's by label, one part at
 * a time: a soft-tissue landmark guides only the face fit.
 * \ingroup CranioFacePipeline
 */
struct CraniofacialTemplates
{
  std::array<TriangleMesh::Pointer, NumberOfCraniofacialParts> Meshes;
  std::array<LandmarkList, NumberOfCraniofacialParts>          Landmarks;
  std::string                                                  Folder; ///< where they were read from
  /** Per-landmark description (template.json's "description"), by label; may be empty. */
  std::map<std::string, std::string> LandmarkDescriptions;
  /** The face mesh's region labels and their names (template.json's "regions"), and the point array holding them. */
  std::vector<std::pair<int, std::string>> Regions;
  std::string                              RegionArrayName{ "region" };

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

  /** Throws, naming the folder, when the part's template does not have `count` vertices: meshes (or a model) in
   * correspondence with other templates than these. `what` names the count's owner, e.g. "the model's". */
  void
  RequireNumberOfPoints(CraniofacialPart part, TriangleMesh::IndexType count, const std::string & what) const;

  /** Reads a templates folder; throws itk::ExceptionObject naming the file and the problem (missing mesh, a mesh
   * that is not triangles, template.json naming a mesh that is not one of the three). */
  static CraniofacialTemplates
  Read(const std::string & folder);

  /** Writes a templates folder that Read() and every --templates option read: the three meshes (`meshExtension`:
   * .vtk, .vtp, .stl, .ply or .obj; only .vtk, .vtp and .ply keep the region array), landmarks.mrk.json and
   * template.json (format, meshes, vertex counts, regions, and per landmark its mesh, description, position and
   * closest vertex). The folder is written under a temporary name and renamed when complete; an existing non-empty
   * folder is an error naming it. `source` is recorded in template.json (what the templates were made from). */
  void
  Write(const std::string & folder, const std::string & meshExtension = ".vtk", const std::string & source = "") const;
};

/** A template in correspondence with a subject's mesh: the same vertices, fitted (a "Valid" point array, when there
 * is one, says which vertices have a real counterpart). */
struct FittedTemplate
{
  const TriangleMesh * Template{ nullptr };
  const TriangleMesh * Fitted{ nullptr };
};

/** Where `fit` put its template's vertices [first, first + count) (count < 0: to the last vertex): the similarity
 * (least squares over their valid vertices, Umeyama) that maps them onto the same fitted vertices. Returns false, and
 * leaves `matrix` and `offset` alone, when fewer than 3 of them are valid or the meshes do not correspond. */
bool
GetFittedTemplateSimilarity(const FittedTemplate & fit, TriangleMesh::IndexType first, TriangleMesh::IndexType count,
                            Eigen::Matrix3d & matrix, Eigen::Vector3d & offset);

/** Where a fit put its template, or a part of it: the similarity (least squares over the valid vertices, Umeyama)
 * that maps vertices [first, first + count) of `fit`'s template onto the same vertices of its output; count < 0: to
 * the last vertex. Not the fit's own global similarity, which may take a different share of the motion than its
 * deformation does (on a skull without vault it can turn by degrees while the deformation turns back). With fewer
 * than 3 valid vertices, the fit's global similarity. Valid after the fit's Update(). */
void
GetFittedPartSimilarity(const MeshToMeshRegistrationFilter & fit, TriangleMesh::IndexType first,
                        TriangleMesh::IndexType count, Eigen::Matrix3d & matrix, Eigen::Vector3d & offset);

/** The generic templates share one head frame, so where the cranium's fit put the cranium template places the
 * mandible and the face too: `part` gets that similarity (GetFittedPartSimilarity over the whole template of
 * `cranium`, or over vertices [first, first + count) of it, e.g. the mandible's share of the cranium and mandible
 * templates fitted together) as its initial pose, when `part` would otherwise search for its own (Start PoseSearch; a
 * partial face patch or a mandible alone is far less distinctive than the skull). Otherwise the initial pose is
 * removed. Cheap to call again: the same pose does not re-run the fit. */
void
StartFromCraniumPose(const MeshToMeshRegistrationFilter & cranium, MeshToMeshRegistrationFilter & part,
                     TriangleMesh::IndexType first = 0, TriangleMesh::IndexType count = -1);

/** The face's fit starts from the face template carried by the bones' fits (CarryWithFits) rather than from the
 * cranium's pose, when the fits can carry it (CanCarry): the default of CraniofacialTemplateFittingFilter and
 * CraniofacialSurfacesFittingFilter. */
constexpr bool FaceStartsFromBonesByDefault = true;

/** A template carried onto a subject, in the template's frame, and the similarity that places it. */
struct CarriedTemplate
{
  TriangleMesh::Pointer Mesh;      ///< the template's vertices carried, mapped back by the similarity
  LandmarkList          Landmarks; ///< the template's landmarks, likewise
  Eigen::Matrix3d       Matrix{ Eigen::Matrix3d::Identity() };
  Eigen::Vector3d       Offset{ Eigen::Vector3d::Zero() };
};

/** `templateMesh` and its `landmarks` carried onto the subject by other templates' fits: the thin-plate spline (ITK's
 * ThinPlateSplineKernelTransform, kernel |r| and the affine part) that takes `controlPoints` farthest-point samples of
 * the fits' valid vertices from their template positions to their fitted ones. Returned in the template's frame with
 * the similarity S that places it (where the first fit, the cranium's, put its template: least squares over its
 * valid vertices, as GetFittedPartSimilarity): a fit started from Mesh with S as its
 * initial pose lays its octree over the template in its own frame, so it does not depend on the scanner's. The face's
 * fit starts from the face template carried by the bones' fits: soft tissue follows bone, so the face starts in the
 * skull's correspondence instead of a similarity's, from which the distance terms let it slide along the skin.
 * Throws one line when the fits have fewer than 10 valid vertices between them, or the first fewer than 3. */
CarriedTemplate
CarryWithFits(const std::vector<FittedTemplate> & fits, const TriangleMesh & templateMesh,
              const LandmarkList & landmarks, unsigned controlPoints = 200);

/** Whether fitted templates can carry another (CarryWithFits): each has a real counterpart for at least
 * CarryMinimumValidFraction of its vertices, and those lie within CarryMaximumMeanDistance (mm) of the subject on
 * average (the "Distance" array; a mesh given fitted without one counts as exact). A carried template is only as good
 * as the fits that carry it: a skull fitted a few millimetres off (generic templates on a real skull, a scan without
 * the vault) would carry its error onto the face, which the face's fit then could not take back along the skin. */
constexpr double CarryMinimumValidFraction = 0.9;
constexpr double CarryMaximumMeanDistance = 0.5;
bool
CanCarry(const std::vector<FittedTemplate> & fits);

/** `fit` set to start from `carried` (moving mesh, moving landmarks, initial pose); the same carried template again
 * does not re-run it. */
void
StartFromCarriedTemplate(const CarriedTemplate & carried, MeshToMeshRegistrationFilter & fit);
} // namespace cf

#endif
