#include "cfVTKImageBridge.h"
#include "cfVTKMeshBridge.h"

#include <gtest/gtest.h>

#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSphereSource.h>

TEST(VTKMeshBridge, RoundTripKeepsGeometryTopologyAndArrays)
{
  auto sphere = vtkSmartPointer<vtkSphereSource>::New();
  sphere->SetThetaResolution(20);
  sphere->SetPhiResolution(12);
  sphere->Update();
  auto mesh = cf::PolyDataToTriangleMesh(sphere->GetOutput());
  ASSERT_EQ(mesh->GetNumberOfPoints(), sphere->GetOutput()->GetNumberOfPoints());
  ASSERT_EQ(mesh->GetNumberOfTriangles(), sphere->GetOutput()->GetNumberOfPolys());
  EXPECT_TRUE(mesh->HasPointData("Normals")); // vtkSphereSource's normals come along
  cf::TriangleMesh::DataArrayType label(mesh->GetNumberOfPoints(), 1);
  for (Eigen::Index i = 0; i < label.rows(); ++i)
  {
    label(i, 0) = static_cast<double>(i % 7);
  }
  mesh->SetPointData("Region", label, true);

  auto pd = cf::TriangleMeshToPolyData(*mesh);
  EXPECT_EQ(pd->GetPointData()->GetArray("Region")->GetDataType(), VTK_INT);
  auto back = cf::PolyDataToTriangleMesh(pd);
  EXPECT_EQ((back->GetPoints() - mesh->GetPoints()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_TRUE((back->GetTriangles().array() == mesh->GetTriangles().array()).all());
  EXPECT_EQ((back->GetPointData("Region") - label).cwiseAbs().maxCoeff(), 0.0);
}

TEST(VTKMeshBridge, QuadsAreTriangulatedOrRejected)
{
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  auto pts = vtkSmartPointer<vtkPoints>::New();
  pts->InsertNextPoint(0, 0, 0);
  pts->InsertNextPoint(1, 0, 0);
  pts->InsertNextPoint(1, 1, 0);
  pts->InsertNextPoint(0, 1, 0);
  auto            quads = vtkSmartPointer<vtkCellArray>::New();
  const vtkIdType quad[4] = { 0, 1, 2, 3 };
  quads->InsertNextCell(4, quad);
  pd->SetPoints(pts);
  pd->SetPolys(quads);
  EXPECT_THROW(cf::PolyDataToTriangleMesh(pd, false), itk::ExceptionObject);
  auto mesh = cf::PolyDataToTriangleMesh(pd, true);
  EXPECT_EQ(mesh->GetNumberOfTriangles(), 2);
}

TEST(VTKImageBridge, GeometryAndValuesSurviveBothWays)
{
  using ImageType = itk::Image<short, 3>;
  auto                 image = ImageType::New();
  ImageType::IndexType start = { { 2, 3, 4 } };
  ImageType::SizeType  size = { { 5, 6, 7 } };
  image->SetRegions(ImageType::RegionType(start, size));
  const double spacing[3] = { 0.5, 0.75, 2.0 };
  image->SetSpacing(spacing);
  const double origin[3] = { -10.0, 5.0, 3.0 };
  image->SetOrigin(origin);
  ImageType::DirectionType dir;
  const double             c = std::cos(0.3), s = std::sin(0.3);
  dir.SetIdentity();
  dir(0, 0) = c;
  dir(0, 1) = -s;
  dir(1, 0) = s;
  dir(1, 1) = c;
  image->SetDirection(dir);
  image->Allocate();
  for (size_t i = 0; i < image->GetBufferedRegion().GetNumberOfPixels(); ++i)
  {
    image->GetBufferPointer()[i] = static_cast<short>(i * 3 - 100);
  }
  for (bool share : { false, true })
  {
    auto vtk = cf::ImageToVTKImageData(image.GetPointer(), share);
    // The physical position of voxel (1,2,3) of the VTK grid is that of ITK index start + (1,2,3).
    double vtkPoint[3];
    vtk->TransformContinuousIndexToPhysicalPoint(1, 2, 3, vtkPoint);
    ImageType::PointType itkPoint;
    ImageType::IndexType idx = { { 3, 5, 7 } };
    image->TransformIndexToPhysicalPoint(idx, itkPoint);
    for (int k = 0; k < 3; ++k)
    {
      EXPECT_NEAR(vtkPoint[k], itkPoint[k], 1e-12);
    }
    EXPECT_EQ(vtk->GetScalarComponentAsDouble(1, 2, 3, 0), image->GetPixel(idx));
    auto                 back = cf::VTKImageDataToImage<ImageType>(vtk);
    ImageType::PointType backPoint;
    back->TransformIndexToPhysicalPoint({ { 1, 2, 3 } }, backPoint);
    for (int k = 0; k < 3; ++k)
    {
      EXPECT_NEAR(backPoint[k], itkPoint[k], 1e-12);
    }
    EXPECT_EQ(back->GetPixel({ { 1, 2, 3 } }), image->GetPixel(idx));
  }
}
