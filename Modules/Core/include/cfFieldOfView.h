#ifndef cfFieldOfView_h
#define cfFieldOfView_h

// The system Eigen before any ITK header (Documentation/Architecture.md).
#include <Eigen/Dense>


namespace cf
{
/** \class FieldOfView
 * \brief The box a scan saw, in physical (LPS, mm) space: a box along the image's axes, which need not be the
 * physical axes (an oblique or turned scan).
 *
 * A point x is inside when Axesᵀ·x lies between Minimum and Maximum. Made from an image (FieldOfViewOfImage: the voxel
 * grid's extent, half a voxel beyond the outer centres, along its direction cosines) or from points (their bounding
 * box along the physical axes: what a mesh alone says of its scan). A search that judges a pose by what the scan saw
 * must use the image's box: the bounding box along the physical axes of a turned scan holds corners it never saw.
 * \ingroup CranioFaceCore */
struct FieldOfView
{
  /** Columns: the box's unit axes in physical space (orthonormal). */
  Eigen::Matrix3d Axes{ Eigen::Matrix3d::Identity() };
  /** The box in the axes' coordinates (Axesᵀ·x). Empty when any Minimum exceeds its Maximum. */
  Eigen::Vector3d Minimum{ Eigen::Vector3d::Constant(1.0) };
  Eigen::Vector3d Maximum{ Eigen::Vector3d::Constant(-1.0) };

  bool
  IsEmpty() const
  {
    return (Minimum.array() > Maximum.array()).any();
  }

  /** Inside the box grown by `margin` mm on every side. */
  bool
  Contains(const Eigen::Vector3d & x, double margin = 0.0) const
  {
    const Eigen::Vector3d u = Axes.transpose() * x;
    return (u.array() >= Minimum.array() - margin).all() && (u.array() <= Maximum.array() + margin).all();
  }

  /** The bounding box of points (rows x, y, z) along the physical axes. */
  template <typename TPointArray>
  static FieldOfView
  OfPoints(const TPointArray & points)
  {
    FieldOfView f;
    if (points.rows() > 0)
    {
      f.Minimum = points.colwise().minCoeff().transpose();
      f.Maximum = points.colwise().maxCoeff().transpose();
    }
    return f;
  }
};

/** The field of view of an ITK image (its largest possible region), physical space. Direction cosines are taken as
 * they are when orthonormal, else made so (the closest rotation), with the box around all eight corners. */
template <typename TImage>
FieldOfView
FieldOfViewOfImage(const TImage & image)
{
  static_assert(TImage::ImageDimension == 3, "a 3D image");
  Eigen::Matrix3d D;
  for (unsigned r = 0; r < 3; ++r)
  {
    for (unsigned c = 0; c < 3; ++c)
    {
      D(r, c) = image.GetDirection()(r, c);
    }
  }
  FieldOfView                             f;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(D, Eigen::ComputeFullU | Eigen::ComputeFullV);
  f.Axes = svd.matrixU() * svd.matrixV().transpose();
  const auto region = image.GetLargestPossibleRegion();
  for (unsigned corner = 0; corner < 8; ++corner)
  {
    typename TImage::PointType::ValueType continuousIndex[3];
    Eigen::Vector3d                       x = Eigen::Vector3d::Zero();
    for (unsigned k = 0; k < 3; ++k)
    {
      const double low = static_cast<double>(region.GetIndex(k)) - 0.5;
      continuousIndex[k] = static_cast<typename TImage::PointType::ValueType>(
        (corner >> k) & 1u ? low + static_cast<double>(region.GetSize(k)) : low);
    }
    for (unsigned r = 0; r < 3; ++r)
    {
      x[r] = image.GetOrigin()[r];
      for (unsigned c = 0; c < 3; ++c)
      {
        x[r] += D(r, c) * image.GetSpacing()[c] * continuousIndex[c];
      }
    }
    const Eigen::Vector3d u = f.Axes.transpose() * x;
    if (corner == 0)
    {
      f.Minimum = f.Maximum = u;
    }
    else
    {
      f.Minimum = f.Minimum.cwiseMin(u);
      f.Maximum = f.Maximum.cwiseMax(u);
    }
  }
  return f;
}
} // namespace cf

#endif
