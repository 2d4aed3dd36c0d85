#ifndef cfLabelIsoSurfaceMeshFilter_hxx
#define cfLabelIsoSurfaceMeshFilter_hxx

#include "cfLabelIsoSurfaceMeshFilter.h"

#include "cfIsoSurfaceExtraction.h"
#include "cfMacro.h"

#include <vtkAOSDataArrayTemplate.h>
#include <vtkImageData.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace cf
{
template <typename TInputImage>
LabelIsoSurfaceMeshFilter<TInputImage>::LabelIsoSurfaceMeshFilter()
{
  this->SetNumberOfRequiredInputs(2);
  this->SetNumberOfRequiredOutputs(1);
}

template <typename TInputImage>
void
LabelIsoSurfaceMeshFilter<TInputImage>::SetLabelImage(const LabelImageType * labels)
{
  this->SetNthInput(1, const_cast<LabelImageType *>(labels));
}

template <typename TInputImage>
auto
LabelIsoSurfaceMeshFilter<TInputImage>::GetLabelImage() const -> const LabelImageType *
{
  return static_cast<const LabelImageType *>(this->itk::ProcessObject::GetInput(1));
}

template <typename TInputImage>
void
LabelIsoSurfaceMeshFilter<TInputImage>::SetLabels(const LabelListType & labels)
{
  if (labels.empty())
  {
    cfThrowMacro("label iso-surface: at least one label is needed");
  }
  if (labels == m_Labels)
  {
    return;
  }
  m_Labels = labels;
  this->SetNumberOfRequiredOutputs(static_cast<unsigned int>(labels.size()));
  for (unsigned int i = this->GetNumberOfIndexedOutputs(); i < labels.size(); ++i)
  {
    this->SetNthOutput(i, this->MakeOutput(i));
  }
  this->SetNumberOfIndexedOutputs(static_cast<unsigned int>(labels.size()));
  this->Modified();
}

template <typename TInputImage>
TriangleMesh *
LabelIsoSurfaceMeshFilter<TInputImage>::GetOutput(unsigned int i)
{
  return static_cast<TriangleMesh *>(this->itk::ProcessObject::GetOutput(i));
}

template <typename TInputImage>
void
LabelIsoSurfaceMeshFilter<TInputImage>::GenerateInputRequestedRegion()
{
  for (unsigned int i = 0; i < 2; ++i)
  {
    if (auto * input = this->itk::ProcessObject::GetInput(i))
    {
      input->SetRequestedRegionToLargestPossibleRegion();
    }
  }
}

template <typename TInputImage>
void
LabelIsoSurfaceMeshFilter<TInputImage>::GenerateData()
{
  const TInputImage *    image = this->GetInput();
  const LabelImageType * labels = this->GetLabelImage();
  if (!std::isfinite(m_IsoValue))
  {
    cfThrowMacro("label iso-surface: the iso-value is not a finite number");
  }
  const auto region = image->GetBufferedRegion();
  if (labels->GetBufferedRegion() != region)
  {
    cfThrowMacro("label iso-surface: the label image does not cover the grey-value image's voxels");
  }
  const auto         size = region.GetSize();
  const std::int64_t nx = size[0], ny = size[1], nz = size[2];
  const auto *       grey = image->GetBufferPointer();
  const auto *       lab = labels->GetBufferPointer();

  // Bounding boxes of every label, and the data range for the replacement values, in one pass.
  std::array<std::array<std::int64_t, 6>, 256> box;
  for (auto & b : box)
  {
    b = { { nx, -1, ny, -1, nz, -1 } };
  }
  double lo = std::numeric_limits<double>::max(), hi = std::numeric_limits<double>::lowest();
  for (std::int64_t k = 0, idx = 0; k < nz; ++k)
    for (std::int64_t j = 0; j < ny; ++j)
      for (std::int64_t i = 0; i < nx; ++i, ++idx)
      {
        auto & b = box[lab[idx]];
        b[0] = std::min(b[0], i);
        b[1] = std::max(b[1], i);
        b[2] = std::min(b[2], j);
        b[3] = std::max(b[3], j);
        b[4] = std::min(b[4], k);
        b[5] = std::max(b[5], k);
        const double v = static_cast<double>(grey[idx]);
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
  // Outside values strictly below the iso-value and inside values at or above it, within the pixel range.
  const double pixelLowest = static_cast<double>(std::numeric_limits<InputPixelType>::lowest());
  const double pixelMax = static_cast<double>(std::numeric_limits<InputPixelType>::max());
  const auto   below = static_cast<InputPixelType>(std::max(pixelLowest, std::min(lo, std::floor(m_IsoValue) - 1.0)));
  const auto   above = static_cast<InputPixelType>(std::min(pixelMax, std::max(hi, std::ceil(m_IsoValue) + 1.0)));

  Eigen::Matrix3d m;
  for (unsigned r = 0; r < 3; ++r)
  {
    for (unsigned c = 0; c < 3; ++c)
    {
      m(r, c) = image->GetDirection()(r, c) * image->GetSpacing()[c];
    }
  }
  const float share = 1.0f / static_cast<float>(m_Labels.size());
  for (size_t li = 0; li < m_Labels.size(); ++li)
  {
    const unsigned char L = m_Labels[li];
    const auto &        b = box[L];
    TriangleMesh *      out = this->GetOutput(static_cast<unsigned int>(li));
    if (b[1] < b[0])
    {
      out->Initialize(); // label absent: empty mesh
      continue;
    }
    // One voxel of margin so the surface closes inside the crop unless the label touches the border.
    std::array<std::int64_t, 3> c0, cs;
    for (int a = 0; a < 3; ++a)
    {
      const std::int64_t dim = a == 0 ? nx : (a == 1 ? ny : nz);
      c0[a] = std::max<std::int64_t>(0, b[2 * a] - 1);
      cs[a] = std::min<std::int64_t>(dim - 1, b[2 * a + 1] + 1) - c0[a] + 1;
    }
    if (cs[0] < 2 || cs[1] < 2 || cs[2] < 2)
    {
      out->Initialize();
      continue;
    }
    auto scalars = vtkSmartPointer<vtkAOSDataArrayTemplate<InputPixelType>>::New();
    scalars->SetNumberOfValues(cs[0] * cs[1] * cs[2]);
    InputPixelType * g = scalars->GetPointer(0);
    const double     t = m_IsoValue;
    for (std::int64_t k = 0; k < cs[2]; ++k)
      for (std::int64_t j = 0; j < cs[1]; ++j)
      {
        const std::int64_t src = c0[0] + nx * ((c0[1] + j) + ny * (c0[2] + k));
        InputPixelType *   dst = g + cs[0] * (j + cs[1] * k);
        for (std::int64_t i = 0; i < cs[0]; ++i)
        {
          const InputPixelType v = grey[src + i];
          const bool           in = lab[src + i] == L;
          const bool           reaches = static_cast<double>(v) >= t;
          dst[i] = in ? (reaches ? v : above) : (reaches ? below : v);
        }
      }
    auto cropped = vtkSmartPointer<vtkImageData>::New();
    cropped->SetDimensions(static_cast<int>(cs[0]), static_cast<int>(cs[1]), static_cast<int>(cs[2]));
    cropped->GetPointData()->SetScalars(scalars);
    typename TInputImage::IndexType corner = region.GetIndex();
    for (int a = 0; a < 3; ++a)
    {
      corner[a] += c0[a];
    }
    typename TInputImage::PointType p;
    image->TransformIndexToPhysicalPoint(corner, p);
    const float start = share * static_cast<float>(li);
    scalars = nullptr;
    ExtractIsoSurface(cropped, t, m, Eigen::Vector3d(p[0], p[1], p[2]), *out, [&](double f) {
      this->UpdateProgress(start + share * static_cast<float>(f));
    });
  }
  this->UpdateProgress(1.0f);
}

template <typename TInputImage>
void
LabelIsoSurfaceMeshFilter<TInputImage>::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "IsoValue: " << m_IsoValue << '\n';
  os << indent << "Labels:";
  for (auto l : m_Labels)
  {
    os << ' ' << static_cast<int>(l);
  }
  os << '\n';
}
} // namespace cf

#endif
