#ifndef cfTriangleMeshToTriangleMeshFilter_h
#define cfTriangleMeshToTriangleMeshFilter_h

#include "cfTriangleMesh.h"

#include "itkMeshToMeshFilter.h"

namespace cf
{
/** \class TriangleMeshToTriangleMeshFilter
 * \brief Base of the Surface module's mesh clean-up filters: one TriangleMesh in, one out.
 *
 * Adds the name used for the input in error messages (a file name, or "skin surface") and the check every
 * subclass runs on its input before working (non-empty, finite, valid indices).
 * \ingroup CranioFaceSurface
 */
class TriangleMeshToTriangleMeshFilter : public itk::MeshToMeshFilter<TriangleMesh, TriangleMesh>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(TriangleMeshToTriangleMeshFilter);

  using Self = TriangleMeshToTriangleMeshFilter;
  using Superclass = itk::MeshToMeshFilter<TriangleMesh, TriangleMesh>;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkTypeMacro(TriangleMeshToTriangleMeshFilter, MeshToMeshFilter);

  /** The name used for the input in error messages; "input mesh" by default. */
  itkSetStringMacro(InputName);
  itkGetStringMacro(InputName);

protected:
  TriangleMeshToTriangleMeshFilter() = default;
  ~TriangleMeshToTriangleMeshFilter() override = default;

  /** The input after TriangleMesh::Validate(InputName): throws on an empty or corrupt mesh. */
  const TriangleMesh *
  GetValidatedInput() const;

  void
  GenerateOutputInformation() override
  {}
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  std::string m_InputName{ "input mesh" };
};
} // namespace cf

#endif
