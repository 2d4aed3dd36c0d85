#ifndef cfHeadAnatomy_h
#define cfHeadAnatomy_h

// <Eigen/Dense>, not Core: ITK headers reached later must find the system Eigen complete (cfTriangleMesh.h).
#include <Eigen/Dense>

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace cf
{
/** Which mean head the phantom is built on. `Real`: the bone of a real skull (Modules/Phantom/data/RealHead,
 * CC BY 3.0, see its README) with synthesised inner structure, the skin draped over it by published tissue
 * depths. `Schematic`: the earlier parametric head of ellipsoids and boxes, kept for tests that need analytic
 * parts. */
enum class HeadAnatomyKind
{
  Real,
  Schematic
};
/** "real", "schematic". */
const char *
HeadAnatomyKindName(HeadAnatomyKind kind);
/** Inverse of HeadAnatomyKindName; throws itk::ExceptionObject for another name. */
HeadAnatomyKind
HeadAnatomyKindFromName(const std::string & name);

/** \class HeadAnatomy
 * \brief The canonical (mean) head of the phantom as smooth implicit fields in a reference space.
 *
 * Two kinds (HeadAnatomyKind): the real head (default) reads the real skull's bone as signed distance grids and
 * synthesises what a surface scan lacks (inner table and diploe, endocranial cavity, foramen magnum, ear canals,
 * nasal cavity and sinuses behind thin walls); the schematic head is built from analytic parts. Soft tissue
 * (tissue-depth field, nose, lips, eyelids, neck, brain, eyes, airways) is shared.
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

  explicit HeadAnatomy(HeadAnatomyKind kind = HeadAnatomyKind::Schematic);
  ~HeadAnatomy();
  HeadAnatomy(const HeadAnatomy &) = delete;
  HeadAnatomy &
  operator=(const HeadAnatomy &) = delete;

  /** The anatomy of the default kind (see SetDefaultKind), built on first use. */
  static const HeadAnatomy &
  Instance();
  /** The anatomy of a given kind, built on first use. */
  static const HeadAnatomy &
  Instance(HeadAnatomyKind kind);
  /** The kind Instance() returns: Schematic unless set here, or by the environment variable
   * CRANIOFACE_PHANTOM_ANATOMY (real|schematic). Set it before the first phantom object is used (a process uses one
   * kind). */
  static void
  SetDefaultKind(HeadAnatomyKind kind);
  static HeadAnatomyKind
  GetDefaultKind();
  HeadAnatomyKind
  GetKind() const
  {
    return m_Kind;
  }
  /** A short tag naming the data this anatomy is built from (kind, and a checksum of the real head's description),
   * so that cached meshes of other data are not reused. */
  std::string
  GetSignature() const;
  /** Folder holding the real head's data: $CRANIOFACE_PHANTOM_DATA_DIR, else the installed share folder, else the
   * source tree's Modules/Phantom/data. */
  static std::string
  DataDirectory();

  /** Cranium (with upper teeth); `interiorHU` receives the value deep inside the bone at x. */
  double
  Cranium(const Vec3 & x, double * interiorHU = nullptr) const;
  /** The cranium's outer surface only (no endocranial cavity, foramina or sinuses): the surface a surface scan of a
   * dry skull shows, from which the cranium template is made. Equals Cranium() for the schematic head. */
  double
  CraniumOuter(const Vec3 & x) const;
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

  /** Where the real head's data places a bone landmark (the schematic templates' landmarks carried onto the real
   * skull by the data generator's fit, a few mm from the anatomical point); false for an unknown name or the
   * schematic head. The ground truth refines it with the landmark's rule. */
  bool
  ApproximateLandmark(const std::string & name, Vec3 & position) const;

  /** How far the real head's bone landmark lies from the same landmark on the schematic head (zero for the
   * schematic head): the soft-tissue landmark rules, written for the schematic face, move with it. */
  Vec3
  LandmarkOffset(const std::string & boneLandmark) const;

  /** Canonical bounding boxes {xmin, ymin, zmin, xmax, ymax, zmax} containing each solid (of the default kind). */
  static std::array<double, 6>
  CraniumBounds()
  {
    return Instance().GetCraniumBounds();
  }
  static std::array<double, 6>
  MandibleBounds()
  {
    return Instance().GetMandibleBounds();
  }
  /** The skin is cut at the bottom of this box (the neck continues below). */
  static std::array<double, 6>
  SkinBounds()
  {
    return Instance().GetSkinBounds();
  }
  std::array<double, 6>
  GetCraniumBounds() const;
  std::array<double, 6>
  GetMandibleBounds() const;
  std::array<double, 6>
  GetSkinBounds() const;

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
  struct RealBone;

  double
  RealCranium(const Vec3 & x, double * interiorHU) const;
  double
  RealEndocranium(const Vec3 & x, double outer) const;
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

  HeadAnatomyKind           m_Kind;
  std::unique_ptr<RealBone> m_Real;
  std::vector<Tooth>        m_UpperTeeth;
  std::vector<Tooth>        m_LowerTeeth;
};
} // namespace cf

#endif
