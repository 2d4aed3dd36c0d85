#ifndef cfHeadPhantomCervicalSpine_h
#define cfHeadPhantomCervicalSpine_h

#include "cfHeadAnatomy.h"

#include <array>

namespace cf
{
/** \class HeadPhantomCervicalSpine
 * \brief The upper cervical vertebrae C1-C3 of a canonical head, as one signed bone field (negative inside, canonical
 * mm), placed on that head's own skull base.
 *
 * A CT of the head shows the top of the spine: without it the bone iso-surface of a phantom is exactly cranium plus
 * mandible, which real CTs never are. C1 (atlas) with lateral masses whose facets press into the skull base beside the
 * foramen magnum, so that at HeadAnatomy::BoneThresholdHU the cranium and C1 are one connected bone (as partial volume
 * fuses the atlanto-occipital joints on real CTs); C2 (axis) with its dens inside the atlas ring; C3 below. Shapes,
 * sizes and placement: Modules/Phantom/README.md, "Vertebrae" (the constants below are the source of truth).
 *
 * Not part of the cranium or mandible ground truth. Interior values: cortical bone at the surface, cancellous
 * (HeadAnatomy::CancellousBoneHU + 100, as in the face and mandible) from 2.6 mm in.
 *
 * Thread-safe (const after construction).
 * \ingroup CranioFacePhantom
 */
class HeadPhantomCervicalSpine
{
public:
  using Vec3 = Eigen::Vector3d;

  explicit HeadPhantomCervicalSpine(const HeadAnatomy & anatomy);

  /** The spine of HeadAnatomy::Instance() (the default kind), built on first use. */
  static const HeadPhantomCervicalSpine &
  Instance();

  /** Signed distance-like field of C1-C3 (canonical mm, negative inside; |grad| close to 1); `interiorHU` receives
   * the value deep inside the bone at x. Farther than `far` outside GetBounds() it returns the distance to that box (a
   * lower bound, 1-Lipschitz) without evaluating the parts: a renderer whose ramp is narrower than `far` sees the same
   * CT either way. */
  double
  Field(const Vec3 & x, double * interiorHU = nullptr, double far = 4.0) const;

  /** Canonical box {xmin, ymin, zmin, xmax, ymax, zmax} containing the three vertebrae. */
  const std::array<double, 6> &
  GetBounds() const
  {
    return m_Bounds;
  }
  /** The facet plane's height (z, canonical mm): the top of C1's lateral masses. */
  double
  GetFacetHeight() const
  {
    return m_FacetHeight;
  }
  /** Centre of the left (+x) or right (-x) C1 upper facet on the facet plane. */
  Vec3
  GetAtlasFacetCenter(int side) const
  {
    return Vec3(side * kLateralMassX, m_CanalY - 1.0, m_FacetHeight);
  }
  /** The basion (front edge of the foramen magnum, midline) found on the anatomy. */
  const Vec3 &
  GetBasion() const
  {
    return m_Basion;
  }
  /** Centre of the spinal canal (y) under the atlas. */
  double
  GetCanalY() const
  {
    return m_CanalY;
  }
  /** Which vertebra (1, 2, 3) the bone at x belongs to (the nearest), 0 outside all of them. */
  int
  VertebraAt(const Vec3 & x) const;

  static constexpr double kLateralMassX = 19.0; ///< mm from the midline to a lateral mass's centre

private:
  double
  Atlas(const Vec3 & p) const;
  double
  Axis(const Vec3 & p) const;
  double
  Third(const Vec3 & p) const;

  Vec3                  m_Basion{ Vec3::Zero() };
  double                m_CanalY{ 0.0 };
  double                m_FacetHeight{ 0.0 };
  std::array<double, 6> m_Bounds{ { 0, 0, 0, 0, 0, 0 } };
};
} // namespace cf

#endif
