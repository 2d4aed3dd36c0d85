#ifndef cfHeadAnatomy_h
#define cfHeadAnatomy_h

#include <Eigen/Core>

#include <array>
#include <vector>

namespace cf
{
/** \class HeadAnatomy
 * \brief The canonical (mean) head of the phantom as smooth implicit fields in a reference space.
 *
 * Coordinates are LPS millimetres (+x toward the subject's left, +y posterior, +z superior) with the origin
 * between the ear canals on the Frankfurt horizontal. Each field is signed-distance-like (negative inside,
 * gradient close to unit length near the zero set), built from ellipsoids, rounded boxes and capsules with
 * smooth unions and subtractions; see Modules/Phantom/README.md for the parts and their sizes.
 *
 * Three solids are defined: the cranium (vault shell with outer/inner tables, face skeleton, upper teeth,
 * cavities carved), the mandible (in closed-mouth pose; the subject rotates it about the condylar axis)
 * and the skin (closed bone envelope offset by a regional soft-tissue thickness, plus nose, lips, eyelids,
 * neck). SoftTissue() gives the CT value of whatever fills the body between them (brain, eyes, orbital fat,
 * airways, sinuses, soft tissue).
 *
 * Thread-safe: all methods are const and use no mutable state.
 * \ingroup CranioFacePhantom
 */
class HeadAnatomy
{
public:
  using Vec3 = Eigen::Vector3d;

  /** Skull-independent (and sex-dependent) soft-tissue parameters, in physical units. Zero is the mean. */
  struct SoftTissueParameters
  {
    double BodyMass{ 0.0 };       ///< relative change of regional tissue thickness (0.14 = +14 % at cheeks)
    double NoseProjection{ 0.0 }; ///< mm, tip forward
    double NoseWidth{ 0.0 };      ///< relative change of alar width
    double NoseDroop{ 0.0 };      ///< mm, tip downward
    double Lips{ 0.0 };           ///< mm, extra lip thickness
    double Cheeks{ 0.0 };         ///< mm, extra buccal/malar thickness
    double Chin{ 0.0 };           ///< mm, extra chin thickness
    double Sex{ 0.0 };            ///< +1 male, -1 female, 0 neutral
  };

  /** CT values (HU) of the materials. */
  static constexpr double AirHU = -1000.0;
  static constexpr double FatHU = -90.0;
  static constexpr double SoftTissueHU = 40.0;
  static constexpr double BrainGreyHU = 38.0;
  static constexpr double BrainWhiteHU = 27.0;
  static constexpr double CerebrospinalFluidHU = 8.0;
  static constexpr double EyeHU = 12.0;
  static constexpr double LensHU = 85.0;
  static constexpr double CorticalBoneHU = 1700.0;
  static constexpr double CancellousBoneHU = 450.0;
  static constexpr double ToothHU = 2600.0;
  static constexpr double MetalHU = 3071.0;
  /** The rendered CT crosses these values exactly on the ground-truth bone and skin surfaces. */
  static constexpr double BoneThresholdHU = 300.0;
  static constexpr double SkinThresholdHU = -400.0;

  HeadAnatomy();
  static const HeadAnatomy &
  Instance();

  /** Cranium (with upper teeth); `interiorHU` receives the value deep inside the bone at x. */
  double
  Cranium(const Vec3 & x, double * interiorHU = nullptr) const;
  /** Mandible (with lower teeth) in the closed-mouth pose. */
  double
  Mandible(const Vec3 & x, double * interiorHU = nullptr) const;
  /** Skin (outer body surface) for the given soft-tissue parameters; without the nose when `withNose` is
   * false (used to label the nose region). */
  double
  Skin(const Vec3 & x, const SoftTissueParameters & p, bool withNose = true) const;
  /** Where the nose parameters carry the mean skin point x (the subject's nose is the mean nose under this
   * smooth injective warp; identity away from the nose). */
  static Vec3
  NoseWarp(const Vec3 & x, const SoftTissueParameters & p);
  /** Soft-tissue thickness (mm) that Skin() adds over the closed bone envelope at x. */
  double
  TissueThickness(const Vec3 & x, const SoftTissueParameters & p) const;
  /** CT value of the body's content at x ignoring bone (brain, eyes, fat, air cavities, soft tissue);
   * `width` is the partial-volume ramp width (mm) for the air cavities. */
  double
  SoftTissue(const Vec3 & x, double width) const;
  /** Air cavities (nasal cavity, aperture, sinuses, pharynx, trachea); negative inside. */
  double
  Airway(const Vec3 & x) const;
  /** How much of the mandible's rotation the soft tissue at x follows (0 above the mouth, 1 on the chin). */
  double
  JawWeight(const Vec3 & x) const;
  /** Centre of the condylar (hinge) axis; the axis is +x. */
  static Vec3
  CondylarAxisPoint()
  {
    return Vec3(0.0, 0.0, -17.0);
  }

  /** Canonical bounding boxes {xmin, ymin, zmin, xmax, ymax, zmax} containing each solid. */
  static std::array<double, 6>
  CraniumBounds();
  static std::array<double, 6>
  MandibleBounds();
  /** The skin is cut at the bottom of this box (the neck continues below). */
  static std::array<double, 6>
  SkinBounds();

  struct Tooth
  {
    Vec3 Center;
    Vec3 Tangent;
    Vec3 Normal;
    Vec3 Semi;
  };
  const std::vector<Tooth> &
  GetUpperTeeth() const
  {
    return m_UpperTeeth;
  }
  const std::vector<Tooth> &
  GetLowerTeeth() const
  {
    return m_LowerTeeth;
  }

private:
  double
  VaultBody(const Vec3 & x) const;
  double
  AirCarve(const Vec3 & x) const;
  double
  ClosedBone(const Vec3 & x) const;
  double
  MandibleSolid(const Vec3 & x, bool closed) const;
  static double
  Teeth(const std::vector<Tooth> & teeth, const Vec3 & x);

  std::vector<Tooth> m_UpperTeeth;
  std::vector<Tooth> m_LowerTeeth;
};
} // namespace cf

#endif
