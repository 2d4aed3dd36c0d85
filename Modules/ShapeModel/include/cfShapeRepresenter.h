#ifndef cfShapeRepresenter_h
#define cfShapeRepresenter_h

#include "cfTriangleMesh.h"

#include "itkObject.h"
#include "itkObjectFactory.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace cf
{
/** \class ShapeRepresenter
 * \brief The one place where meshes become stacked coordinate vectors and back (statismo's "representer").
 *
 * A shape is a list of segments (e.g. "cranium", "mandible", "face"), each a template mesh in dense
 * correspondence. The vector of a shape stacks the points of every segment in segment order,
 * x = (x0, y0, z0, x1, y1, z1, ...), so point p of segment s sits at rows 3·(offset(s) + p) .. +2.
 * Everything statistical (Procrustes, PCA, reconstruction) works on these vectors only.
 *
 * A segment may model only a subset of its template's points (the minimal fitting volume of a partial
 * cohort): its model mesh then holds the kept points (re-indexed, triangles whose three points are kept) and
 * the template point id of each; a mesh given at template resolution is sampled at those ids. A mesh must have
 * the template's number of points and, when it has triangles, the template's triangles: otherwise it is not
 * in correspondence and conversion throws.
 *
 * Per-vertex validity (partial scans) travels beside the vector: a point is valid when the mesh has no
 * "Valid" point data array or its value is non-zero. Invalid points are stored as 0 and never used.
 *
 * Cells: every skull–face representer is made of triangle meshes (GetCellSize() = 3). A representer may instead
 * hold line meshes (2-point cells, GetCellSize() = 2), because statismo models of contours (statismo's own hand
 * example) store them: the vectors, the model and the mesh points work the same, the lines are given back by
 * GetSegmentLines / CreateUnionCells, and every use that needs triangles calls RequireTriangleCells, which refuses
 * such a representer in one line. One representer never mixes the two.
 * \ingroup CranioFaceShapeModel
 */
class ShapeRepresenter : public itk::Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(ShapeRepresenter);

  using Self = ShapeRepresenter;
  using Superclass = itk::Object;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(ShapeRepresenter, Object);

  using IndexType = TriangleMesh::IndexType;
  using VectorType = Eigen::VectorXd;
  /** One flag per point (not per coordinate). */
  using ValidityType = Eigen::Array<bool, Eigen::Dynamic, 1>;
  /** 2-point cells of a line mesh, one row per line. */
  using LineArrayType = Eigen::Matrix<IndexType, Eigen::Dynamic, 2, Eigen::RowMajor>;
  /** Cells of any size, one row per cell (GetCellSize() columns). */
  using CellArrayType = Eigen::Matrix<IndexType, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  /** Point data array names shared with the rest of the pipeline. */
  static constexpr const char * ValidityArrayName = "Valid";
  static constexpr const char * RegionArrayName = "Region";

  /** Appends a segment whose template is `reference` (points, triangles and point data such as "Region" are
   * copied). Throws when the name is taken or the mesh is invalid. */
  void
  AddSegment(const std::string & name, const TriangleMesh * reference);

  /** Appends a segment that models only `templatePointIds` of a template with `templateNumberOfPoints` points
   * and triangles `templateTriangles`; `modelMesh` holds the kept points, in the order of the ids. Used by
   * CreateSubset and by the model reader. A line-mesh segment passes its lines (indices of the kept points) in
   * `lines`, and a mesh and template without triangles. */
  void
  AddSegmentSubset(const std::string & name, const TriangleMesh * modelMesh, std::vector<IndexType> templatePointIds,
                   IndexType templateNumberOfPoints, const TriangleMesh::TriangleArrayType & templateTriangles,
                   LineArrayType lines = LineArrayType());
  /** Appends a line-mesh segment: `mesh` holds the points (and point data) and no triangles, `lines` its 2-point
   * cells. Throws when a line is out of range or the representer already holds triangles. */
  void
  AddLineSegment(const std::string & name, const TriangleMesh * mesh, LineArrayType lines);

  /** Points per cell: 3 for triangle meshes (also when there is no cell at all), 2 for line meshes. */
  unsigned
  GetCellSize() const
  {
    return m_CellSize;
  }
  /** Throws "<what> is a line-mesh model (2-point cells); a skull–face model of triangle meshes is needed" when the
   * representer holds line meshes: the check of every use that needs triangles (`what` names the file or input). */
  void
  RequireTriangleCells(const std::string & what) const;

  unsigned
  GetNumberOfSegments() const
  {
    return static_cast<unsigned>(m_Segments.size());
  }
  const std::string &
  GetSegmentName(unsigned segment) const;
  /** -1 when absent. */
  int
  GetSegmentIndex(const std::string & name) const;
  /** Throws naming the segment when absent. */
  unsigned
  RequireSegment(const std::string & name) const;
  std::vector<std::string>
  GetSegmentNames() const;
  /** `segments` when not empty, else every segment but `target` (the default known segments of a prediction). */
  std::vector<std::string>
  GetKnownSegmentNames(const std::vector<std::string> & segments, const std::string & target) const;

  /** The mesh of the modelled points of a segment (topology and point data of the template). */
  const TriangleMesh *
  GetSegmentMesh(unsigned segment) const;
  IndexType
  GetSegmentPointOffset(unsigned segment) const;
  IndexType
  GetSegmentNumberOfPoints(unsigned segment) const;
  /** Template point id of each modelled point; empty when the segment models every template point. */
  const std::vector<IndexType> &
  GetSegmentTemplatePointIds(unsigned segment) const;
  IndexType
  GetSegmentTemplateNumberOfPoints(unsigned segment) const;
  const TriangleMesh::TriangleArrayType &
  GetSegmentTemplateTriangles(unsigned segment) const;
  /** The 2-point cells of a line-mesh segment (indices into its mesh's points); empty for triangle segments. */
  const LineArrayType &
  GetSegmentLines(unsigned segment) const;

  /** Total number of points and vector dimension (3 × points). */
  IndexType
  GetNumberOfPoints() const
  {
    return m_NumberOfPoints;
  }
  IndexType
  GetDimension() const
  {
    return 3 * m_NumberOfPoints;
  }

  /** Point mask (over all points) of the listed segments. */
  ValidityType
  GetSegmentsMask(const std::vector<std::string> & segments) const;

  /** Writes one segment of a shape into `x` / `valid` (sized GetDimension() / GetNumberOfPoints()).
   * `what` names the input in error messages. A null mesh marks the segment invalid. */
  void
  SegmentToVector(unsigned segment, const TriangleMesh * mesh, const std::string & what, VectorType & x,
                  ValidityType & valid) const;

  /** Converts a whole shape: one mesh per segment, in segment order (null: segment missing). */
  void
  MeshesToVector(const std::vector<const TriangleMesh *> & meshes, const std::string & what, VectorType & x,
                 ValidityType & valid) const;

  /** The mesh of one segment of a shape vector: the segment's topology and point data, the vector's points;
   * with `valid`, a "Valid" point data array is added. */
  TriangleMesh::Pointer
  VectorToMesh(const VectorType & x, unsigned segment, const ValidityType * valid = nullptr) const;

  /** The same representer restricted to the points flagged in `keep` (template ids are kept, so meshes at
   * template resolution still convert). */
  Pointer
  CreateSubset(const ValidityType & keep) const;

  /** Row index (in the subset's vectors) → row index in this representer's vectors, for a subset made by
   * CreateSubset(keep). */
  static std::vector<IndexType>
  SubsetPointIds(const ValidityType & keep);

  /** True when both representers have the same segments, point counts and cells. */
  bool
  IsEquivalentTo(const ShapeRepresenter & other) const;

  /** The mesh formed by all segments side by side (statismo's single representer mesh). */
  TriangleMesh::Pointer
  CreateUnionMesh() const;
  /** The cells of all segments side by side (F×GetCellSize(), indices into the union mesh's points). */
  CellArrayType
  CreateUnionCells() const;

protected:
  ShapeRepresenter() = default;
  ~ShapeRepresenter() override = default;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  struct Segment
  {
    std::string                     Name;
    TriangleMesh::Pointer           Mesh;
    std::vector<IndexType>          TemplatePointIds;
    IndexType                       TemplateNumberOfPoints{ 0 };
    TriangleMesh::TriangleArrayType TemplateTriangles;
    LineArrayType                   Lines;
    IndexType                       PointOffset{ 0 };
  };
  const Segment &
  GetSegment(unsigned segment) const;

  std::vector<Segment> m_Segments;
  IndexType            m_NumberOfPoints{ 0 };
  unsigned             m_CellSize{ 3 };
};
} // namespace cf

#endif
