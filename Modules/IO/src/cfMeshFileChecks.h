#ifndef cfMeshFileChecks_h
#define cfMeshFileChecks_h

// Private to CranioFaceIO.

#include <cstdint>
#include <string>

namespace cf
{
namespace detail
{
/** What a file declares, for the memory check made before VTK builds the mesh (0 when the format states no
 * count: ASCII STL; its size then bounds what VTK builds). */
struct MeshFileCounts
{
  std::uint64_t Points{ 0 };
  std::uint64_t Cells{ 0 };
};

/** Walks the structure of a legacy VTK polydata file (4.2 and 5.1 layouts, ASCII and binary) without
 * building anything, checking that every declared block fits in the file. Returns "" when the file is
 * complete, else what is wrong.
 *
 * Why: vtkPolyDataReader (VTK 9.1) ignores the failure of its point reader, closes its stream and reads on
 * from a null stream — a segmentation fault on a file truncated inside its POINTS block — and allocates
 * whatever a corrupt header declares. Files that pass this check are safe to hand to it. String and variant
 * arrays (rare in meshes) are accepted without being walked; the check then stops there. */
std::string
CheckLegacyVTKFile(const std::string & bytes, MeshFileCounts * counts = nullptr);

/** The same for PLY (ASCII and binary): vtkPLYReader (VTK 9.1) frees memory twice on a truncated binary file.
 * Walks every element, list counts included. ASCII rows are split the way vtkPLY does (it stops a line at a
 * NUL byte and then calls strtod on a missing word): a control byte other than tab, CR or LF in the header or
 * an ASCII row is refused, as is a row longer than vtkPLY's line buffer, and every value must be a number. */
std::string
CheckPLYFile(const std::string & bytes, MeshFileCounts * counts = nullptr);

/** Binary STL states its triangle count, which vtkSTLReader does not compare with the file size: a truncated
 * file would give a partial mesh. ASCII STL states no count and is not checked. */
std::string
CheckSTLFile(const std::string & bytes, MeshFileCounts * counts = nullptr);

/** OBJ: vertex lines hold numbers, face and line elements refer to vertices, texture coordinates and normals
 * that exist — vtkOBJReader (VTK 9.1) dereferences them unchecked. Negative (relative) indices are rejected.
 * A truncated OBJ that ends between complete lines cannot be recognised: OBJ states no counts. */
std::string
CheckOBJFile(const std::string & bytes, MeshFileCounts * counts = nullptr);

/** VTK XML: vtkXMLReader (VTK 9.1) dereferences a null array when a DataArray or Array names an unknown type,
 * crashes on a Piece count that is not a non-negative integer ("-1"), loops for minutes on a huge
 * NumberOfComponents, and allocates what a Piece count or a binary header declares before reading the data.
 * So: Piece counts and array sizes must be plain integers, components 1 to 4096, and every array must hold
 * the values its Piece declares — ASCII: that many words; binary (inline or appended, raw or base64): the
 * header's byte count, or for compressed data the header's block sizes, each at most 1100 times its
 * compressed size (zlib's bound), with the compressed blocks inside the file. XML syntax itself is left to
 * vtkXMLPolyDataReader, whose errors are captured. */
std::string
CheckVTPFile(const std::string & bytes, MeshFileCounts * counts = nullptr);
} // namespace detail
} // namespace cf

#endif
