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
 * neck). SoftTissue() gives the CT value of whatever fills the body between them (brain and CSF, eyes, fat, muscles,
 * cartilage, air cavities, other soft tissue), each at its published Hounsfield value.
 *
 * Thread-safe: all methods are const and use no mutable state.
 * \ingroup CranioFacePhantom
 */
class HeadAnatomy
{
public:
  using Vec3 = Eigen::Vector3d;

  /** Skull-independent (and sex-dependent) soft-tissue parameters, in physical units. The default-constructed
   * parameters are the population's mean subject (age MeanAge, BMI MeanBodyMassIndex, sex neutral, every local mode
   * at zero) and give the mean skin. The covariates act on the tissue depths non-linearly (see AnchorDepths and
   * Modules/Phantom/README.md); the local modes are independent of the skull and of the covariates. */
  struct SoftTissueParameters
  {
    static constexpr double MeanAge = 45.0;           ///< years: the latent model's median age
    static constexpr double MeanBodyMassIndex = 25.5; ///< kg/m2: the latent model's median BMI

    double Age{ MeanAge };                     ///< years
    double BodyMassIndex{ MeanBodyMassIndex }; ///< kg/m2
    double Male{ 0.0 };                        ///< +1 male, -1 female, 0 the sex-neutral mean (in between allowed)

    // Local modes that warp the nose (FaceWarp).
    double NoseProjection{ 0.0 }; ///< mm, tip forward
    double NoseWidth{ 0.0 };      ///< relative change of the width of the lower nose
    double NoseDroop{ 0.0 };      ///< mm, tip downward
    double DorsumHump{ 0.0 };     ///< mm, forward bulge of the middle of the dorsum
    double NostrilFlare{ 0.0 };   ///< mm, outward bulge of the alar wings
    // Local modes that add tissue depth (mm at the anchors they load, AnchorDepths).
    double UpperLip{ 0.0 };       ///< labrale superius
    double LowerLip{ 0.0 };       ///< labrale inferius
    double LipProtrusion{ 0.0 };  ///< mid-philtrum and both lips forward
    double MouthCorners{ 0.0 };   ///< tissue at the cheilia
    double NasolabialFold{ 0.0 }; ///< deeper fold (thinner tissue along the nasolabial line)
    double Brow{ 0.0 };           ///< glabella and supraorbital soft tissue
    double UpperEyelid{ 0.0 };    ///< fullness of the upper lids
    double CheekFullness{ 0.0 };  ///< malar fat pad (malar and infraorbital)
    double Buccal{ 0.0 };         ///< buccal fullness
    double ChinPad{ 0.0 };        ///< soft-tissue chin (pogonion, mentolabial sulcus)
    double Jowl{ 0.0 };           ///< tissue over the mandibular body lateral to the chin
    double Submental{ 0.0 };      ///< tissue under the chin
    double NasalRoot{ 0.0 };      ///< soft-tissue nasion
  };

  /** CT values (HU) of the materials, each within its published range (Modules/Phantom/README.md, "CT values", has
   * the table and the sources). */
  static constexpr double AirHU = -1000.0;
  static constexpr double FatHU = -100.0;      ///< subcutaneous, orbital and buccal fat
  static constexpr double SoftTissueHU = 40.0; ///< skin, connective tissue, glands, the thin mimetic muscles
  static constexpr double MuscleHU = 50.0;     ///< masseter, temporalis, tongue and floor of the mouth, neck
  static constexpr double CartilageHU = 120.0; ///< nasal and ear cartilage (well below BoneThresholdHU)
  static constexpr double BrainGreyHU = 38.0;
  static constexpr double BrainWhiteHU = 27.0;
  static constexpr double CerebrospinalFluidHU = 8.0;
  static constexpr double EyeHU = 11.0; ///< vitreous body
  static constexpr double LensHU = 120.0;
  static constexpr double CorticalBoneHU = 1800.0;
  static constexpr double CancellousBoneHU = 450.0; ///< diploe (the mandible's and face's cancellous bone: +100)
  static constexpr double EnamelHU = 2600.0;
  static constexpr double DentineHU = 1600.0;
  /** The pulp as a clinical CT shows it (partial volume with the dentine); kept above BoneThresholdHU so that the
   * bone iso-surface stays on the tooth's outer surface. */
  static constexpr double PulpHU = 400.0;
  static constexpr double ToothHU = EnamelHU; ///< the crown's surface
  static constexpr double MetalHU = 3071.0;
  /** The layers that follow the skin (subcutaneous fat, cartilage, muscle under the fat) start max(width,
   * DermisThickness) under it (mm), below the skin's ramp. */
  static constexpr double DermisThickness = 1.2;
  /** How fast SkinLayerDepth() changes, at most (per mm of x). */
  static constexpr double SkinLayerDepthSlope = 0.9;
  /** The rendered CT crosses these values exactly on the ground-truth bone and skin surfaces. */
  static constexpr double BoneThresholdHU = 300.0;
  static constexpr double SkinThresholdHU = -400.0;

  explicit HeadAnatomy(HeadAnatomyKind kind = HeadAnatomyKind::Real);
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
  /** The kind Instance() returns: Real unless set here, or by the environment variable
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
  /** The displacement D of the face warp: the subject's skin features at y are the mean features at y - D(y)
   * (Skin() evaluates the nose there). Zero for the mean parameters and away from the nose, cheeks and jaw line;
   * |grad D| < 0.85 for every parameter within the latent clamp, so y -> y - D(y) is injective. Anchored at this
   * anatomy's landmarks (NearestLandmarkOffset). */
  Vec3
  FaceDisplacement(const Vec3 & x, const SoftTissueParameters & p) const;
  /** Where the soft-tissue parameters carry the mean skin point x: the inverse of y -> y - FaceDisplacement(y) (the
   * nose modes; the age sag of cheeks, jowls and the tissue under the chin; identity elsewhere). */
  Vec3
  FaceWarp(const Vec3 & x, const SoftTissueParameters & p) const;
  /** Soft-tissue thickness (mm) that Skin() adds over the closed bone envelope at x; equals
   * InterpolateDepths(x, AnchorDepths(p)). */
  double
  TissueThickness(const Vec3 & x, const SoftTissueParameters & p) const;
  /** The anchors of the tissue-depth field on this anatomy's bone (the schematic positions, or for the real head the
   * schematic positions moved by the nearest bone landmark's offset). The last anchor is the background (scalp)
   * depth: it has a constant small weight everywhere and its listed position is the vertex, where only it acts. */
  const std::vector<Vec3> &
  GetDepthAnchorPositions() const;
  /** Names of the anchors, in the order of GetDepthAnchorPositions() (e.g. "glabella", "buccal_L", "background"). */
  const std::vector<std::string> &
  GetDepthAnchorNames() const;
  /** The tissue depth (mm) at each anchor for the parameters: the mean depth plus the effects of BMI, age and sex
   * (published regressions, non-linear) and of the local depth modes. */
  std::vector<double>
  AnchorDepths(const SoftTissueParameters & p) const;
  /** The smooth depth field (mm) at x from per-anchor depths (GetDepthAnchorPositions() order): a Shepard blend of
   * the primary anchors plus local Gaussian corrections that make the field take the given depth at each secondary
   * anchor. Linear in the depths. */
  double
  InterpolateDepths(const Vec3 & x, const std::vector<double> & anchorDepths) const;
  /** The real-minus-schematic offset of the bone landmark nearest to a schematic position (zero for the schematic
   * head): how features placed on the schematic head are moved onto the real one. */
  Vec3
  NearestLandmarkOffset(const Vec3 & schematicPosition, bool midline = false) const;
  /** CT value of the body's content at x ignoring bone: brain (grey and white matter, the CSF under the inner table,
   * the ventricles), eyes (vitreous, lens) and orbital fat, subcutaneous fat, the buccal fat pad, muscles (masseter,
   * temporalis, tongue and floor of the mouth, neck), nasal and ear cartilage, air cavities, other soft tissue.
   * `width` is the partial-volume ramp width (mm); `skinDepth` how deep x lies under the skin (mm, minus the skin
   * field): the layers under the skin start at max(width, DermisThickness), below the skin's ramp, and the value does
   * not depend on skinDepth beyond SkinLayerDepth(x, width), so a caller that only knows that x is deeper may pass a
   * large value. */
  double
  SoftTissue(const Vec3 & x, double width, double skinDepth = 1e9) const;
  /** The skin depth (mm) beyond which SoftTissue(x, width, skinDepth) does not depend on skinDepth: 4.2 mm (scalp) to
   * 9.2 mm for widths up to 1.2 mm (fat, the muscle under it, cartilage); changes by at most SkinLayerDepthSlope per
   * mm. */
  double
  SkinLayerDepth(const Vec3 & x, double width) const;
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

  /** Where the real head's data places a landmark: a bone landmark (the schematic templates' landmarks carried onto
   * the real skull by the data generator's fit, a few mm from the anatomical point) or a soft-tissue landmark of the
   * real face (headsq's hand-placed landmarks carried with its skin); false for an unknown name or the schematic head.
   * The ground truth refines it with the landmark's rule. */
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
  struct DepthField;

  void
  BuildDepthField();
  void
  AnchorDepths(const SoftTissueParameters & p, double * depths) const;
  double
  InterpolateDepths(const Vec3 & x, const double * depths) const;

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
  /** Where the line through x along `inward` enters ClosedBone() nearest to x (x itself when it does not). */
  Vec3
  ProjectOntoClosedBone(const Vec3 & x, const Vec3 & inward) const;
  /** How far behind x (on ClosedBone()) along `inward` the bone's surface is (negative: in front). */
  double
  BoneBehindClosedBone(const Vec3 & x, const Vec3 & inward) const;
  double
  MandibleSolid(const Vec3 & x, bool closed) const;
  static double
  Teeth(const std::vector<Tooth> & teeth, const Vec3 & x);
  double
  FatThickness(const Vec3 & mirrored, double * general) const;

  HeadAnatomyKind             m_Kind;
  std::unique_ptr<RealBone>   m_Real;
  std::unique_ptr<DepthField> m_Depth;
  std::vector<Tooth>          m_UpperTeeth;
  std::vector<Tooth>          m_LowerTeeth;
  // Where SoftTissue() places its structures (set by BuildSoftTissueFrame): real-minus-schematic offsets (left side)
  // that carry the muscles and fat pads with the bone they lie on (zero for the schematic head), and the eye and the
  // nose of this anatomy's face.
  struct SoftTissueFrame
  {
    Vec3 Zygoma{ Vec3::Zero() }, Gonion{ Vec3::Zero() }, Chin{ Vec3::Zero() }, Temporal{ Vec3::Zero() },
      Vault{ Vec3::Zero() };
    Vec3   Eye{ Vec3::Zero() };             ///< centre of the left eye
    Vec3   Subnasale{ Vec3::Zero() };       ///< soft-tissue subnasale
    double RhinionZ{ 0.0 }, NasionZ{ 0.0 }; ///< heights of the bone landmarks
  };
  void
                  BuildSoftTissueFrame();
  SoftTissueFrame m_SoftFrame;
  /** The real face's depth minus the mean published depth, interpolated smoothly from the anchors headsq covers. */
  double
  FaceDepthCorrection(const Vec3 & x) const;
  void
                      BuildFaceDepthCorrection();
  std::vector<Vec3>   m_FaceCorrectionCenters;
  std::vector<double> m_FaceCorrectionWeights;
  double              m_FaceCorrectionConstant{ 0.0 };
};
} // namespace cf

#endif
