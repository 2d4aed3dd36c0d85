#ifndef cfMeshFileChecks_h
#define cfMeshFileChecks_h

// Private to CranioFaceIO.

#include <string>

namespace cf
{
namespace detail
{
/** Walks the structure of a legacy VTK polydata file (4.2 and 5.1 layouts, ASCII and binary) without
 * building anything, checking that every declared block fits in the file. Returns "" when the file is
 * complete, else what is wrong.
 *
 * Why: vtkPolyDataReader (VTK 9.1) ignores the failure of its point reader, closes its stream and reads on
 * from a null stream — a segmentation fault on a file truncated inside its POINTS block — and allocates
 * whatever a corrupt header declares. Files that pass this check are safe to hand to it. String and variant
 * arrays (rare in meshes) are accepted without being walked; the check then stops there. */
std::string
CheckLegacyVTKFile(const std::string & bytes);

/** The same for PLY (ASCII and binary): vtkPLYReader (VTK 9.1) frees memory twice on a truncated binary file.
 * Walks every element, list counts included. */
std::string
CheckPLYFile(const std::string & bytes);

/** Binary STL states its triangle count, which vtkSTLReader does not compare with the file size: a truncated
 * file would give a partial mesh. ASCII STL states no count and is not checked. */
std::string
CheckSTLFile(const std::string & bytes);

/** OBJ: vertex lines hold numbers, face and line elements refer to vertices, texture coordinates and normals
 * that exist — vtkOBJReader (VTK 9.1) dereferences them unchecked. Negative (relative) indices are rejected.
 * A truncated OBJ that ends between complete lines cannot be recognised: OBJ states no counts. */
std::string
CheckOBJFile(const std::string & bytes);

/** VTK XML: vtkXMLReader (VTK 9.1) dereferences a null array when a DataArray or Array names an unknown type;
 * every array element before the appended data must name a known type and numeric sizes. The rest (XML
 * syntax, declared sizes, compression) vtkXMLPolyDataReader checks itself. */
std::string
CheckVTPFile(const std::string & bytes);
} // namespace detail
} // namespace cf

#endif
