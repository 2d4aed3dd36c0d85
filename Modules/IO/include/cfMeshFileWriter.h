#ifndef cfMeshFileWriter_h
#define cfMeshFileWriter_h

#include "cfTriangleMesh.h"
#include "cfVTKMeshBridge.h"

#include "itkProcessObject.h"

#include <string>

namespace cf
{
/** \class MeshFileWriter
 * \brief Writes a triangle mesh as .vtk, .vtp, .stl, .ply or .obj (format from the extension, any case),
 * in LPS, marked `SPACE=LPS` the way 3D Slicer marks and reads it.
 *
 * What each format keeps: .vtk and .vtp keep double coordinates and every point data array (integral arrays
 * as int); .ply keeps float coordinates and the triangles, no point data; .stl keeps float coordinates per
 * triangle corner (points are duplicated per triangle and merged again by readers), no point data; .obj keeps
 * double coordinates (17 significant digits) and the triangles, no point data.
 *
 * Legacy .vtk is written in the 4.2 layout by default, which ITK 5.2, VTK 8 and old Slicer versions read;
 * SetFileVersion(51) writes VTK 9's default layout instead. Binary (default) or ASCII: binary .vtp is
 * zlib-compressed appended data; .obj is always text.
 *
 * The file is first written under a temporary name beside the final one and renamed when complete; on any
 * failure the temporary output is removed and itk::ExceptionObject is thrown with a one-line message naming
 * the path. Update() and Write() do the same.
 * \ingroup CranioFaceIO
 */
class MeshFileWriter : public itk::ProcessObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(MeshFileWriter);

  using Self = MeshFileWriter;
  using Superclass = itk::ProcessObject;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(MeshFileWriter, ProcessObject);

  using Superclass::SetInput;
  void
  SetInput(const TriangleMesh * mesh);
  const TriangleMesh *
  GetInput() const;

  itkSetMacro(FileName, std::string);
  itkGetConstReferenceMacro(FileName, std::string);

  /** Legacy .vtk layout: 42 (classic, default) or 51 (VTK 9's OFFSETS/CONNECTIVITY). */
  void
  SetFileVersion(int version);
  itkGetConstMacro(FileVersion, int);

  /** Binary (default) or ASCII. */
  itkSetMacro(Binary, bool);
  itkGetConstMacro(Binary, bool);
  itkBooleanMacro(Binary);

  /** 2-point cells (rows of point indices) written as lines instead of the mesh's triangles: the mean and modes of
   * a contour model (statismo's line-mesh models). Legacy .vtk and .vtp only; empty (the default) = triangles. */
  using LineArrayType = LineCellArray;
  void
  SetLines(const LineArrayType & lines);
  const LineArrayType &
  GetLines() const
  {
    return m_Lines;
  }

  /** True when the writer knows the extension of `fileName`. */
  static bool
  CanWriteFile(const std::string & fileName);

  /** Brings the input up to date and writes it. */
  virtual void
  Write();
  void
  Update() override
  {
    this->Write();
  }

protected:
  MeshFileWriter();
  ~MeshFileWriter() override = default;
  void
  GenerateData() override;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  std::string   m_FileName;
  int           m_FileVersion{ 42 };
  bool          m_Binary{ true };
  LineArrayType m_Lines;
};
} // namespace cf

#endif
