#ifndef cfMeshFileReader_h
#define cfMeshFileReader_h

#include "cfCoordinateSystem.h"
#include "cfTriangleMesh.h"

#include "itkMeshSource.h"

#include <cstdint>
#include <string>
#include <vector>

namespace cf
{
/** \class MeshFileReader
 * \brief Reads a triangle mesh from .vtk (legacy 4.2 and VTK 9's 5.1 layout), .vtp, .stl, .ply or .obj into
 * LPS coordinates.
 *
 * The format follows the extension (case-insensitive). Reading goes through VTK's readers (ITK 5.2's legacy
 * .vtk reader crashes on the 5.1 layout that VTK 9 and 3D Slicer write). Polygons are triangulated; vertex
 * and line cells are ignored; every numeric point data array is kept.
 *
 * Coordinate system: 3D Slicer marks model files with the system they are stored in — `SPACE=RAS` or
 * `SPACE=LPS` in the legacy .vtk header line and the STL header, a field data string array `SPACE` in .vtp,
 * a `SPACE=...` comment in .ply and .obj. Files marked RAS are converted (x and y negated, along with
 * vector and normal arrays; a rotation, so triangle orientation is kept). Unmarked files are taken to be in
 * DefaultCoordinateSystem, LPS unless set otherwise (unmarked files of old Slicer scenes are RAS: set RAS
 * for those). After Update(), GetFileCoordinateSystem() tells what was used.
 *
 * Missing, unreadable, malformed or truncated files and files without triangles throw itk::ExceptionObject
 * with a one-line description naming the file; VTK's own error output is captured, not printed. So do
 * coordinates that are NaN, infinite or beyond MaximumCoordinateMagnitude, meshes whose points coincide or
 * whose area is zero, and meshes larger than the memory limit (cf::ResourceLimits). Degenerate and duplicate
 * triangles are removed with a warning (GetWarnings()); see the IO README for the whole table.
 * \ingroup CranioFaceIO
 */
class MeshFileReader : public itk::MeshSource<TriangleMesh>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(MeshFileReader);

  using Self = MeshFileReader;
  using Superclass = itk::MeshSource<TriangleMesh>;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(MeshFileReader, MeshSource);

  itkSetMacro(FileName, std::string);
  itkGetConstReferenceMacro(FileName, std::string);

  /** System assumed for files that carry no SPACE marking. */
  itkSetMacro(DefaultCoordinateSystem, CoordinateSystem);
  itkGetConstMacro(DefaultCoordinateSystem, CoordinateSystem);

  /** System the last file read was stored in (from its marking, or the default). */
  itkGetConstMacro(FileCoordinateSystem, CoordinateSystem);
  /** Whether the last file read carried a SPACE marking. */
  itkGetConstMacro(FileHasCoordinateSystem, bool);
  /** Polygon and strip cells of the last file read that were not triangles (the output holds their triangulation). */
  itkGetConstMacro(NumberOfNonTriangleCells, std::int64_t);

  /** A mesh wider than this along an axis (mm) is larger than any head and shoulders: the reader warns (a file
   * in micrometres, or a scene with other objects) but reads it. */
  itkSetMacro(MaximumPlausibleExtent, double);
  itkGetConstMacro(MaximumPlausibleExtent, double);

  /** What the last read repaired or found odd, one line each (also issued as ITK warnings): degenerate and
   * duplicate triangles removed, a mesh larger than MaximumPlausibleExtent. */
  const std::vector<std::string> &
  GetWarnings() const
  {
    return m_Warnings;
  }

  /** True when the reader knows the extension of `fileName` (.vtk .vtp .stl .ply .obj, any case). */
  static bool
  CanReadFile(const std::string & fileName);

protected:
  MeshFileReader() = default;
  ~MeshFileReader() override = default;
  void
  GenerateData() override;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  /** Refuses coordinates beyond MaximumCoordinateMagnitude, a mesh whose points all coincide or whose area is
   * zero; removes degenerate and duplicate triangles with a warning; warns about an implausible size. */
  void
  CheckAndRepair(TriangleMesh & mesh);
  void
  Warn(const std::string & warning);

  std::string              m_FileName;
  CoordinateSystem         m_DefaultCoordinateSystem{ CoordinateSystem::LPS };
  CoordinateSystem         m_FileCoordinateSystem{ CoordinateSystem::LPS };
  bool                     m_FileHasCoordinateSystem{ false };
  std::int64_t             m_NumberOfNonTriangleCells{ 0 };
  double                   m_MaximumPlausibleExtent{ 2500.0 };
  std::vector<std::string> m_Warnings;
};
} // namespace cf

#endif
