#ifndef cfTemplatePoseSearch_h
#define cfTemplatePoseSearch_h

// The system Eigen before any ITK header (Documentation/Architecture.md).
#include <Eigen/Dense>

#include "cfFieldOfView.h"
#include "cfTriangleMesh.h"
#include "cfTriangleMeshPointLocator.h"

#include "itkObject.h"

namespace cf
{
/** The pose a search found: template point x ↦ Matrix · x + Offset in the subject's space (Matrix = scale × rotation).
 * \ingroup CranioFaceRegistration */
struct TemplatePose
{
  Eigen::Matrix3d Matrix{ Eigen::Matrix3d::Identity() };
  Eigen::Vector3d Offset{ Eigen::Vector3d::Zero() };
  /** Fraction of the template's check samples with a compatible subject point within InlierDistance, in [0, 1]. */
  double Score{ 0 };
  /** Mean distance (mm) of those samples. */
  double InlierMean{ 0 };
  double InlierDistance{ 0 };
  /** Rotation angle (degrees) of Matrix from the identity. */
  double RotationAngle{ 0 };
};

/** \class TemplatePoseSearch
 * \brief Finds where a template lies on a subject surface from any position and orientation: the automatic start of a
 * template fit when the scanner's frame has nothing to do with the template's and no landmarks are given.
 *
 * 1. **Hough voting over SO(3).** Both surfaces are sampled on a grid of CellSize (one sample per occupied cell and
 *    normal direction, so both sides of a thin wall stay). For each of NumberOfRotations rotations spread evenly over
 *    the whole rotation group (plus the 24 that map the axes onto the axes, the identity among them), every pair of a
 *    rotated template sample and a subject sample whose normals agree within 45° votes for the translation that puts
 *    one on the other.
 * 2. **Peaks judged by distinct matches.** A rotation's few largest accumulator cells are scored by how many template
 *    samples they put near a compatible subject sample, each counted once (a large flat surface such as a head-rest
 *    collects votes from every sample at its depth); the best is the rotation's translation. Extra structures
 *    (vertebrae, a head-rest, a tube) and missing ones (a partial field of view, a face patch on a whole head) do not
 *    move it.
 * 3. **Refinement.** The NumberOfCandidates best distinct (rotation, translation) pairs, and the pose as given, are
 *    each refined by a few trimmed point-to-plane similarity ICP steps (compatible closest points, a shrinking
 *    threshold, scale within 0.6–1.6) on a few samples; the best three again on more.
 * 4. **Choice.** The refined candidate with the largest fraction of template samples within InlierDistance of a
 *    compatible subject point, among the samples inside the scan's field of view (SetFieldOfView; by default the
 *    subject's bounding box; at least half of them count: what the scan did not see is not held against a pose); ties:
 *    the smaller mean distance.

 *
 * Modules/Registration/README.md ("Pose search") gives the figures and what was tried.
 * Deterministic whatever the number of threads (each rotation votes on its own; results are merged in order).
 * \ingroup CranioFaceRegistration */
class TemplatePoseSearch : public itk::Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(TemplatePoseSearch);

  using Self = TemplatePoseSearch;
  using Superclass = itk::Object;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;
  itkNewMacro(Self);
  itkTypeMacro(TemplatePoseSearch, Object);

  using PointArrayType = TriangleMesh::PointArrayType;

  /** The template (moving) and the subject (fixed) surfaces, outward normals. */
  void
  SetTemplate(const TriangleMesh * mesh)
  {
    m_Template = mesh;
    this->Modified();
  }
  void
  SetSubject(const TriangleMesh * mesh)
  {
    m_Subject = mesh;
    this->Modified();
  }
  /** Optional: a locator already built on the subject (with its orientation normals), to avoid a second tree. */
  void
  SetSubjectLocator(const TriangleMeshPointLocator * locator)
  {
    m_SubjectLocator = locator;
    this->Modified();
  }

  /** Rotations spread over SO(3) for the vote, besides the 24 axis-aligned ones. */
  itkSetMacro(NumberOfRotations, unsigned int);
  itkGetConstMacro(NumberOfRotations, unsigned int);
  /** Distinct vote peaks refined by ICP. */
  itkSetMacro(NumberOfCandidates, unsigned int);
  itkGetConstMacro(NumberOfCandidates, unsigned int);
  /** Cell of the sampling and of the vote (mm); 0 = 4 % of the template's bounding-box diagonal. */
  itkSetMacro(CellSize, double);
  itkGetConstMacro(CellSize, double);
  /** What the scan saw (e.g. FieldOfViewOfImage of the CT the subject surface comes from): template samples outside
   * it are not judged. Without it, the subject's bounding box along the physical axes, which for a turned scan
   * holds corners the scan never saw, so the score then depends on the scanner's frame. */
  void
  SetFieldOfView(const FieldOfView & field)
  {
    m_FieldOfView = field;
    m_HasFieldOfView = true;
    this->Modified();
  }
  /** Similarity (scale too) rather than rigid refinement. */
  itkSetMacro(EstimateScale, bool);
  itkGetConstMacro(EstimateScale, bool);
  itkBooleanMacro(EstimateScale);
  /** 0 = ITK's default. */
  itkSetMacro(NumberOfThreads, unsigned int);
  itkGetConstMacro(NumberOfThreads, unsigned int);
  /** Name of the subject in error messages. */
  itkSetMacro(SubjectName, std::string);
  itkGetConstReferenceMacro(SubjectName, std::string);

  /** Runs the search; throws (naming the subject) when no rotation finds any overlap. */
  void
  Compute();

  const TemplatePose &
  GetPose() const
  {
    return m_Pose;
  }
  /** The refined candidates, best first (diagnostics, tests). */
  const std::vector<TemplatePose> &
  GetCandidates() const
  {
    return m_Candidates;
  }

protected:
  TemplatePoseSearch() = default;
  ~TemplatePoseSearch() override = default;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  TriangleMesh::ConstPointer             m_Template;
  TriangleMesh::ConstPointer             m_Subject;
  TriangleMeshPointLocator::ConstPointer m_SubjectLocator;
  unsigned int                           m_NumberOfRotations{ 1000 };
  unsigned int                           m_NumberOfCandidates{ 30 };
  double                                 m_CellSize{ 0 };
  FieldOfView                            m_FieldOfView;
  bool                                   m_HasFieldOfView{ false };
  bool                                   m_EstimateScale{ true };
  unsigned int                           m_NumberOfThreads{ 0 };
  std::string                            m_SubjectName{ "subject mesh" };
  TemplatePose                           m_Pose;
  std::vector<TemplatePose>              m_Candidates;
};
} // namespace cf

#endif
