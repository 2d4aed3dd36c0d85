#include "cfFieldOfView.h"

#include "itkImage.h"

#include <Eigen/Geometry>

#include <gtest/gtest.h>

TEST(FieldOfView, OfATurnedImageHoldsItsVoxelsAndNothingBeyondThem)
{
  // A small grid of anisotropic voxels, turned about two axes, far from the origin (the values below).
  using ImageType = itk::Image<short, 3>;
  auto                  image = ImageType::New();
  ImageType::RegionType region;
  ImageType::IndexType  start = { { 3, -2, 7 } };
  ImageType::SizeType   size = { { 10, 20, 5 } };
  region.SetIndex(start);
  region.SetSize(size);
  image->SetRegions(region);
  const double spacing[3] = { 0.5, 0.5, 2.0 };
  image->SetSpacing(spacing);
  const double origin[3] = { 120, -300, 45 };
  image->SetOrigin(origin);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(30 * 3.14159265358979 / 180, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(20 * 3.14159265358979 / 180, Eigen::Vector3d::UnitX()))
                              .toRotationMatrix();
  ImageType::DirectionType direction;
  for (unsigned r = 0; r < 3; ++r)
    for (unsigned c = 0; c < 3; ++c)
      direction(r, c) = R(r, c);
  image->SetDirection(direction);

  const cf::FieldOfView field = cf::FieldOfViewOfImage(*image);
  EXPECT_FALSE(field.IsEmpty());
  EXPECT_LT((field.Axes - R).norm(), 1e-12);
  EXPECT_NEAR(field.Maximum[0] - field.Minimum[0], 5.0, 1e-9);
  EXPECT_NEAR(field.Maximum[1] - field.Minimum[1], 10.0, 1e-9);
  EXPECT_NEAR(field.Maximum[2] - field.Minimum[2], 10.0, 1e-9);

  // Every corner voxel's centre is inside; a point a little beyond the half voxel past it is not, unless the margin
  // reaches it.
  for (unsigned corner = 0; corner < 8; ++corner)
  {
    ImageType::IndexType index;
    Eigen::Vector3d      outward;
    for (unsigned k = 0; k < 3; ++k)
    {
      const bool high = (corner >> k) & 1u;
      index[k] = start[k] + (high ? static_cast<long>(size[k]) - 1 : 0);
      outward[k] = high ? 1.0 : -1.0;
    }
    ImageType::PointType x;
    image->TransformIndexToPhysicalPoint(index, x);
    const Eigen::Vector3d centre(x[0], x[1], x[2]);
    EXPECT_TRUE(field.Contains(centre)) << corner;
    const Eigen::Vector3d beyond =
      centre + R * (outward.cwiseProduct(Eigen::Vector3d(spacing[0], spacing[1], spacing[2])) * 0.5 + 0.1 * outward);
    EXPECT_FALSE(field.Contains(beyond)) << corner;
    EXPECT_TRUE(field.Contains(beyond, 0.2)) << corner;
  }

  // The box of the same voxels along the physical axes holds points the scan never saw.
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> centres(2, 3);
  ImageType::PointType                                      a, b;
  image->TransformIndexToPhysicalPoint(start, a);
  image->TransformIndexToPhysicalPoint(
    { { start[0] + static_cast<long>(size[0]) - 1, start[1] + static_cast<long>(size[1]) - 1, start[2] + 4 } }, b);
  centres << a[0], a[1], a[2], b[0], b[1], b[2];
  const cf::FieldOfView axisBox = cf::FieldOfView::OfPoints(centres);
  EXPECT_TRUE(axisBox.Contains(Eigen::Vector3d(a[0], a[1], b[2])));
  EXPECT_FALSE(field.Contains(Eigen::Vector3d(a[0], a[1], b[2])));
}
