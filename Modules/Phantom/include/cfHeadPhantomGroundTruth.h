#ifndef cfHeadPhantomGroundTruth_h
#define cfHeadPhantomGroundTruth_h

#include "cfHeadPhantomScannerPose.h"
#include "cfHeadPhantomSubject.h"
#include "cfTriangleMesh.h"

#include "cfCraniofacialPart.h"
#include "cfLandmark.h"

#include <map>
#include <string>
#include <vector>

namespace cf
{
/** Face regions stored per vertex (point data array "region") on the face and skin meshes.
 * \ingroup CranioFacePhantom */
enum HeadPhantomFaceRegion : int
{
  RegionOther = 0, ///< skin outside the face (scalp, ears, neck below the face template)
  RegionForehead = 1,
  RegionEyes = 2,
  RegionNose = 3,
  RegionCheeks = 4,
  RegionLips = 5,
  RegionChin = 6,
  RegionJaw = 7,
  RegionBoundary = 8, ///< within 10 mm of the face template's border (and the neck under the chin)
  NumberOfFaceRegions = 9
};
const char *
HeadPhantomFaceRegionName(int region);

/** \class HeadPhantomCanonicalMeshes
 * \brief The canonical (mean-subject) surfaces, extracted once and shared by every subject.
 *
 * Each surface is the zero set of its HeadAnatomy field, extracted with vtkFlyingEdges3D on a fine grid
 * (1 mm), reduced to its largest connected component, oriented with outward
 * normals and projected onto the exact zero set by Newton steps along the field gradient. Templates are
 * quadric decimations (cranium 3500, mandible 1100, face 5800 vertices), projected again. The face is the
 * anterior part of the skin (y < -25 mm, -118 < z < 75 mm) with per-vertex region labels.
 *
 * Built on first use, or read from the on-disk cache (README.md, "Design choices", "Ground truth"); thread-safe.
 * Get() returns the process-wide instance.
 * \ingroup CranioFacePhantom
 */
class HeadPhantomCanonicalMeshes
{
public:
  static const HeadPhantomCanonicalMeshes &
  Get();

  TriangleMesh::Pointer Cranium, Mandible, Skin, Face;
  TriangleMesh::Pointer CraniumTemplate, MandibleTemplate, FaceTemplate;
  /** Point data "searchDirection" (3 components) on Skin, Face and FaceTemplate: the vertex normals smoothed
   * over ~12 mm, along which each vertex finds its subject's skin. */
  static constexpr const char * SearchDirectionName = "searchDirection";
  /** For each face vertex, its index in Skin (the face is a cut of the skin). */
  std::vector<TriangleMesh::IndexType> FaceToSkin;
  /** The phantom's landmarks, each a fixed vertex and hence the same anatomical point in every subject. Landmarks:
   * bound to the full-resolution meshes (Segment is the part's name, CraniofacialPartName's; "face" is the Skin, for
   * the soft-tissue landmarks) at their vertex's position. TemplateLandmarks: the same landmarks in the same order,
   * bound to the template meshes of their part (FaceTemplate for "face") at their template vertex's position. */
  LandmarkList Landmarks, TemplateLandmarks;

  static constexpr double CraniumSpacing = 1.0;
  static constexpr double SkinSpacing = 1.0;
  static constexpr int    CraniumTemplateVertices = 3500;
  static constexpr int    MandibleTemplateVertices = 1100;
  static constexpr int    FaceTemplateVertices = 5800;

private:
  HeadPhantomCanonicalMeshes();
};

/** \class HeadPhantomGroundTruth
 * \brief The ground truth of one subject: meshes in dense correspondence, landmarks and measures.
 *
 * Canonical vertices are carried to the subject by the subject's exact forward maps (cranium: phi;
 * mandible: jaw rotation then phi; skin: projection onto the subject's skin field, jaw weight, phi), so the
 * vertex index is the anatomical identity. With `fullResolution` false only the template-resolution meshes
 * are mapped (fast: what cohort statistics need); Cranium/Mandible/Skin/Face are then null.
 * \ingroup CranioFacePhantom
 */
class HeadPhantomGroundTruth
{
public:
  static HeadPhantomGroundTruth
  Compute(const HeadPhantomSubject & subject, bool fullResolution = true);

  TriangleMesh::Pointer Cranium, Mandible, Skin, Face;
  TriangleMesh::Pointer CraniumTemplate, MandibleTemplate, FaceTemplate;
  /** The canonical landmarks carried to the subject (HeadPhantomCanonicalMeshes::Landmarks, TemplateLandmarks):
   * the same labels, segments and vertices, at the subject's positions. */
  LandmarkList Landmarks, TemplateLandmarks;
  /** Anthropometric measures (mm): maximumCranialLength (g-op), maximumCranialBreadth (eu-eu),
   * bizygomaticBreadth (zy-zy), morphologicalFaceHeight (n-gn), bigonialBreadth (go-go), and soft-tissue
   * depths depthGlabella, depthNasion, depthRhinion, depthMidPhiltrum (from subspinale), depthUpperLip (from
   * prosthion), depthPogonion, depthMenton, depthInfraorbital (from the orbitales), depthZygion (distance from the
   * bony landmark to the face's skin; bilateral ones averaged). */
  std::map<std::string, double> Measures;

  /** The landmark labelled `name` in Landmarks; throws when there is none. */
  const Landmark &
  GetLandmark(const std::string & name) const;

  /** Carries meshes (points and the search directions) and landmarks from the anatomical frame into the scanner
   * frame of a posed volume (HeadPhantomImageSource::SetHeadPose), so that they describe that volume. The measures
   * (distances) do not change. Nothing happens for the identity pose. */
  void
  ApplyPose(const HeadPhantomScannerPose & pose);
};

/** Maps a set of canonical face-template vertices for a subject (used by the oracle). */
TriangleMesh::PointArrayType
MapFaceTemplate(const HeadPhantomSubject & subject);

/** Distance from a point to a triangle mesh (exact point-triangle distance over the triangles). */
double
PointToMeshDistance(const Eigen::Vector3d & p, const TriangleMesh & mesh);
} // namespace cf

#endif
