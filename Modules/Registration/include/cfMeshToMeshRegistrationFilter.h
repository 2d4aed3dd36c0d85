#ifndef cfMeshToMeshRegistrationFilter_h
#define cfMeshToMeshRegistrationFilter_h

// Debian's ITK 5.2 bundles an unmangled Eigen 3.3.9 (itkeigen) that its transforms include; the system
// Eigen 3.4 modules must come first so that one Eigen version is used throughout.
#include <Eigen/Dense>
#include <Eigen/Sparse>

#include "cfFieldOfView.h"
#include "cfOctreeTrilinearTransform.h"
#include "cfTriangleMesh.h"

#include "itkMeshToMeshFilter.h"

#include "cfLandmark.h"

#include <array>
#include <string>
#include <vector>

namespace cf
{

/** How a fit starts when fewer than three landmarks pair and no initial pose is set: a search for the template's pose
 * on the subject from any position and orientation (cf::TemplatePoseSearch; the default), the template's centroid
 * moved onto the subject's, or the meshes as they are. \ingroup CranioFaceRegistration */
enum class RegistrationStart
{
  PoseSearch,
  Centroids,
  Identity
};
/** "search", "centroids", "identity": the names the CLIs take. */
const char *
RegistrationStartName(RegistrationStart start);
/** The start named `name`; throws naming the valid names otherwise. */
RegistrationStart
RegistrationStartFromName(const std::string & name);

/** Figures of one fit, for tables and CLI return parameters. Distances in mm. Template→subject: from each valid
 * deformed template vertex to the subject surface. Subject→template: from each subject point whose closest
 * point on the deformed template is not on the template's open boundary. With the normal rule (MaximumNormalAngle)
 * both are distances to the closest compatible point, and a subject point near the template only on its back side
 * (within the symmetric rejection distance, but no compatible point there: the inner table under an outer-surface
 * template) is left out of the subject→template figures, and so are subject points seen through the subject
 * (RejectOccludedSubjectPoints) when the fit leaves them out.
 * \ingroup CranioFaceRegistration */
struct RegistrationSummary
{
  double TemplateToSubjectMean{ 0 }, TemplateToSubjectP95{ 0 }, TemplateToSubjectP99{ 0 }, TemplateToSubjectMax{ 0 };
  double SubjectToTemplateMean{ 0 }, SubjectToTemplateP95{ 0 }, SubjectToTemplateP99{ 0 }, SubjectToTemplateMax{ 0 };
  /** What the fit started from: "landmarks", "initial pose", "pose search", "centroids" or "identity". */
  std::string Start;
  /** With the pose search: the fraction of template samples it put within its inlier distance of the subject, and
   * the rotation (degrees) it found. */
  double       PoseSearchScore{ 0 }, PoseSearchRotation{ 0 };
  double       PoseSearchSeconds{ 0 }; ///< wall-clock seconds of the pose search
  double       LandmarkRMS{ 0 };       ///< after the fit, over matched landmarks
  unsigned int MatchedLandmarks{ 0 };
  std::int64_t ValidVertices{ 0 };              ///< template vertices with a real counterpart on the subject
  std::int64_t SubjectPointsUsed{ 0 };          ///< subject points in the subject→template figures
  double       MinimumJacobianDeterminant{ 0 }; ///< det(∇T) over template vertices and triangle centroids
  std::int64_t FlippedTriangles{ 0 };
  unsigned int Iterations{ 0 };  ///< accepted Levenberg–Marquardt steps, all levels
  unsigned int Evaluations{ 0 }; ///< cost evaluations (closest-point passes), all levels
  unsigned int NumberOfParameters{ 0 };
  double       Seconds{ 0 };
};

/** \class MeshToMeshRegistrationFilter
 * \brief Fits a template mesh (input 0, moving) onto a subject surface (FixedMesh) with a similarity start and an
 * octree trilinear deformation (cf::OctreeTrilinearTransform), by sparse Levenberg–Marquardt.
 *
 * Cost (paper §2.2, symmetric form): mean squared point-to-plane distance from the deformed template vertices to
 * the subject surface + SymmetricWeight × mean squared distance from (subsampled) subject points to the deformed
 * template surface + Rw × mean squared landmark distance (Rw = LandmarkWeight × LandmarkWeightDecay^level) + a
 * membrane regulariser on the displacement of neighbouring grid nodes of the level being optimised. Residuals are
 * truncated at a robust threshold (max(MinimumRejectionDistance, RejectionFactor × median distance)); pairs whose
 * closest point falls on an open boundary are rejected: a template vertex whose counterpart is on the scan's cut
 * border is flagged invalid (partial scans) instead of being dragged onto it, and a subject point whose counterpart
 * is on the template's border (neck and scalp around a face template) is left out. Pairs join only points whose
 * normals agree (MaximumNormalAngle): a template vertex whose closest compatible subject point is beyond the threshold
 * is invalid like any other rejected vertex.
 *
 * Coarse to fine: level 0 is one cube over the template's bounding box; each finer level halves the cube size and
 * activates only the cubes (and their neighbours) holding points whose distance exceeds RefinementDistance.
 * Closest points are recomputed at every cost evaluation (ICP-like). Steps that would make det(∇T) fall below
 * MinimumJacobianDeterminant or flip a template triangle are rejected by the optimizer, so the output never folds.
 *
 * Output 0: the deformed template (same triangles and point data) plus the point arrays "Distance" (mm, to the
 * subject surface; to its closest compatible point with the normal rule) and "Valid" (1 when the vertex has a real
 * counterpart). GetTransform() and GetSummary() give the transform and the figures. Deterministic whatever the number
 * of threads. \ingroup CranioFaceRegistration
 */
class MeshToMeshRegistrationFilter : public itk::MeshToMeshFilter<TriangleMesh, TriangleMesh>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(MeshToMeshRegistrationFilter);

  using Self = MeshToMeshRegistrationFilter;
  using Superclass = itk::MeshToMeshFilter<TriangleMesh, TriangleMesh>;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(MeshToMeshRegistrationFilter, MeshToMeshFilter);

  using TransformType = OctreeTrilinearTransform;

  /** The template (moving mesh) is input 0: SetInput / SetMovingMesh. */
  void
  SetMovingMesh(const TriangleMesh * mesh)
  {
    this->SetInput(mesh);
  }
  /** The subject surface. */
  void
  SetFixedMesh(const TriangleMesh * mesh);
  const TriangleMesh *
  GetFixedMesh() const;

  /** Landmarks on the template and on the subject, paired by label (cf::PairLandmarksByLabel); a label without a
   * partner is left out and reported by GetUnpairedLandmarkLabels(), landmarks without any pair are an error. */
  void
  SetMovingLandmarks(const LandmarkList & landmarks)
  {
    m_MovingLandmarks = landmarks;
    this->Modified();
  }
  const LandmarkList &
  GetMovingLandmarks() const
  {
    return m_MovingLandmarks;
  }
  void
  SetFixedLandmarks(const LandmarkList & landmarks)
  {
    m_FixedLandmarks = landmarks;
    this->Modified();
  }
  const LandmarkList &
  GetFixedLandmarks() const
  {
    return m_FixedLandmarks;
  }

  /** Octree levels of the deformation (0 = similarity only; level l has 2^l cubes per axis). */
  itkSetMacro(NumberOfLevels, unsigned int);
  itkGetConstMacro(NumberOfLevels, unsigned int);
  itkSetMacro(MaximumIterationsPerLevel, unsigned int);
  itkGetConstMacro(MaximumIterationsPerLevel, unsigned int);
  /** ICP iterations of the similarity start. */
  itkSetMacro(SimilarityIterations, unsigned int);
  itkGetConstMacro(SimilarityIterations, unsigned int);
  /** Similarity (7 dof) rather than rigid (6 dof) start. */
  itkSetMacro(EstimateScale, bool);
  itkGetConstMacro(EstimateScale, bool);
  itkBooleanMacro(EstimateScale);
  /** The start of the similarity ICP when fewer than 3 landmarks pair and no initial pose is set. Default
   * PoseSearch: a CT's scanner frame has nothing to do with the template's (any origin, any orientation). */
  itkSetEnumMacro(Start, RegistrationStart);
  itkGetEnumMacro(Start, RegistrationStart);
  /** A pose to start from (template point x ↦ matrix · x + offset, a similarity) instead of the Start mode: a
   * pipeline passes the cranium's pose to the mandible and face fits. Three or more paired landmarks still win. */
  void
  SetInitialPose(const Eigen::Matrix3d & matrix, const Eigen::Vector3d & offset);
  void
  RemoveInitialPose();
  bool
  HasInitialPose() const
  {
    return m_HasInitialPose;
  }
  const Eigen::Matrix3d &
  GetInitialMatrix() const
  {
    return m_InitialMatrix;
  }
  const Eigen::Vector3d &
  GetInitialOffset() const
  {
    return m_InitialOffset;
  }
  /** What the subject's scan saw, for the pose search's judgement of a pose (cf::TemplatePoseSearch::SetFieldOfView):
   * a pipeline that made the subject surface from a CT passes the CT's FieldOfViewOfImage, so that the search is the
   * same in any scanner frame. Without it, the subject's bounding box. */
  void
  SetSubjectFieldOfView(const FieldOfView & field);
  void
  RemoveSubjectFieldOfView();
  bool
  HasSubjectFieldOfView() const
  {
    return m_HasSubjectFieldOfView;
  }
  const FieldOfView &
  GetSubjectFieldOfView() const
  {
    return m_SubjectFieldOfView;
  }
  /** The similarity part of the fitted transform as matrix and offset (valid after Update()). */
  void
  GetFittedSimilarity(Eigen::Matrix3d & matrix, Eigen::Vector3d & offset) const;
  /** Add the subject→template term (default on; off gives the paper's one-sided cost). */
  itkSetMacro(Symmetric, bool);
  itkGetConstMacro(Symmetric, bool);
  itkBooleanMacro(Symmetric);
  itkSetMacro(SymmetricWeight, double);
  itkGetConstMacro(SymmetricWeight, double);
  /** Rw at level 0, multiplied by LandmarkWeightDecay at each finer level. */
  itkSetMacro(LandmarkWeight, double);
  itkGetConstMacro(LandmarkWeight, double);
  itkSetMacro(LandmarkWeightDecay, double);
  itkGetConstMacro(LandmarkWeightDecay, double);
  /** Membrane regulariser weight at level 0, multiplied by LevelRegularizationFactor at each finer level (< 1:
   * smaller cubes may deform more). */
  itkSetMacro(RegularizationWeight, double);
  itkGetConstMacro(RegularizationWeight, double);
  itkSetMacro(LevelRegularizationFactor, double);
  itkGetConstMacro(LevelRegularizationFactor, double);
  /** Subject points used by the symmetric term (evenly strided subsample); 0 = all. */
  itkSetMacro(MaximumNumberOfSubjectPoints, unsigned int);
  itkGetConstMacro(MaximumNumberOfSubjectPoints, unsigned int);
  itkSetMacro(RejectionFactor, double);
  itkGetConstMacro(RejectionFactor, double);
  itkSetMacro(MinimumRejectionDistance, double);
  itkGetConstMacro(MinimumRejectionDistance, double);
  /** Subject points farther than this (mm) from the deformed template are left out of the symmetric term;
   * 0 (default) = 10 % of the template's bounding-box diagonal for a closed template, 2 % for an open one. */
  itkSetMacro(SymmetricRejectionDistance, double);
  itkGetConstMacro(SymmetricRejectionDistance, double);
  /** Orientation compatibility (degrees): a template point and a subject point are paired only when the angle
   * between their surface normals is below this, in both terms and in the similarity start, and each point is paired
   * with its closest *compatible* counterpart. It keeps an outer-surface template off the inner table of a CT's bone
   * surface (normals toward the brain) and off the far wall of a sinus. Where the template's own normal is uncertain
   * (a crease: the angle to its faces' normals is added) or its wall is thinner than 1 mm (both sides there: the rule
   * is not applied) the test is widened. Both meshes must be oriented alike (outward normals, as the iso-surface filter
   * writes them; a warning says when most pairs disagree). 180 or more turns the rule off: plain closest points.
   * Default 90 (Modules/Registration/README.md, "Orientation"). */
  itkSetMacro(MaximumNormalAngle, double);
  itkGetConstMacro(MaximumNormalAngle, double);
  /** Cubes holding points farther than this (mm) are refined at the next level. */
  itkSetMacro(RefinementDistance, double);
  itkGetConstMacro(RefinementDistance, double);
  itkSetMacro(MinimumJacobianDeterminant, double);
  itkGetConstMacro(MinimumJacobianDeterminant, double);
  /** Relative margin of the octree's root box around the template's bounding box. */
  itkSetMacro(GridMargin, double);
  itkGetConstMacro(GridMargin, double);
  /** Subject points behind another part of the subject as seen from the template (inside the deformed template,
   * with a subject surface much nearer their counterpart: a CT's inner table, endocranial base, sinus walls and
   * turbinates under an outer-surface template) are left out of the symmetric term. Default on
   * (Modules/Registration/README.md, "Occluded subject points"). */
  itkSetMacro(RejectOccludedSubjectPoints, bool);
  itkGetConstMacro(RejectOccludedSubjectPoints, bool);
  itkBooleanMacro(RejectOccludedSubjectPoints);
  /** Template vertices whose counterpart lies on the subject's open boundary are invalid (partial scans). */
  itkSetMacro(RejectSubjectBoundary, bool);
  itkGetConstMacro(RejectSubjectBoundary, bool);
  itkBooleanMacro(RejectSubjectBoundary);
  /** Fail when fewer than this fraction of template vertices lie within 10 % of the template's size of the
   * subject after the similarity start. */
  itkSetMacro(MinimumOverlapFraction, double);
  itkGetConstMacro(MinimumOverlapFraction, double);
  /** 0 = ITK's default. */
  itkSetMacro(NumberOfThreads, unsigned int);
  itkGetConstMacro(NumberOfThreads, unsigned int);
  /** Names of the inputs in error messages (a CLI sets the file names): "<name>: <problem>". */
  itkSetMacro(MovingMeshName, std::string);
  itkGetConstReferenceMacro(MovingMeshName, std::string);
  itkSetMacro(FixedMeshName, std::string);
  itkGetConstReferenceMacro(FixedMeshName, std::string);
  itkSetMacro(MovingLandmarksName, std::string);
  itkGetConstReferenceMacro(MovingLandmarksName, std::string);
  itkSetMacro(FixedLandmarksName, std::string);
  itkGetConstReferenceMacro(FixedLandmarksName, std::string);

  /** The fitted transform (template space → subject space), valid after Update(). */
  const TransformType *
  GetTransform() const
  {
    return m_Transform;
  }
  const RegistrationSummary &
  GetSummary() const
  {
    return m_Summary;
  }
  /** The landmark labels the last Update() left out, having no partner on the other side. */
  const std::vector<std::string> &
  GetUnpairedLandmarkLabels() const
  {
    return m_UnpairedLandmarkLabels;
  }

protected:
  MeshToMeshRegistrationFilter();
  ~MeshToMeshRegistrationFilter() override = default;
  void
  GenerateData() override;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  class Implementation;

  LandmarkList             m_MovingLandmarks;
  std::vector<std::string> m_UnpairedLandmarkLabels;
  LandmarkList             m_FixedLandmarks;
  unsigned int             m_NumberOfLevels{ 6 };
  unsigned int             m_MaximumIterationsPerLevel{ 12 };
  unsigned int             m_SimilarityIterations{ 10 };
  bool                     m_EstimateScale{ true };
  RegistrationStart        m_Start{ RegistrationStart::PoseSearch };
  bool                     m_HasInitialPose{ false };
  Eigen::Matrix3d          m_InitialMatrix{ Eigen::Matrix3d::Identity() };
  Eigen::Vector3d          m_InitialOffset{ Eigen::Vector3d::Zero() };
  bool                     m_HasSubjectFieldOfView{ false };
  FieldOfView              m_SubjectFieldOfView;
  bool                     m_Symmetric{ true };
  double                   m_SymmetricWeight{ 1.0 };
  double                   m_LandmarkWeight{ 10.0 };
  double                   m_LandmarkWeightDecay{ 0.5 };
  double                   m_RegularizationWeight{ 1.0 };
  double                   m_LevelRegularizationFactor{ 0.5 };
  unsigned int             m_MaximumNumberOfSubjectPoints{ 5000 };
  double                   m_RejectionFactor{ 3.0 };
  double                   m_MinimumRejectionDistance{ 2.0 };
  double                   m_SymmetricRejectionDistance{ 0.0 };
  double                   m_MaximumNormalAngle{ 90.0 };
  double                   m_RefinementDistance{ 0.2 };
  double                   m_MinimumJacobianDeterminant{ 0.1 };
  double                   m_GridMargin{ 0.1 };
  bool                     m_RejectSubjectBoundary{ true };
  bool                     m_RejectOccludedSubjectPoints{ true };
  double                   m_MinimumOverlapFraction{ 0.1 };
  unsigned int             m_NumberOfThreads{ 0 };
  std::string              m_MovingMeshName{ "template mesh" };
  std::string              m_FixedMeshName{ "subject mesh" };
  std::string              m_MovingLandmarksName{ "template landmarks" };
  std::string              m_FixedLandmarksName{ "subject landmarks" };

  TransformType::Pointer m_Transform;
  RegistrationSummary    m_Summary;
};
} // namespace cf

#endif
