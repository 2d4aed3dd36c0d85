#ifndef cfIsoSurfaceMeshFilter_h
#define cfIsoSurfaceMeshFilter_h

#include "cfTriangleMesh.h"

#include "itkImage.h"
#include "itkImageToMeshFilter.h"

namespace cf
{
/** \class IsoSurfaceMeshFilter
 * \brief Extracts the iso-surface of a scalar volume as a triangle mesh in physical (LPS, mm) coordinates.
 *
 * Honours origin, spacing and direction cosines: an obliquely oriented scan yields the same physical surface
 * as the axial one. Triangles are oriented so that normals point toward values below the iso-value (outward
 * for an object brighter than its surroundings, such as bone or skin in CT); there are no duplicate
 * vertices, and the surface is closed wherever the object does not touch the volume border.
 *
 * Runs vtkFlyingEdges3D on the ITK buffer wrapped without copying (in index space) and maps the points with
 * ITK's index-to-physical matrix while copying them into the TriangleMesh; see
 * Testing/Benchmarks/Surface for its cost against vtkFlyingEdges3D alone.
 *
 * Explicitly instantiated for 3D images of unsigned char, short, unsigned short and float.
 * \ingroup CranioFaceSurface
 */
template <typename TInputImage>
class IsoSurfaceMeshFilter : public itk::ImageToMeshFilter<TInputImage, TriangleMesh>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(IsoSurfaceMeshFilter);

  using Self = IsoSurfaceMeshFilter;
  using Superclass = itk::ImageToMeshFilter<TInputImage, TriangleMesh>;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(IsoSurfaceMeshFilter, ImageToMeshFilter);

  using InputImageType = TInputImage;
  using InputPixelType = typename TInputImage::PixelType;
  static_assert(TInputImage::ImageDimension == 3, "IsoSurfaceMeshFilter needs a 3D image");

  /** The value at which the surface is extracted (same units as the voxels). */
  itkSetMacro(IsoValue, double);
  itkGetConstMacro(IsoValue, double);

  /** The name used for the input in error messages (e.g. the file name); "input image" by default. */
  itkSetStringMacro(InputName);
  itkGetStringMacro(InputName);

protected:
  IsoSurfaceMeshFilter();
  ~IsoSurfaceMeshFilter() override = default;

  void
  GenerateOutputInformation() override
  {} // a mesh has no output information to derive from the image
  void
  GenerateInputRequestedRegion() override;
  void
  GenerateData() override;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  double      m_IsoValue{ 0.0 };
  std::string m_InputName{ "input image" };
};

extern template class IsoSurfaceMeshFilter<itk::Image<unsigned char, 3>>;
extern template class IsoSurfaceMeshFilter<itk::Image<short, 3>>;
extern template class IsoSurfaceMeshFilter<itk::Image<unsigned short, 3>>;
extern template class IsoSurfaceMeshFilter<itk::Image<float, 3>>;
} // namespace cf

#endif
