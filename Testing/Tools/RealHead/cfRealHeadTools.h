// Helpers shared by the real-head data generators (cfMakeRealHeadData: the bone; cfMakeRealHeadFace: the face).
#ifndef cfRealHeadTools_h
#define cfRealHeadTools_h

#include "cfCraniofacialTemplates.h"
#include "cfMeshToMeshRegistrationFilter.h"
#include "cfVTKMeshBridge.h"

#include <itkImage.h>
#include <itkSignedMaurerDistanceMapImageFilter.h>

#include <vtkImageData.h>
#include <vtkImageStencilToImage.h>
#include <vtkPolyData.h>
#include <vtkPolyDataToImageStencil.h>
#include <vtkSmartPointer.h>

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <iostream>
#include <map>
#include <string>

namespace cf
{
namespace realhead
{
using cf::TriangleMesh;
using Vec3 = Eigen::Vector3d;
using Points = TriangleMesh::PointArrayType;
using ShortImage = itk::Image<short, 3>;

inline TriangleMesh::Pointer
Transformed(const TriangleMesh & mesh, const Eigen::Matrix3d & a, const Vec3 & t)
{
  auto   out = TriangleMesh::New();
  Points p = (mesh.GetPoints() * a.transpose()).rowwise() + t.transpose();
  out->SetPoints(p);
  out->SetTriangles(mesh.GetTriangles());
  return out;
}

inline TriangleMesh::Pointer
Merge(const TriangleMesh & a, const TriangleMesh & b)
{
  auto   out = TriangleMesh::New();
  Points p(a.GetNumberOfPoints() + b.GetNumberOfPoints(), 3);
  p << a.GetPoints(), b.GetPoints();
  TriangleMesh::TriangleArrayType t(a.GetNumberOfTriangles() + b.GetNumberOfTriangles(), 3);
  t << a.GetTriangles(), (b.GetTriangles().array() + a.GetNumberOfPoints()).matrix();
  out->SetPoints(p);
  out->SetTriangles(t);
  return out;
}

inline std::map<std::string, Vec3>
ToMap(const cf::LandmarkList & l)
{
  std::map<std::string, Vec3> m;
  for (const auto & p : l)
  {
    m[p.Label] = Vec3(p.Position[0], p.Position[1], p.Position[2]);
  }
  return m;
}

// Fits `templ` onto `subject` and returns the fitted transform applied to the template landmarks.
struct Fit
{
  TriangleMesh::Pointer       Mesh;
  std::map<std::string, Vec3> Landmarks;
};

inline Fit
FitTemplate(const TriangleMesh * templ, const cf::LandmarkList & landmarks, const TriangleMesh * subject,
            unsigned int levels, bool alignCentroids)
{
  auto reg = cf::MeshToMeshRegistrationFilter::New();
  reg->SetMovingMesh(templ);
  reg->SetFixedMesh(subject);
  reg->SetNumberOfLevels(levels);
  reg->SetStart(alignCentroids ? cf::RegistrationStart::Centroids : cf::RegistrationStart::Identity);
  reg->SetSimilarityIterations(40);
  reg->Update();
  const auto & s = reg->GetSummary();
  std::cerr << "  fit: levels " << levels << ", template->subject mean " << s.TemplateToSubjectMean << " p99 "
            << s.TemplateToSubjectP99 << ", subject->template mean " << s.SubjectToTemplateMean << ", valid "
            << s.ValidVertices << "/" << templ->GetNumberOfPoints() << ", " << s.Seconds << " s\n";
  Fit f;
  f.Mesh = TriangleMesh::New();
  f.Mesh->DeepCopy(reg->GetOutput());
  for (const auto & l : landmarks)
  {
    cf::MeshToMeshRegistrationFilter::TransformType::InputPointType x;
    for (int k = 0; k < 3; ++k)
    {
      x[k] = l.Position[k];
    }
    const auto y = reg->GetTransform()->TransformPoint(x);
    f.Landmarks[l.Label] = Vec3(y[0], y[1], y[2]);
  }
  return f;
}

using FloatImage = itk::Image<float, 3>;
using LabelImage = itk::Image<unsigned char, 3>;

// The box (xmin, ymin, zmin, xmax, ymax, zmax) on whole millimetres around a mesh, `margin` mm beyond its points.
inline std::array<double, 6>
GridBox(const TriangleMesh & mesh, double margin)
{
  const Vec3 lo = mesh.GetPoints().colwise().minCoeff().transpose().array() - margin;
  const Vec3 hi = mesh.GetPoints().colwise().maxCoeff().transpose().array() + margin;
  return { { std::floor(lo.x()),
             std::floor(lo.y()),
             std::floor(lo.z()),
             std::ceil(hi.x()),
             std::ceil(hi.y()),
             std::ceil(hi.z()) } };
}

// The fused skull's solid voxelised at `h` mm over `box`.
inline LabelImage::Pointer
Voxelize(const TriangleMesh & mesh, const std::array<double, 6> & box, double h)
{
  int dims[3];
  for (int k = 0; k < 3; ++k)
  {
    dims[k] = static_cast<int>(std::ceil((box[k + 3] - box[k]) / h)) + 1;
  }
  auto stencil = vtkSmartPointer<vtkPolyDataToImageStencil>::New();
  stencil->SetInputData(cf::TriangleMeshToPolyData(mesh));
  stencil->SetOutputOrigin(box[0], box[1], box[2]);
  stencil->SetOutputSpacing(h, h, h);
  stencil->SetOutputWholeExtent(0, dims[0] - 1, 0, dims[1] - 1, 0, dims[2] - 1);
  auto toImage = vtkSmartPointer<vtkImageStencilToImage>::New();
  toImage->SetInputConnection(stencil->GetOutputPort());
  toImage->SetInsideValue(1);
  toImage->SetOutsideValue(0);
  toImage->SetOutputScalarTypeToUnsignedChar();
  toImage->Update();
  auto                  image = LabelImage::New();
  LabelImage::SizeType  size;
  LabelImage::PointType origin;
  for (int k = 0; k < 3; ++k)
  {
    size[k] = dims[k];
    origin[k] = box[k];
  }
  image->SetRegions(size);
  image->SetOrigin(origin);
  image->SetSpacing(h);
  image->Allocate();
  std::copy_n(static_cast<unsigned char *>(toImage->GetOutput()->GetScalarPointer()),
              image->GetLargestPossibleRegion().GetNumberOfPixels(),
              image->GetBufferPointer());
  return image;
}

inline FloatImage::Pointer
SignedDistanceMap(const LabelImage * mask)
{
  auto d = itk::SignedMaurerDistanceMapImageFilter<LabelImage, FloatImage>::New();
  d->SetInput(mask);
  d->SetInsideIsPositive(false);
  d->SetSquaredDistance(false);
  d->SetUseImageSpacing(true);
  d->SetBackgroundValue(0);
  d->Update();
  return d->GetOutput();
}

} // namespace realhead
} // namespace cf

#endif
