#ifndef cfHeadPhantomScannerPose_h
#define cfHeadPhantomScannerPose_h

#include <Eigen/Dense>

#include <cmath>

namespace cf
{
/** \class HeadPhantomScannerPose
 * \brief Where a phantom head lies in the scanner: the rigid map from the subject's anatomical frame (LPS mm, origin
 * between the ear canals, the frame of the ground truth without a pose) to the scanner frame (LPS mm, the frame of
 * the CT volume, whose axes are the volume's axes).
 *
 * scanner = R * anatomical + Translation, with R = Rz(rz) * Ry(ry) * Rx(rx) for RotationDegrees (rx, ry, rz): the
 * head is first rotated about the x axis (left-right; rx > 0 brings the chin toward the chest), then about the y axis
 * (anterior-posterior; ry > 0 tilts the vertex toward the subject's left shoulder), then about the z axis
 * (cranio-caudal; rz > 0 turns the face toward the subject's left), each right-handed and about the anatomical origin
 * (the axes of the scanner frame, i.e. fixed axes), and then translated.
 *
 * A plain value (no itk::Object): HeadPhantomImageSource, HeadPhantomGroundTruth::ApplyPose and
 * HeadPhantomCohortWriter pass it around and the default (identity) leaves everything as it was without a pose.
 * \ingroup CranioFacePhantom
 */
struct HeadPhantomScannerPose
{
  using Vec3 = Eigen::Vector3d;

  Vec3 RotationDegrees{ Vec3::Zero() }; ///< about x, then y, then z (degrees)
  Vec3 Translation{ Vec3::Zero() };     ///< mm, after the rotation

  /** True for the identity pose (no rotation, no translation). */
  bool
  IsIdentity() const
  {
    return RotationDegrees.isZero(0.0) && Translation.isZero(0.0);
  }
  /** R = Rz * Ry * Rx. */
  Eigen::Matrix3d
  Rotation() const
  {
    constexpr double k = 3.14159265358979323846 / 180.0;
    return (Eigen::AngleAxisd(k * RotationDegrees.z(), Vec3::UnitZ()) *
            Eigen::AngleAxisd(k * RotationDegrees.y(), Vec3::UnitY()) *
            Eigen::AngleAxisd(k * RotationDegrees.x(), Vec3::UnitX()))
      .toRotationMatrix();
  }
  /** The homogeneous 4x4 anatomical -> scanner matrix. */
  Eigen::Matrix4d
  Matrix() const
  {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = this->Rotation();
    m.topRightCorner<3, 1>() = Translation;
    return m;
  }
  Vec3
  ToScanner(const Vec3 & anatomical) const
  {
    return this->Rotation() * anatomical + Translation;
  }
  Vec3
  ToAnatomical(const Vec3 & scanner) const
  {
    return this->Rotation().transpose() * (scanner - Translation);
  }
  /** True when every angle and translation is finite. */
  bool
  IsFinite() const
  {
    return RotationDegrees.allFinite() && Translation.allFinite();
  }
  bool
  operator==(const HeadPhantomScannerPose & other) const
  {
    return RotationDegrees == other.RotationDegrees && Translation == other.Translation;
  }
  bool
  operator!=(const HeadPhantomScannerPose & other) const
  {
    return !(*this == other);
  }
};
} // namespace cf

#endif
