#ifndef cfLabelIsoSurfaceMeshFilter_h
#define cfLabelIsoSurfaceMeshFilter_h

#include "cfTriangleMesh.h"

#include "itkImage.h"
#include "itkImageToMeshFilter.h"

#include <vector>

namespace cf
{
/** \class LabelIsoSurfaceMeshFilter
 * \brief Iso-surfaces the grey values of a CT restricted to labelled regions: one output mesh per label.
 *
 * Input 0 is the grey-value image, input 1 (SetLabelImage) an 8-bit label image on the same grid (from
 * MandibleSeparationImageFilter or OuterSkinMaskImageFilter). For label L the filter contours, at IsoValue,
 * a copy of the grey values cropped to L's bounding box (plus one voxel) in which voxels outside L that
 * reach the iso-value are set to the data minimum and voxels of L below it to the data maximum. So the
 * surface is exactly the boundary of L, closed where L does not touch the volume border, yet placed with
 * sub-voxel accuracy wherever L meets voxels below the iso-value (a binary mask would give a staircase).
 * Where two labels touch (a mandible split from the cranium by erosion) each surface closes at the contact.
 * A label absent from the image gives an empty output mesh.
 *
 * One filter serves all labels so that the label image, read once, can be released after it (see
 * CraniofacialSurfacesFilter). Explicitly instantiated for 3D short, unsigned short and float images.
 * \ingroup CranioFaceSurface
 */
template <typename TInputImage>
class LabelIsoSurfaceMeshFilter : public itk::ImageToMeshFilter<TInputImage, TriangleMesh>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(LabelIsoSurfaceMeshFilter);

  using Self = LabelIsoSurfaceMeshFilter;
  using Superclass = itk::ImageToMeshFilter<TInputImage, TriangleMesh>;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(LabelIsoSurfaceMeshFilter, ImageToMeshFilter);

  using InputImageType = TInputImage;
  using InputPixelType = typename TInputImage::PixelType;
  using LabelImageType = itk::Image<unsigned char, 3>;
  using LabelListType = std::vector<unsigned char>;

  void
  SetLabelImage(const LabelImageType * labels);
  const LabelImageType *
  GetLabelImage() const;

  /** The labels to contour, one output each in this order; {1} by default. */
  void
  SetLabels(const LabelListType & labels);
  const LabelListType &
  GetLabels() const
  {
    return m_Labels;
  }

  itkSetMacro(IsoValue, double);
  itkGetConstMacro(IsoValue, double);

  /** The mesh of the i-th label. */
  TriangleMesh *
  GetOutput(unsigned int i = 0);

protected:
  LabelIsoSurfaceMeshFilter();
  ~LabelIsoSurfaceMeshFilter() override = default;
  void
  GenerateOutputInformation() override
  {}
  void
  GenerateInputRequestedRegion() override;
  void
  GenerateData() override;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  LabelListType m_Labels{ 1 };
  double        m_IsoValue{ 0.0 };
};

extern template class LabelIsoSurfaceMeshFilter<itk::Image<short, 3>>;
extern template class LabelIsoSurfaceMeshFilter<itk::Image<unsigned short, 3>>;
extern template class LabelIsoSurfaceMeshFilter<itk::Image<float, 3>>;
} // namespace cf

#endif
