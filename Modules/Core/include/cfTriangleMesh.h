#ifndef cfTriangleMesh_h
#define cfTriangleMesh_h

// The system's Eigen 3.4 comes before any ITK header: Debian's ITK 5.2 bundles Eigen 3.3.9 (itkeigen/,
// reached through itkSymmetricEigenAnalysis.h) under the same include guards, and a translation unit that
// mixes the two fails to compile. Including <Eigen/Dense> first makes every module see one Eigen.
#include <Eigen/Dense>

#include "itkDataObject.h"
#include "itkObjectFactory.h"

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace cf
{
/** \class TriangleMesh
 * \brief The one triangle-mesh type passed between CranioFace's modules.
 *
 * A lean itk::DataObject holding contiguous arrays: points as an N×3 row-major matrix of doubles in
 * physical LPS millimetres, triangles as an F×3 row-major matrix of 64-bit point indices (the same
 * layout as VTK's connectivity array, so bridging to vtkPolyData is a copy, not a loop over cells),
 * and named per-vertex data arrays (N×components). Hot loops read GetPoints()/GetTriangles()
 * directly. Why not itk::Mesh: one TriangleCell object per triangle costs far more than the contiguous copy (see
 * Documentation/Architecture.md, "The mesh type").
 *
 * After changing the arrays through the non-const accessors, call Modified().
 * \ingroup CranioFaceCore
 */
class TriangleMesh : public itk::DataObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(TriangleMesh);

  using Self = TriangleMesh;
  using Superclass = itk::DataObject;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(TriangleMesh, DataObject);

  using IndexType = std::int64_t;
  using PointArrayType = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
  using TriangleArrayType = Eigen::Matrix<IndexType, Eigen::Dynamic, 3, Eigen::RowMajor>;
  using DataArrayType = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  /** A named per-vertex array; `Integral` marks labels/counts so writers store them as integers. */
  struct PointDataArray
  {
    DataArrayType Values;
    bool          Integral{ false };
  };
  using PointDataMapType = std::map<std::string, PointDataArray>;

  IndexType
  GetNumberOfPoints() const
  {
    return m_Storage->Points.rows();
  }
  IndexType
  GetNumberOfTriangles() const
  {
    return m_Storage->Triangles->rows();
  }

  const PointArrayType &
  GetPoints() const
  {
    return m_Storage->Points;
  }
  PointArrayType &
  GetPoints()
  {
    return m_Storage->Points;
  }
  const TriangleArrayType &
  GetTriangles() const
  {
    return *m_Storage->Triangles;
  }
  /** Writable triangles; a triangle array shared with another mesh (ShareTriangles, DeepCopy) is copied first. */
  TriangleArrayType &
  GetTriangles();

  /** Replace the geometry. Point data whose row count no longer matches is dropped. */
  void
  SetPoints(PointArrayType points);
  void
  SetTriangles(TriangleArrayType triangles);
  /** The same triangles as `other` without a copy (many meshes of one topology, e.g. posterior samples): copied
   * only when one of the meshes changes them through GetTriangles(). */
  void
  ShareTriangles(const TriangleMesh * other);

  /** Per-vertex data. SetPointData throws when the row count differs from the number of points. */
  void
  SetPointData(const std::string & name, DataArrayType values, bool integral = false);
  bool
  HasPointData(const std::string & name) const;
  /** Throws itk::ExceptionObject naming the array when it is absent. */
  const DataArrayType &
  GetPointData(const std::string & name) const;
  const PointDataMapType &
  GetPointDataArrays() const
  {
    return m_Storage->PointData;
  }
  void
  RemovePointData(const std::string & name);

  /** Axis-aligned bounds {xmin, xmax, ymin, ymax, zmin, zmax}; zeros for an empty mesh. */
  std::array<double, 6>
  GetBounds() const;

  /** Deep copy of geometry and point data from another mesh (Graft() shares them instead). */
  void
  DeepCopy(const TriangleMesh * other);

  /** Throws itk::ExceptionObject (naming `what`) when the mesh is empty, has non-finite coordinates or
   * triangle indices out of range. The check every reader and filter runs on its input. */
  void
  Validate(const std::string & what) const;
  /** The point part of Validate: at least one point, all coordinates finite (for a mesh whose cells are kept
   * elsewhere, such as a line mesh's). */
  void
  ValidatePoints(const std::string & what) const;

  // itk::DataObject
  void
  Initialize() override;
  void
  Graft(const itk::DataObject * data) override;

protected:
  TriangleMesh() = default;
  ~TriangleMesh() override = default;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  /** The arrays live in one shared block so that Graft() shares them, as ITK's image graft shares the pixel
   * container: a composite filter passing a 500k-triangle mesh from its mini-pipeline to its output costs
   * nothing instead of a copy (Surface's CLI peak memory). */
  struct Storage
  {
    PointArrayType                     Points;
    std::shared_ptr<TriangleArrayType> Triangles{ std::make_shared<TriangleArrayType>() }; // copy-on-write
    PointDataMapType                   PointData;
  };
  std::shared_ptr<Storage> m_Storage{ std::make_shared<Storage>() };
};
} // namespace cf

#endif
