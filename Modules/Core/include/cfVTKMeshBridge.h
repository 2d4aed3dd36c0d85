#ifndef cfVTKMeshBridge_h
#define cfVTKMeshBridge_h

#include "cfTriangleMesh.h"

#include <vtkSmartPointer.h>

class vtkPolyData;

namespace cf
{
/** \brief Converts a TriangleMesh into vtkPolyData: double points, one polygon cell per triangle, every
 * point data array (integral arrays as vtkIntArray, others as vtkDoubleArray).
 * \ingroup CranioFaceCore */
vtkSmartPointer<vtkPolyData>
TriangleMeshToPolyData(const TriangleMesh & mesh);

/** Rows of two point indices: the cells of a line mesh (a contour model's shapes). \ingroup CranioFaceCore */
using LineCellArray = Eigen::Matrix<TriangleMesh::IndexType, Eigen::Dynamic, 2, Eigen::RowMajor>;

/** \brief The points and point data of `points` (its triangles left out) with `lines` as line cells; throws naming
 * the index when a line refers to a point outside the mesh. \ingroup CranioFaceCore */
vtkSmartPointer<vtkPolyData>
LineMeshToPolyData(const TriangleMesh & points, const LineCellArray & lines);

/** \brief Converts vtkPolyData into a TriangleMesh, keeping every numeric point data array.
 *
 * Polygons other than triangles and triangle strips are triangulated when `triangulate` is true and rejected
 * (itk::ExceptionObject naming the cell) otherwise. Vertex and line cells are ignored. Unused points are kept
 * so that point data stays aligned with the input.
 * \ingroup CranioFaceCore */
TriangleMesh::Pointer
PolyDataToTriangleMesh(vtkPolyData * polyData, bool triangulate = true);
} // namespace cf

#endif
