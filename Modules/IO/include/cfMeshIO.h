#ifndef cfMeshIO_h
#define cfMeshIO_h

#include "cfTriangleMesh.h"
#include "cfVTKMeshBridge.h"

#include <string>

namespace cf
{
/** The mesh file extensions cf::MeshFileReader and cf::MeshFileWriter handle, comma-separated: the list a CLI declares
 * for a mesh parameter (the first is what 3D Slicer uses for its temporary files). \ingroup CranioFaceIO */
constexpr const char * MeshFileExtensions = ".vtk,.vtp,.stl,.ply,.obj";

/** Reads a mesh in LPS with cf::MeshFileReader (unmarked files taken as LPS). \ingroup CranioFaceIO */
TriangleMesh::Pointer
ReadMesh(const std::string & path);

/** Reads a template mesh: like ReadMesh, but a file with cells that are not triangles is refused, naming the file
 * and the count. Triangulating a template would change its triangles without saying so: its fits would no longer
 * share triangles with other fits of the same template, nor with a model built on them. \ingroup CranioFaceIO */
TriangleMesh::Pointer
ReadTemplateMesh(const std::string & path);
/** Writes a mesh with cf::MeshFileWriter (binary, legacy .vtk in the 4.2 layout). \ingroup CranioFaceIO */
void
WriteMesh(const TriangleMesh * mesh, const std::string & path, bool binary = true);
/** Writes the points (and point data) of `points` with `lines` as its cells, 2-point rows of point indices: the shapes
 * of a contour model. .vtk or .vtp. \ingroup CranioFaceIO */
void
WriteLineMesh(const TriangleMesh *                                                               points,
              const Eigen::Matrix<TriangleMesh::IndexType, Eigen::Dynamic, 2, Eigen::RowMajor> & lines,
              const std::string &                                                                path);
} // namespace cf

#endif
