#ifndef cfHeadPhantomSubject_h
#define cfHeadPhantomSubject_h

#include "cfHeadAnatomy.h"
#include "cfHeadPhantomLatentModel.h"

namespace cf
{
class HeadPhantomCervicalSpine;
}

#include <limits>

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace cf
{
/** \class HeadPhantomSubject
 * \brief One phantom subject: its latent vector and the smooth invertible map from the canonical head.
 *
 * The subject map is phi(x) = G (x + u(x)) with G a diagonal scale (size, cranial breadth/length/height)
 * and u a sum of smooth windowed affine displacements (facial height and width, prognathism, orbits,
 * aperture, jaw width, chin, sex dimorphism of brow and mastoids; local modes of zygoma, orbit and aperture shape,
 * gonial angle, chin width and dental arch anchored at the anatomy's landmarks) plus a low-amplitude Gaussian-RBF
 * residual,
 * kept small enough (|grad u| < 0.4) that phi is a diffeomorphism. The mandible is first rotated about the
 * condylar axis by the mouth opening; the soft tissue of the lower face follows that rotation with the
 * weight HeadAnatomy::JawWeight(). The skin is the canonical skin field with the subject's soft-tissue
 * parameters.
 *
 * Forward maps (canonical -> subject) are exact and cheap; they produce the ground truth. Rendering needs
 * the inverse: PrepareInverse() tabulates it on a 4 mm grid (chord-Newton solve at each node) and
 * InverseMap() interpolates it trilinearly; the resulting iso-surfaces differ from the ground truth by
 * less than 0.1 mm (tested).
 * \ingroup CranioFacePhantom
 */
class HeadPhantomSubject
{
public:
  using Vec3 = Eigen::Vector3d;
  using VectorType = HeadPhantomLatentModel::VectorType;
  using SoftTissueParameters = HeadAnatomy::SoftTissueParameters;

  /** A subject from an explicit latent vector (validated and clamped). */
  explicit HeadPhantomSubject(const VectorType & latent);
  /** Subject `index` of cohort `seed`. */
  HeadPhantomSubject(std::uint64_t seed, std::uint64_t index);

  const VectorType &
  GetLatentVector() const
  {
    return m_Latent;
  }
  /** +1 male, -1 female, in between for latent sex values near zero. */
  double
  GetSexScore() const
  {
    return m_Sex;
  }
  bool
  IsMale() const
  {
    return m_Latent[HeadPhantomLatentModel::Sex] >= 0.0;
  }
  /** Age in years (18-80). */
  double
  GetAge() const
  {
    return m_Soft.Age;
  }
  /** Body-mass index in kg/m2 (17-40). */
  double
  GetBodyMassIndex() const
  {
    return m_Soft.BodyMassIndex;
  }
  double
  GetMouthOpeningDegrees() const
  {
    return m_MouthDegrees;
  }
  /** Overrides the mouth opening that the latent vector gives (degrees about the condylar axis; 0 puts the teeth in
   * occlusion, a negative angle presses them together so that upper and lower teeth and the condyles touch their
   * fossae: a closed bite as a CT sees it). NaN restores the subject's own. */
  void
  SetMouthOpeningDegrees(double degrees);
  /** Renders the cervical vertebrae C1-C3 (HeadPhantomCervicalSpine, in the canonical frame, so they follow the subject
   * map and any pose) as bone in Value() and ClassificationFields(); off by default. They are not part of the
   * cranium or mandible ground truth. */
  void
  SetVertebrae(bool on);
  bool
  GetVertebrae() const
  {
    return m_Spine != nullptr;
  }
  /** The vertebrae's field at subject point y (canonical mm; needs PrepareInverse), whether or not they are on. */
  double
  VertebraeField(const Vec3 & y) const;
  const SoftTissueParameters &
  GetSoftTissueParameters() const
  {
    return m_Soft;
  }
  Vec3
  GetScale() const
  {
    return m_Scale;
  }

  /** Replaces the face (soft-tissue) factors (covariates age and BMI, then the local modes: see
   * HeadPhantomLatentModel), keeping the skull and the sex; used by the oracle. */
  void
  SetFaceFactors(const Eigen::VectorXd & faceFactors);

  /** phi: canonical cranium frame -> subject. */
  Vec3
  Map(const Vec3 & x) const;
  /** Canonical mandible point -> subject (rotated by the mouth opening, then phi). */
  Vec3
  MapMandible(const Vec3 & x) const;
  /** Canonical mean-skin point -> subject skin: carried by the face warp (HeadAnatomy::FaceWarp), projected
   * onto this subject's skin along the mean skin's normal, then carried by the jaw rotation weight and phi. */
  Vec3
  MapSkin(const Vec3 & x) const;
  /** As above, searching along `direction` (unit; the canonical meshes use smoothed normals, which keeps
   * the map injective in concave regions). */
  Vec3
  MapSkin(const Vec3 & x, const Vec3 & direction) const;
  /** The skin-frame point of this subject's skin on the line through x along `direction` (default: the
   * mean skin's normal at x). */
  Vec3
  ProjectOntoSkin(const Vec3 & x) const;
  Vec3
  ProjectOntoSkin(const Vec3 & x, const Vec3 & direction) const;
  /** Soft tissue warp of the lower face (canonical skin frame -> canonical cranium frame). */
  Vec3
  JawWarp(const Vec3 & x) const;
  Vec3
  JawUnwarp(const Vec3 & x) const;

  /** Tabulates the inverse map; needed by InverseMap() and the subject-space fields. Idempotent. */
  void
  PrepareInverse();
  bool
  IsInversePrepared() const
  {
    return !m_Grid.empty();
  }
  /** phi^-1 (interpolated). Returns false when y lies outside the tabulated domain (then far outside the
   * head). */
  bool
  InverseMap(const Vec3 & y, Vec3 & x) const;

  /** Noise-free CT value (HU) at subject point y; `width` is the partial-volume ramp half-width in mm. */
  double
  Value(const Vec3 & y, double width, double * skinDistance = nullptr) const;
  /** Value() for a voxel of a block that a bound has classified: `skinInside` (the skin depth at y exceeds
   * HeadAnatomy::SkinLayerDepth, which is more than width: under every layer that follows the skin) skips the skin
   * field, `boneFar` (cranium and mandible fields above width) skips the bone
   * fields. With honest flags the result equals Value(y, width). */
  double
  Value(const Vec3 & y, double width, bool skinInside, bool boneFar) const;
  /** The canonical skin field and the smaller of the cranium and mandible fields at subject point y, as
   * Value() sees them (the mandible without Value()'s region gate); a null pointer skips that field. False
   * outside the tabulated domain, where Value() is air. Used to classify blocks of voxels by a Lipschitz
   * bound. */
  bool
  ClassificationFields(const Vec3 & y, double * skin, double * bone) const;
  /** Signed fields in subject space (canonical millimetres). */
  double
  CraniumField(const Vec3 & y) const;
  double
  MandibleField(const Vec3 & y) const;
  double
  SkinField(const Vec3 & y) const;

  /** The displacement u(x) of the subject map (for tests and diagnostics). */
  Vec3
  Displacement(const Vec3 & x) const;

private:
  struct Term
  {
    Vec3            Center;
    Vec3            InvTwoSigma2;
    Eigen::Matrix3d Linear;
    Vec3            Anchor;
    Vec3            Shift;
  };
  void
  Build();
  /** u(x) and its Jacobian (for the Newton inversion). */
  Vec3
  Displacement(const Vec3 & x, Eigen::Matrix3d & jacobian) const;
  Vec3
  RotateJaw(const Vec3 & x, double angle) const;
  /** RotateJaw(x, -mouth opening) with the sine and cosine computed once (hot in rendering). */
  Vec3
  CloseJaw(const Vec3 & x) const;
  double
  Evaluate(const Vec3 & y, double width, bool skinInside, bool boneFar, double * skinDistance) const;

  VectorType           m_Latent;
  double               m_Sex{ 0.0 };
  double               m_MouthDegrees{ 0.0 };
  double               m_MouthOverride{ std::numeric_limits<double>::quiet_NaN() };
  double               m_MouthRadians{ 0.0 };
  double               m_CloseCos{ 1.0 };
  double               m_CloseSin{ 0.0 };
  Vec3                 m_Scale{ 1.0, 1.0, 1.0 };
  SoftTissueParameters m_Soft;
  std::vector<Term>    m_Terms;
  // The vertebrae when on (HeadPhantomCervicalSpine::Instance()), null otherwise.
  const HeadPhantomCervicalSpine * m_Spine{ nullptr };

  // Inverse displacement x - G^-1 y on a regular grid in G^-1 space.
  Vec3               m_GridOrigin{ -115.0, -150.0, -200.0 };
  double             m_GridSpacing{ 4.0 };
  int                m_GridSize[3]{ 58, 73, 85 };
  std::vector<float> m_Grid;
};
} // namespace cf

#endif
