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
 * mandible, which real CTs never are. Shapes (adult sizes; rounded boxes, capsules and elliptical tubes):
 * - **C1 (atlas)**: a ring of anterior and posterior arches (canal 26 mm across and 24 mm front to back; the posterior
 * arch slopes down backwards, away from the phantom's thin nape) between two lateral masses whose flat upper facets
 * press 0.6 mm into the skull base beside the foramen magnum, where the occipital condyles are: at
 * HeadAnatomy::BoneThresholdHU the cranium and C1 are one connected bone, as partial volume fuses the atlanto-occipital
 * joints on real CTs; transverse processes about 83 mm tip to tip.
 * - **C2 (axis)**: the dens (10 mm thick) rising inside the atlas ring 1.5 mm behind its anterior arch, up to 4 mm
 *   below the facet plane; a body 19 mm tall; superior facets 2 mm under C1's lateral masses (16 mm tall); laminae, a
 *   spinous process and transverse processes.
 * - **C3**: body 16 mm tall 5 mm below C2's (the disc is soft tissue), articular pillars, laminae, transverse and
 *   spinous processes.
 *
 * Placement (computed once from the anatomy's cranium field): the basion is the front edge of the foramen magnum on
 * the midline (the longest run of columns without bone between z = -70 and 0 mm); the dens stands under it (its axis
 * 2 mm in front) and the canal's centre 3.5 mm behind it; the facet plane is 0.6 mm above the lowest bone under the
 * facets (the highest of those points, so that each facet touches the base over its whole face). Everything lies inside
 * the canonical skin (the phantom's neck) and clear of the pharynx and the mandible.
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
