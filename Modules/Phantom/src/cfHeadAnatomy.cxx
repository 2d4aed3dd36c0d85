#include "cfHeadAnatomy.h"

#include "cfPhantomMath.h"

#include "cfMacro.h"

#include <itkImage.h>
#include <itkImageFileReader.h>
#include <itkNrrdImageIO.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <fstream>
#include <map>

namespace cf
{
using namespace phantom;

namespace
{
// Vault: egg-shaped ellipsoid (narrower toward the base, which leaves the temporal fossae behind the
// zygomatic arches), cut by a skull-base surface that is high in front (anterior cranial fossa above the
// orbits), middle laterally (middle fossae above the condyles) and low at the back (posterior fossa).
const Vec3   kVaultCenter(0.0, 5.0, 30.0);
const Vec3   kVaultRadii(71.0, 88.0, 72.0);
const double kVaultThickness = 6.5;
const double kTableThickness = 1.8;
const double kSinusWall = 1.2; // the real head's thinnest wall around a synthesised air cavity, mm

const Vec3   kOrbitCenter(33.0, -82.0, 8.0); // x mirrored
const Vec3   kOrbitRadii(19.0, 27.0, 17.0);
const Vec3   kEyeCenter(33.0, -75.0, 8.0);
const double kEyeRadius = 12.0;
const Vec3   kCheekMassCenter(40.0, -36.0, -30.0); // x mirrored
const Vec3   kCheekMassRadii(8.0, 22.0, 18.0);

inline double
SkullBaseHeight(double x, double y)
{
  const double ax = std::abs(x);
  const double post = SmoothStep(15.0, 35.0, y);
  const double lat = SmoothStep(28.0, 42.0, ax) * (1.0 - post);
  const double ant = SmoothStep(-40.0, -58.0, y);
  return Mix(Mix(-30.0, -6.0, lat), 24.0, ant);
}

// Parabolic dental arch y = y0 + c x^2 and its arc length, to place the teeth.
double
ArcLength(double c, double x)
{
  const double a = 2.0 * c;
  return 0.5 * x * std::sqrt(1.0 + a * a * x * x) + std::asinh(a * x) / (2.0 * a);
}

std::vector<HeadAnatomy::Tooth>
MakeArch(double y0, double c, bool upper)
{
  // Per side: central and lateral incisor, canine, two premolars, first molar (mesio-distal half widths).
  const double                    along[6] = { 4.0, 3.1, 3.6, 3.4, 3.4, 4.8 };
  const double                    bucco[6] = { 3.0, 2.8, 3.6, 4.2, 4.2, 5.0 };
  const double                    vert[6] = { 5.5, 5.3, 6.0, 5.0, 5.0, 5.0 };
  std::vector<HeadAnatomy::Tooth> teeth;
  double                          s = 0.0;
  for (int k = 0; k < 6; ++k)
  {
    s += (k == 0 ? along[0] : along[k - 1] + along[k]) + (k == 0 ? 0.0 : 0.4);
    // Invert the arc length by bisection.
    double lo = 0.0, hi = 60.0;
    for (int it = 0; it < 60; ++it)
    {
      const double mid = 0.5 * (lo + hi);
      (ArcLength(c, mid) < s ? lo : hi) = mid;
    }
    const double x = 0.5 * (lo + hi);
    for (int side = -1; side <= 1; side += 2)
    {
      HeadAnatomy::Tooth t;
      const double       zc = upper ? -64.5 + vert[k] : -66.0 - vert[k];
      t.Center = Vec3(side * x, y0 + c * x * x, zc);
      Vec3 tangent(side * 1.0, 2.0 * c * x, 0.0);
      t.Tangent = tangent.normalized();
      t.Normal = Vec3(-t.Tangent.y(), t.Tangent.x(), 0.0);
      t.Semi = Vec3(along[k], bucco[k], vert[k]);
      teeth.push_back(t);
    }
  }
  return teeth;
}

// Mandibular body: a tall plate swept along this polyline (x >= 0 half, mirrored).
const int    kBodyPoints = 7;
const double kBodyX[kBodyPoints] = { 0.0, 10.0, 18.0, 25.0, 31.0, 40.0, 46.0 };
const double kBodyY[kBodyPoints] = { -78.0, -72.8, -61.2, -45.5, -30.0, -18.0, -12.0 };
const double kBodyLow[kBodyPoints] = { -94.0, -93.0, -91.5, -90.0, -89.0, -88.5, -88.0 };
const double kBodyHalf[kBodyPoints] = { 6.5, 6.3, 6.0, 5.7, 5.5, 5.2, 5.0 };
const double kAlveolarTop = -72.0;

// The subject's nose is the mean nose carried by a smooth displacement D (skin frame, schematic positions; the real
// head moves it by the rhinion's offset): the tip moves by (0, -projection, -droop), the nostrils by most of it, the
// alae and the root of the dorsum hardly; the lower nose widens by the width factor; the middle of the dorsum bulges
// forward by the hump; the alar wings bulge outward by the flare; the lower nose rides forward on the upper lip's
// tissue thickness (`lip`, mm; the windows in y are wide enough that all the nose modes and the lip at the latent
// clamp together keep |grad D| < 0.85). |grad D| < 0.85 for parameters within the latent clamp (test
// FaceWarpIsInjectiveAtTheClamp), so x -> x + D(x) is injective. Defining the nose by a warp (rather than by moving
// its parts one by one) gives the ground truth an exact correspondence for the nose, nostrils included.
Vec3
NoseDisplacement(const Vec3 & x, const HeadAnatomy::SoftTissueParameters & p, double lip)
{
  if (x.y() > -84.0 || x.z() > 22.0 || x.z() < -70.0 || std::abs(x.x()) > 32.0)
  {
    return Vec3::Zero();
  }
  const double ax = std::abs(x.x());
  const double lower = SmoothStep(22.0, -8.0, x.z()) * (1.0 - SmoothStep(-34.0, -66.0, x.z()));
  const double midline = 1.0 - SmoothStep(2.0, 24.0, ax);
  const double along = SmoothStep(-86.0, -116.0, x.y()) * lower * midline;
  const double droop = SmoothStep(-88.0, -114.0, x.y()) * lower * midline;
  const double base = lower * (1.0 - SmoothStep(16.0, 30.0, ax));
  const double widen = SmoothStep(-86.0, -104.0, x.y()) * base;
  const double ride = SmoothStep(-82.0, -106.0, x.y()) * base;
  const double dz = x.z() - 2.0;
  const double hump =
    std::exp(-dz * dz / 162.0) * lower * (1.0 - SmoothStep(4.0, 20.0, ax)) * SmoothStep(-86.0, -108.0, x.y());
  const Vec3   a(ax - 13.0, x.y() + 101.0, x.z() + 32.0);
  const double flare = std::exp(-(a.x() * a.x() + a.y() * a.y()) / 128.0 - a.z() * a.z() / 98.0) *
                       SmoothStep(0.0, 16.0, ax) * (1.0 - SmoothStep(22.0, 30.0, ax)) * SmoothStep(-84.0, -92.0, x.y());
  const double side = x.x() < 0.0 ? -1.0 : 1.0;
  return Vec3(p.NoseWidth * x.x() * widen + side * p.NostrilFlare * flare,
              -p.NoseProjection * along - lip * ride - p.DorsumHump * hump,
              -p.NoseDroop * droop);
}

// Downward sag (mm) of the cheeks, jowls and the tissue under the chin with age: grows slowly, steeper after 50.
// No published value was found for the displacement itself; see Modules/Phantom/README.md for the choice.
double
SagAmount(double age)
{
  const double late = std::max(0.0, age - 50.0);
  const double lateMean = std::max(0.0, HeadAnatomy::SoftTissueParameters::MeanAge - 50.0);
  return 0.025 * (age - HeadAnatomy::SoftTissueParameters::MeanAge) + 0.08 * (late * late - lateMean * lateMean) / 30.0;
}

// Where the sag acts (schematic frame): the cheeks and jowls lateral to the mouth, and the tissue under the chin.
double
SagWeight(const Vec3 & x)
{
  if (x.y() > 0.0 || x.z() > -5.0 || x.z() < -140.0)
  {
    return 0.0;
  }
  const double ax = std::abs(x.x());
  const double lateral = SmoothStep(16.0, 32.0, ax);
  const double cheek = SmoothStep(-5.0, -25.0, x.z()) * (1.0 - SmoothStep(-105.0, -125.0, x.z()));
  const double under = SmoothStep(-82.0, -98.0, x.z()) * (1.0 - SmoothStep(-120.0, -140.0, x.z()));
  return SmoothStep(0.0, -25.0, x.y()) * Mix(under, cheek, lateral);
}

inline double
Occupancy(double d, double width)
{
  return Clamp(0.5 - d / (2.0 * width), 0.0, 1.0);
}

// ---- The CT values inside the body (SoftTissue() and the teeth's interior HU). Positions are schematic (left side,
// x mirrored); the real head moves each structure by the offset of the bone it lies on (HeadAnatomy::m_SoftFrame).
const double kDermis = HeadAnatomy::DermisThickness; // over the layers that follow the skin (at least the ramp width)
const double kMaximumFat = 7.0;                      // mm, the thickest subcutaneous fat (FatThickness)
const double kEnamelThickness = 1.5;                 // mm, over the crown
const double kPulpDepth = 2.6;                       // mm inside the tooth where the pulp begins
const double kUpperCervical = -57.0; // the schematic maxilla's alveolar border: crowns below, roots above
// Masseter: from under the zygomatic arch to the lateral surface of the ramus above the angle (a capsule flattened
// across, 24 mm wide and 18 mm thick, its medial half in the ramus: the bone replaces it there, so that the muscle
// lies on the ramus of either head).
const Vec3   kMasseterTop(56.0, -28.0, -16.0);
const Vec3   kMasseterBottom(56.0, -8.0, -82.0);
const double kMasseterRadius = 12.0;
const double kMasseterFlat = 12.0 / 9.0;
// Tongue and the floor of the mouth (mylohyoid, geniohyoid, digastric) inside the mandibular arch.
const Vec3 kTongueCenter(0.0, -50.0, -74.0);
const Vec3 kTongueRadii(21.0, 28.0, 15.0);
const Vec3 kMouthFloorCenter(0.0, -58.0, -96.0);
const Vec3 kMouthFloorRadii(20.0, 22.0, 8.0);
// Buccal fat pad: the front of the cheek mass under the zygoma (ClosedBone's kCheekMassCenter), before the masseter.
const Vec3 kBuccalFatCenter(44.0, -46.0, -34.0);
const Vec3 kBuccalFatRadii(7.0, 10.0, 11.0);
// Centre of the thick subcutaneous fat of the cheek (malar and buccal).
const Vec3   kCheekFatCenter(52.0, -70.0, -38.0);
const double kCheekFatRadius = 30.0;
// The axis of the ear's cartilage: the synthesised bony meatus's axis, from inside the bone to beyond either skin.
const Vec3 kEarCartilageStart(54.0, 12.0, -12.0);
const Vec3 kEarCartilageEnd(72.0, 12.0, -12.0);
// The schematic face's subnasale, and how far behind the closed lid the eye's centre lies (the eye's radius plus 2 mm:
// the cornea just behind the lid).
const Vec3   kSchematicSubnasale(0.0, -99.0, -41.0);
const double kEyeBehindLid = 14.0;
// Lower border of the mandible at the angle and the porion (schematic landmarks): the neck below and behind them.
const Vec3 kGonion(51.1, -0.3, -94.1);
const Vec3 kPorion(58.0, 12.0, -8.5);

// 1 at the centre, 0 beyond radius r, smooth.
inline double
Bump(const Vec3 & d, double r)
{
  const double t = 1.0 - d.squaredNorm() / (r * r);
  return t > 0.0 ? t * t : 0.0;
}

inline Vec3
MirrorX(const Vec3 & v)
{
  return Vec3(-v.x(), v.y(), v.z());
}

// Enamel over the crown, dentine beneath it and in the root, the pulp in the core. `depth`: mm inside the tooth;
// `crown`: 1 in the crown, 0 in the root.
inline double
ToothInteriorHU(double depth, double crown)
{
  const double enamel = crown * (1.0 - SmoothStep(kEnamelThickness - 0.3, kEnamelThickness + 0.3, depth));
  const double pulp = SmoothStep(kPulpDepth - 0.4, kPulpDepth + 0.4, depth);
  return Mix(Mix(HeadAnatomy::DentineHU, HeadAnatomy::EnamelHU, enamel), HeadAnatomy::PulpHU, pulp);
}
} // namespace

const char *
HeadAnatomyKindName(HeadAnatomyKind kind)
{
  return kind == HeadAnatomyKind::Real ? "real" : "schematic";
}

HeadAnatomyKind
HeadAnatomyKindFromName(const std::string & name)
{
  if (name == "real")
  {
    return HeadAnatomyKind::Real;
  }
  if (name == "schematic")
  {
    return HeadAnatomyKind::Schematic;
  }
  cfThrowMacro("unknown phantom anatomy '" << name << "' (real or schematic)");
}

// A signed distance sampled on a regular grid (mm; negative inside), trilinear between the nodes. The grids hold
// exact values within Clamp mm of the surface and "at least Clamp" beyond; outside the grid the distance to its box
// plus Clamp is a lower bound.
// Where the face grid hands over to the skull's envelope (mm): its skin is whole up to kFaceTopMargin below its top
// cut and above its bottom cut, blended across the top cut (kFaceBlendOut, kFaceTopBlendIn), above the bottom cut and
// in front of the ears.
constexpr double kFaceTopMargin = 2.0;
// The midline profile (mm): rays along +y from kProfileFront over kProfileDepth; each midline landmark is searched
// within kMidlineWindow of its fitted height (of the nasal bones' tip).
constexpr double kProfileFront = -140.0;
constexpr double kProfileDepth = 120.0;
constexpr double kMidlineWindow = 12.0;
constexpr double kApertureAboveSubspinale = 8.0; // mm: the aperture's floor over subspinale (the nasal spine's base)
constexpr double kLateralStart = 110.0;          // mm from the midline: lateral rays start outside every head
constexpr double kEuryonWindow = 15.0;           // mm around the fitted euryon (front-back and up-down)
constexpr double kZygionWindow = 12.0;           // mm front-back around the fitted zygion (half that up-down)
constexpr double kSymphysisInside = 8.0;         // mm behind pogonion and above menton: inside the chin's bone
constexpr double kAnchorOnBone = 1.0;        // mm: a depth anchor this close to the envelope measures headsq's depth
constexpr double kMaximumAnchorShift = 22.0; // mm: how far an anchor may move onto the real head's envelope
// Radius (mm) of the basis that interpolates the real face's depth corrections between the depth anchors: about the
// anchors' spacing over the face.
constexpr double kFaceCorrectionSigma = 10;
// Ridge on the basis: anchors a few mm apart (pogonion, menton) with different corrections are averaged, not fitted
// by large opposite weights.
constexpr double kFaceCorrectionSmoothing = 0.05;
constexpr double kFaceCorrectionInvTwoSigma2 = 1.0 / (2.0 * kFaceCorrectionSigma * kFaceCorrectionSigma);
constexpr double kFaceBottomMargin = 2.0;
// Beyond its cuts the face grid holds the vertical walls that closed headsq's open skin (a continuation of the skin
// that is close for a few mm): the blend runs from kFaceBlendOut mm beyond a cut to kFaceBlendIn mm inside it.
constexpr double kFaceBlendOut = 8.0;
constexpr double kFaceTopBlendIn = 18.0; // down to the upper eyelids' crease
constexpr double kFaceBottomBlend = 12.0;
constexpr double kFaceBackBlend = 25.0;
constexpr double kFaceEarGap = 25.0;   // mm behind the ear canals: the ears are the face's
constexpr double kFaceNeckGap = 15.0;  // mm in front of the ear canals: below the ear lobes
constexpr double kFaceEarLobe = -25.0; // mm below the ear canals

struct HeadAnatomy::RealBone
{
  struct Grid
  {
    std::vector<short> Values; // in steps of Step mm (as stored: half the memory of floats)
    double             Step{ 0.05 };
    Vec3               Origin{ Vec3::Zero() };
    double             Spacing{ 1.0 };
    int                Size[3]{ 0, 0, 0 };
    double             Saturation{ 8.0 };

    std::array<double, 6>
    Bounds() const
    {
      return { Origin.x(),
               Origin.y(),
               Origin.z(),
               Origin.x() + (Size[0] - 1) * Spacing,
               Origin.y() + (Size[1] - 1) * Spacing,
               Origin.z() + (Size[2] - 1) * Spacing };
    }

    double
    operator()(const Vec3 & x) const
    {
      const Vec3 u = (x - Origin) / Spacing;
      int        i[3];
      double     f[3];
      double     outside = 0.0;
      for (int k = 0; k < 3; ++k)
      {
        const double c = Clamp(u[k], 0.0, Size[k] - 1.000001);
        outside = std::max(outside, std::abs(u[k] - c) * Spacing);
        i[k] = static_cast<int>(c);
        f[k] = c - i[k];
      }
      if (outside > 0.0)
      {
        return Saturation + outside;
      }
      const size_t  sx = 1, sy = static_cast<size_t>(Size[0]), sz = sy * static_cast<size_t>(Size[1]);
      const short * v = Values.data() + i[0] * sx + i[1] * sy + i[2] * sz;
      const double  c00 = v[0] + f[0] * (v[sx] - v[0]);
      const double  c10 = v[sy] + f[0] * (v[sy + sx] - v[sy]);
      const double  c01 = v[sz] + f[0] * (v[sz + sx] - v[sz]);
      const double  c11 = v[sz + sy] + f[0] * (v[sz + sy + sx] - v[sz + sy]);
      const double  c0 = c00 + f[1] * (c10 - c00);
      const double  c1 = c01 + f[1] * (c11 - c01);
      return Step * (c0 + f[2] * (c1 - c0));
    }
  };

  Grid                        Cranium, Mandible, Envelope;
  double                      ApertureFloor{ 0.0 }; // height of the piriform aperture's floor (midline)
  std::map<std::string, Vec3> Landmarks, SchematicLandmarks;
  std::string                 Checksum;

  // The face: headsq's skin carried onto the real skull (Testing/Tools/RealHead/cfMakeRealHeadFace.cxx), and where it
  // is whole (below the top cut, a height profile across x; above the bottom cut; in front of the ears' backs).
  bool                HasFace{ false };
  Grid                Face;
  double              FaceTopStart{ 0.0 }, FaceTopStep{ 1.0 };
  std::vector<double> FaceTop;
  double              FaceBottom{ 0.0 }, FaceBack{ 0.0 };
  // The face grid is used in front of the ears only: behind them headsq's skin (its neck and cheeks on a head-rest)
  // departs from the real skull's envelope by more than a blend can hide.
  double FaceFront{ 0.0 };
  double EarCanalHeight{ 0.0 };
  // The eyes sit in the real orbits: the schematic eye moved by the orbitales' offset (left side; right mirrored).
  Vec3                        EyeOffset{ Vec3::Zero() };
  std::map<std::string, Vec3> FaceLandmarks;

  /** How much of the skin is the face grid's (1 where headsq's skin is whole, 0 beyond its cuts). */
  double
  FaceTopAt(double x) const
  {
    const double u = Clamp((x - FaceTopStart) / FaceTopStep, 0.0, FaceTop.size() - 1.000001);
    const auto   i = static_cast<size_t>(u);
    return FaceTop[i] + (u - i) * (FaceTop[i + 1] - FaceTop[i]);
  }
  /** True where headsq's skin is whole (its depth can be measured there). */
  bool
  FaceCovers(const Vec3 & x) const
  {
    return HasFace && x.y() < FaceBack && x.z() > FaceBottom + kFaceBottomMargin &&
           x.z() < FaceTopAt(x.x()) - kFaceTopMargin;
  }
  double
  FaceWeight(const Vec3 & x) const
  {
    if (!HasFace || x.y() > FaceFront || x.z() < FaceBottom)
    {
      return 0.0;
    }
    const double top = this->FaceTopAt(x.x());
    // Behind the jaw (below the ear lobes) the face stops in front of the neck, whose skin headsq has on a head-rest.
    const double front =
      FaceFront - (kFaceEarGap + kFaceNeckGap) * SmoothStep(kFaceEarLobe, kFaceEarLobe - 20.0, x.z() - EarCanalHeight);
    return SmoothStep(top + kFaceBlendOut, top - kFaceTopBlendIn, x.z()) *
           SmoothStep(FaceBottom + kFaceBottomMargin, FaceBottom + kFaceBottomMargin + kFaceBottomBlend, x.z()) *
           SmoothStep(front, front - kFaceBackBlend, x.y());
  }

  static Grid
  Read(const std::string & path, double step, double clamp)
  {
    using ImageType = itk::Image<short, 3>;
    auto reader = itk::ImageFileReader<ImageType>::New();
    reader->SetImageIO(itk::NrrdImageIO::New());
    reader->SetFileName(path);
    try
    {
      reader->Update();
    }
    catch (const itk::ExceptionObject & e)
    {
      cfThrowMacro(path << ": cannot read the real head's distance grid (" << e.GetDescription() << ")");
    }
    const ImageType * image = reader->GetOutput();
    Grid              g;
    const auto        size = image->GetLargestPossibleRegion().GetSize();
    for (int k = 0; k < 3; ++k)
    {
      g.Size[k] = static_cast<int>(size[k]);
      g.Origin[k] = image->GetOrigin()[k];
    }
    g.Spacing = image->GetSpacing()[0];
    g.Saturation = clamp;
    const size_t n = image->GetLargestPossibleRegion().GetNumberOfPixels();
    g.Step = step;
    g.Values.assign(image->GetBufferPointer(), image->GetBufferPointer() + n);
    return g;
  }

  explicit RealBone(const std::string & folder)
  {
    const std::string description = folder + "/real_head.json";
    std::ifstream     in(description);
    if (!in)
    {
      cfThrowMacro(description << ": cannot open the real head's description (set CRANIOFACE_PHANTOM_DATA_DIR to the "
                                  "folder holding RealHead/, or use the schematic anatomy)");
    }
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    nlohmann::json    d;
    try
    {
      d = nlohmann::json::parse(text);
      const double step = d.at("distanceStep").get<double>();
      const double clamp = d.at("distanceClamp").get<double>();
      Cranium = Read(folder + "/" + d.at("grids").at("cranium").get<std::string>(), step, clamp);
      Mandible = Read(folder + "/" + d.at("grids").at("mandible").get<std::string>(), step, clamp);
      Envelope =
        Read(folder + "/" + d.at("grids").at("envelope").get<std::string>(), step, d.at("envelopeClamp").get<double>());
      for (const auto & l : d.at("fittedLandmarks").items())
      {
        const auto p = l.value().get<std::vector<double>>();
        Landmarks[l.key()] = Vec3(p.at(0), p.at(1), p.at(2));
      }
      for (const auto & l : d.at("schematicLandmarks").items())
      {
        const auto p = l.value().get<std::vector<double>>();
        SchematicLandmarks[l.key()] = Vec3(p.at(0), p.at(1), p.at(2));
      }
      {
        const Vec3 l = Landmarks.at("orbitale_L") - SchematicLandmarks.at("orbitale_L");
        const Vec3 r = Landmarks.at("orbitale_R") - SchematicLandmarks.at("orbitale_R");
        EyeOffset = 0.5 * (l + Vec3(-r.x(), r.y(), r.z()));
      }
      if (d.at("grids").contains("face"))
      {
        const auto & face = d.at("face");
        Face = Read(folder + "/" + d.at("grids").at("face").get<std::string>(), step, face.at("clamp").get<double>());
        FaceTopStart = face.at("coverageTopByX").at("start").get<double>();
        FaceTopStep = face.at("coverageTopByX").at("step").get<double>();
        FaceTop = face.at("coverageTopByX").at("z").get<std::vector<double>>();
        FaceBottom = face.at("coverageBottom").get<double>();
        FaceBack = face.at("back").get<double>();
        for (const auto & l : face.at("landmarks").items())
        {
          const auto p = l.value().get<std::vector<double>>();
          FaceLandmarks[l.key()] = Vec3(p.at(0), p.at(1), p.at(2));
        }
        FaceFront =
          std::min(FaceBack, 0.5 * (Landmarks.at("porion_L").y() + Landmarks.at("porion_R").y()) + kFaceEarGap);
        EarCanalHeight = 0.5 * (Landmarks.at("porion_L").z() + Landmarks.at("porion_R").z());
        HasFace = FaceTop.size() >= 2;
      }
    }
    catch (const nlohmann::json::exception & e)
    {
      cfThrowMacro(description << ": not a real head description (" << e.what() << ")");
    }
    // The checksum names the data (the description and every grid's values), so that meshes cached from other data
    // are not reused.
    std::uint64_t hash = 1469598103934665603ull; // FNV-1a
    auto          add = [&hash](const unsigned char * bytes, size_t n) {
      for (size_t i = 0; i < n; ++i)
      {
        hash = (hash ^ bytes[i]) * 1099511628211ull;
      }
    };
    add(reinterpret_cast<const unsigned char *>(text.data()), text.size());
    for (const Grid * g : { &Cranium, &Mandible, &Envelope, &Face })
    {
      add(reinterpret_cast<const unsigned char *>(g->Values.data()), g->Values.size() * sizeof(short));
    }
    char buffer[17];
    std::snprintf(buffer, sizeof(buffer), "%016llx", static_cast<unsigned long long>(hash));
    Checksum.assign(buffer, 8);
    this->PlaceLandmarksByDefinition();
    ApertureFloor = Landmarks.at("subspinale").z() + kApertureAboveSubspinale;
  }

  /** Where the line from `from` along `direction` first enters the bone `g` within `length` mm (false: it does not). */
  static bool
  Entry(const Grid & g, const Vec3 & from, const Vec3 & direction, double length, Vec3 & entry)
  {
    constexpr double kStep = 0.25;
    if (g(from) <= 0.0)
    {
      return false;
    }
    for (double t = kStep; t <= length; t += kStep)
    {
      if (g(from + t * direction) <= 0.0)
      {
        double lo = t - kStep, hi = t;
        for (int it = 0; it < 20; ++it)
        {
          const double mid = 0.5 * (lo + hi);
          (g(from + mid * direction) > 0.0 ? lo : hi) = mid;
        }
        entry = from + hi * direction;
        return true;
      }
    }
    return false;
  }
  /** The bone's midline profile seen from the front at height z: where a ray along +y at x = 0 enters it. */
  static bool
  FrontAt(const Grid & g, double z, Vec3 & entry)
  {
    return Entry(g, Vec3(0.0, kProfileFront, z), Vec3(0.0, 1.0, 0.0), kProfileDepth, entry);
  }

  /**
   * The midline landmarks (and the orbitales, euryons, zygia) by their definitions on the real bone: the fitted
   * schematic templates leave them off it (Documentation/RealHead.md says by how much). The other landmarks keep their
   * fitted positions.
   */
  void
  PlaceLandmarksByDefinition()
  {
    // The extreme of the front profile over heights [z0, z1]: most anterior (sign +1) or most posterior (-1).
    auto extreme = [](const Grid & g, double z0, double z1, double sign, Vec3 & best) {
      bool found = false;
      for (double z = z0; z <= z1; z += 0.25)
      {
        Vec3 e;
        if (FrontAt(g, z, e) && (!found || sign * (best.y() - e.y()) > 0.0))
        {
          best = e;
          found = true;
        }
      }
      return found;
    };
    auto set = [this](const char * name, const Vec3 & p) { Landmarks[name] = p; };
    // The deepest point of the profile between heights z0 < z1: farthest behind the chord between its ends (the
    // definition of nasion and subspinale; also where the profile has no local maximum there).
    auto deepest = [](const Grid & g, double z0, double z1, Vec3 & best) {
      Vec3 a, b;
      if (!FrontAt(g, z0, a) || !FrontAt(g, z1, b))
      {
        return false;
      }
      const Vec3 chord = (b - a).normalized();
      double     depth = -1e9;
      for (double z = z0; z <= z1; z += 0.25)
      {
        Vec3 e;
        if (FrontAt(g, z, e))
        {
          // Behind the chord: +y side of it in the midline plane.
          const Vec3   r = e - a;
          const double d = r.y() * chord.z() - r.z() * chord.y();
          if (d > depth)
          {
            depth = d;
            best = e;
          }
        }
      }
      return depth > -1e9;
    };
    Vec3 p;
    // Rhinion: the nasal bones' tip, the most anterior point of the profile around its fitted height (below it the
    // profile falls back into the piriform aperture); glabella: the most anterior point of the frontal bone above the
    // nasion; nasion: the deepest point of the profile between the two.
    Vec3 rhinion, glabella;
    if (!extreme(Cranium,
                 Landmarks.at("rhinion").z() - kMidlineWindow / 2.0,
                 Landmarks.at("rhinion").z() + kMidlineWindow,
                 1.0,
                 rhinion) ||
        !extreme(Cranium, rhinion.z() + kMidlineWindow, rhinion.z() + 3.0 * kMidlineWindow, 1.0, glabella) ||
        !deepest(Cranium, rhinion.z(), glabella.z(), p))
    {
      return;
    }
    set("rhinion", rhinion);
    set("glabella", glabella);
    set("nasion", p);
    // The maxilla: prosthion on the profile at its fitted height; the anterior nasal spine the most anterior point
    // below the aperture; subspinale the deepest point between them.
    Vec3 prosthion, spine;
    if (FrontAt(Cranium, Landmarks.at("prosthion").z(), prosthion) &&
        extreme(Cranium, prosthion.z(), rhinion.z() - kMidlineWindow, 1.0, spine) &&
        deepest(Cranium, prosthion.z(), spine.z(), p))
    {
      set("prosthion", prosthion);
      set("subspinale", p);
    }
    // Orbitale: the fitted point moved back onto the front of the bone (the fitted one lies up to ~10 mm in front of
    // the real margin); the margin's lowest point itself is not searched (the floor rises behind it).
    for (const char * name : { "orbitale_L", "orbitale_R" })
    {
      const Vec3 fitted = Landmarks.at(name);
      if (Entry(Cranium, Vec3(fitted.x(), kProfileFront, fitted.z()), Vec3(0.0, 1.0, 0.0), kProfileDepth, p))
      {
        set(name, p);
      }
    }
    // Euryon and zygion: the most lateral points of the vault and of the zygomatic arch, rays from the side over a
    // window around the fitted point (the fitted euryons lay outside the vault).
    auto lateral = [this](const char * name, double halfY, double halfZ) {
      const Vec3   fitted = Landmarks.at(name);
      const double side = fitted.x() >= 0.0 ? 1.0 : -1.0;
      Vec3         best = fitted, e;
      bool         found = false;
      for (double y = fitted.y() - halfY; y <= fitted.y() + halfY; y += 0.5)
      {
        for (double z = fitted.z() - halfZ; z <= fitted.z() + halfZ; z += 0.5)
        {
          if (Entry(Cranium, Vec3(side * kLateralStart, y, z), Vec3(-side, 0.0, 0.0), kLateralStart, e) &&
              (!found || side * e.x() > side * best.x()))
          {
            best = e;
            found = true;
          }
        }
      }
      if (found)
      {
        Landmarks[name] = best;
      }
    };
    for (const char * name : { "euryon_L", "euryon_R" })
    {
      lateral(name, kEuryonWindow, kEuryonWindow);
    }
    for (const char * name : { "zygion_L", "zygion_R" })
    {
      lateral(name, kZygionWindow, kZygionWindow / 2.0);
    }
    // The chin: pogonion the most anterior point of the symphysis, menton its lowest, gnathion between them on the
    // outline (the bisector of the two directions, from inside the symphysis).
    const Vec3 pogonion = Landmarks.at("pogonion");
    Vec3       pog;
    if (!extreme(Mandible, pogonion.z() - kMidlineWindow, pogonion.z() + kMidlineWindow, 1.0, pog))
    {
      return;
    }
    set("pogonion", pog);
    Vec3 men = Landmarks.at("menton");
    bool foundMenton = false;
    for (double y = pog.y(); y <= pog.y() + 2.0 * kMidlineWindow; y += 0.25)
    {
      Vec3 e;
      if (Entry(Mandible, Vec3(0.0, y, pog.z() - kProfileDepth / 2.0), Vec3(0.0, 0.0, 1.0), kProfileDepth / 2.0, e) &&
          (!foundMenton || e.z() < men.z()))
      {
        men = e;
        foundMenton = true;
      }
    }
    set("menton", men);
    const Vec3 inside(0.0, pog.y() + kSymphysisInside, men.z() + kSymphysisInside);
    const Vec3 out = Vec3(0.0, -1.0, -1.0).normalized();
    if (Mandible(inside) < 0.0 && Entry(Mandible, inside + 40.0 * out, -out, 40.0, p))
    {
      set("gnathion", p);
    }
  }
};

namespace
{
std::atomic<int> gDefaultKind{ -1 };
}

HeadAnatomy::HeadAnatomy(HeadAnatomyKind kind)
  : m_Kind(kind)
{
  m_UpperTeeth = MakeArch(-80.0, 0.05, true);
  m_LowerTeeth = MakeArch(-78.0, 0.052, false);
  if (kind == HeadAnatomyKind::Real)
  {
    m_Real = std::make_unique<RealBone>(DataDirectory() + "/RealHead");
  }
  this->BuildDepthField();
  this->BuildFaceDepthCorrection();
  this->BuildSoftTissueFrame();
}

void
HeadAnatomy::BuildSoftTissueFrame()
{
  auto & f = m_SoftFrame;
  // The schematic head's own positions.
  f.Eye = kEyeCenter;
  f.Subnasale = kSchematicSubnasale;
  f.RhinionZ = -4.0;
  f.NasionZ = 27.0;
  if (!m_Real)
  {
    return;
  }
  // The muscles and fat pads follow the bone they lie on (left side; a right landmark is mirrored).
  auto offset = [this](const char * left, const char * right) {
    return Vec3(0.5 * (this->LandmarkOffset(left) + MirrorX(this->LandmarkOffset(right))));
  };
  f.Zygoma = offset("zygion_L", "zygion_R");
  f.Gonion = offset("gonion_L", "gonion_R");
  f.Chin = (this->LandmarkOffset("pogonion") + this->LandmarkOffset("gnathion") + f.Gonion) / 3.0;
  f.Chin.x() = 0.0;
  f.Temporal = 0.5 * (offset("porion_L", "porion_R") + offset("euryon_L", "euryon_R"));
  f.Vault = (this->LandmarkOffset("bregma") + this->LandmarkOffset("glabella") +
             this->LandmarkOffset("opisthocranion") + offset("euryon_L", "euryon_R")) /
            4.0;
  Vec3 p;
  f.RhinionZ = this->ApproximateLandmark("rhinion", p) ? p.z() : f.RhinionZ;
  f.NasionZ = this->ApproximateLandmark("nasion", p) ? p.z() : f.NasionZ;
  f.Subnasale = this->ApproximateLandmark("subnasale", p) ? p : f.Subnasale + this->LandmarkOffset("rhinion");
  // The eye: in the orbit (moved by the orbitale), its centre kEyeBehindLid behind the closed lid of this face.
  const Vec3                 eye = kEyeCenter + offset("orbitale_L", "orbitale_R");
  const SoftTissueParameters mean;
  for (double y = eye.y() + 10.0; y > eye.y() - 40.0; y -= 0.1)
  {
    if (this->Skin(Vec3(eye.x(), y, eye.z()), mean) > 0.0)
    {
      f.Eye = Vec3(eye.x(), std::max(eye.y(), y + kEyeBehindLid), eye.z());
      break;
    }
  }
}

HeadAnatomy::~HeadAnatomy() = default;

std::string
HeadAnatomy::DataDirectory()
{
  if (const char * env = std::getenv("CRANIOFACE_PHANTOM_DATA_DIR"))
  {
    return env;
  }
#ifdef CRANIOFACE_PHANTOM_INSTALLED_DATA_DIR
  if (std::ifstream(std::string(CRANIOFACE_PHANTOM_INSTALLED_DATA_DIR) + "/RealHead/real_head.json"))
  {
    return CRANIOFACE_PHANTOM_INSTALLED_DATA_DIR;
  }
#endif
#ifdef CRANIOFACE_PHANTOM_SOURCE_DATA_DIR
  return CRANIOFACE_PHANTOM_SOURCE_DATA_DIR;
#else
  return "data";
#endif
}

void
HeadAnatomy::SetDefaultKind(HeadAnatomyKind kind)
{
  gDefaultKind = static_cast<int>(kind);
}

HeadAnatomyKind
HeadAnatomy::GetDefaultKind()
{
  int k = gDefaultKind.load();
  if (k < 0)
  {
    const char * env = std::getenv("CRANIOFACE_PHANTOM_ANATOMY");
    k = static_cast<int>(env && *env ? HeadAnatomyKindFromName(env) : HeadAnatomyKind::Real);
    int expected = -1;
    gDefaultKind.compare_exchange_strong(expected, k);
    k = gDefaultKind.load();
  }
  return static_cast<HeadAnatomyKind>(k);
}

const HeadAnatomy &
HeadAnatomy::Instance()
{
  return Instance(GetDefaultKind());
}

const HeadAnatomy &
HeadAnatomy::Instance(HeadAnatomyKind kind)
{
  if (kind == HeadAnatomyKind::Real)
  {
    static const HeadAnatomy real(HeadAnatomyKind::Real);
    return real;
  }
  static const HeadAnatomy schematic(HeadAnatomyKind::Schematic);
  return schematic;
}

HeadAnatomy::Vec3
HeadAnatomy::LandmarkOffset(const std::string & boneLandmark) const
{
  if (!m_Real)
  {
    return Vec3::Zero();
  }
  const auto a = m_Real->Landmarks.find(boneLandmark);
  const auto b = m_Real->SchematicLandmarks.find(boneLandmark);
  return a == m_Real->Landmarks.end() || b == m_Real->SchematicLandmarks.end() ? Vec3::Zero()
                                                                               : Vec3(a->second - b->second);
}

std::string
HeadAnatomy::GetSignature() const
{
  return m_Real ? std::string("real-") + m_Real->Checksum : std::string("schematic");
}

bool
HeadAnatomy::ApproximateLandmark(const std::string & name, Vec3 & position) const
{
  if (!m_Real)
  {
    return false;
  }
  for (const auto * landmarks : { &m_Real->Landmarks, &m_Real->FaceLandmarks })
  {
    const auto it = landmarks->find(name);
    if (it != landmarks->end())
    {
      position = it->second;
      return true;
    }
  }
  if (!m_Real->HasFace)
  {
    return false;
  }
  // Soft-tissue landmarks headsq's hand landmarks lack: the mouth line between the lips; the soft glabella and nasion
  // in front of the bone landmarks by the mean depth.
  const auto & face = m_Real->FaceLandmarks;
  if (name == "stomion" && face.count("labrale_superius") && face.count("labrale_inferius"))
  {
    position = 0.5 * (face.at("labrale_superius") + face.at("labrale_inferius"));
    return true;
  }
  if (name == "glabella_soft" || name == "nasion_soft")
  {
    const Vec3 bone = m_Real->Landmarks.at(name.substr(0, name.size() - 5));
    position = bone - Vec3(0.0, this->TissueThickness(bone, SoftTissueParameters()), 0.0);
    return true;
  }
  return false;
}

std::array<double, 6>
HeadAnatomy::GetCraniumBounds() const
{
  if (m_Real)
  {
    return m_Real->Cranium.Bounds();
  }
  return { -80.0, -102.0, -78.0, 80.0, 102.0, 108.0 };
}

std::array<double, 6>
HeadAnatomy::GetMandibleBounds() const
{
  if (m_Real)
  {
    return m_Real->Mandible.Bounds();
  }
  return { -64.0, -96.0, -106.0, 64.0, 12.0, -6.0 };
}

std::array<double, 6>
HeadAnatomy::GetSkinBounds() const
{
  if (m_Real)
  {
    // The envelope plus the thickest tissue (cheeks, nose); the neck is cut at the phantom's usual height.
    auto b = m_Real->Envelope.Bounds();
    return { b[0] - 20.0, b[1] - 30.0, -160.0, b[3] + 20.0, b[4] + 20.0, b[5] + 15.0 };
  }
  return { -96.0, -130.0, -160.0, 96.0, 120.0, 120.0 };
}

double
HeadAnatomy::Teeth(const std::vector<Tooth> & teeth, const Vec3 & x)
{
  double d = 1e9;
  for (const auto & t : teeth)
  {
    const Vec3 p = x - t.Center;
    if (std::abs(p.x()) > 9.0 || std::abs(p.y()) > 9.0 || std::abs(p.z()) > 9.0)
    {
      continue;
    }
    const Vec3 q(p.dot(t.Tangent), p.dot(t.Normal), p.z());
    d = std::min(d, Ellipsoid(q, t.Semi));
  }
  return d;
}

double
HeadAnatomy::VaultBody(const Vec3 & x) const
{
  Vec3         p = x - kVaultCenter;
  const double taper = 1.0 - 0.2 * SmoothStep(40.0, -10.0, x.z());
  p.x() /= taper;
  const double e = Ellipsoid(p, kVaultRadii) * (0.5 + 0.5 * taper);
  return SMax(e, SkullBaseHeight(x.x(), x.y()) - x.z(), 6.0);
}

double
HeadAnatomy::AirCarve(const Vec3 & x) const
{
  if (std::abs(x.x()) > 36.0 || x.y() < -100.0 || x.y() > -30.0 || x.z() < -48.0 || x.z() > 16.0)
  {
    return 10.0;
  }
  // Piriform aperture (pear-shaped: an ellipsoid), nasal cavity, ethmoid air between the orbits, maxillary
  // sinuses opening into the cavity.
  double d = Ellipsoid(x - Vec3(0.0, -84.0, -24.0), Vec3(12.0, 10.0, 18.0));
  d = SMin(d, RoundBox(x - Vec3(0.0, -60.0, -26.0), Vec3(10.0, 24.0, 14.0), 4.0), 3.0);
  d = SMin(d, Ellipsoid(x - Vec3(0.0, -68.0, -2.0), Vec3(8.0, 16.0, 14.0)), 3.0);
  const Vec3 s(std::abs(x.x()) - 20.0, x.y() + 54.0, x.z() + 26.0);
  d = SMin(d, Ellipsoid(s, Vec3(8.0, 7.0, 11.0)), 3.0);
  return d;
}

double
HeadAnatomy::Airway(const Vec3 & x) const
{
  double d = AirCarve(x);
  if (std::abs(x.x()) < 20.0 && x.y() > -50.0 && x.y() < 0.0)
  {
    d = SMin(d, Capsule(x, Vec3(0.0, -38.0, -28.0), Vec3(0.0, -22.0, -80.0), 8.0), 4.0);
    d = std::min(d, Capsule(x, Vec3(0.0, -22.0, -80.0), Vec3(0.0, -14.0, -320.0), 8.0));
  }
  return d;
}

// The endocranial cavity (negative inside): the outer surface offset inward by the vault's thickness, above the
// skull base; the foramen magnum opens it below.
double
HeadAnatomy::RealEndocranium(const Vec3 & x, double outer) const
{
  return std::max(outer + kVaultThickness, SkullBaseHeight(x.x(), x.y()) - x.z());
}

double
HeadAnatomy::RealCranium(const Vec3 & x, double * interiorHU) const
{
  const double outer = m_Real->Cranium(x);
  if (outer > 4.0)
  {
    if (interiorHU)
    {
      *interiorHU = CorticalBoneHU;
    }
    return outer;
  }
  const double ax = std::abs(x.x());
  const Vec3   m(ax, x.y(), x.z());
  double       skull = SMax(outer, -this->RealEndocranium(x, outer), 1.0);
  if (x.z() < -5.0 && std::abs(x.y() - 22.0) < 20.0 && ax < 16.0)
  {
    skull = SMax(skull, -Ellipsoid(x - Vec3(0.0, 22.0, -40.0), Vec3(14.0, 17.0, 32.0)), 2.0);
  }
  if (ax > 45.0 && std::abs(x.y() - 12.0) < 6.0 && std::abs(x.z() + 12.0) < 6.0)
  {
    skull = SMax(skull, -Capsule(m, Vec3(53.0, 12.0, -12.0), Vec3(75.0, 12.0, -12.0), 3.5), 1.5);
  }
  // Nasal cavity and sinuses behind walls of at least kSinusWall; the piriform aperture opens in front.
  const double air = this->AirCarve(x);
  if (air < 2.0)
  {
    // Open in front only above the real aperture's floor (below it the schematic aperture would cut the maxilla).
    const bool aperture = x.y() < -80.0 && x.z() > m_Real->ApertureFloor;
    skull = SMax(skull, -(aperture ? air : std::max(air, outer + kSinusWall)), 1.0);
  }
  if (interiorHU)
  {
    // Enamel, dentine and pulp in the crowns below the alveolar crest (the roots are not in the real skull's surface
    // scan: bone there); elsewhere cortical near a surface, diploe and cancellous bone deeper.
    const double crown =
      SmoothStep(-53.5, -56.5, x.z()) * SmoothStep(-28.0, -32.0, x.y()) * (1.0 - SmoothStep(40.0, 44.0, ax));
    const double bone = Mix(CorticalBoneHU, CancellousBoneHU, SmoothStep(1.6, 2.6, -skull));
    *interiorHU = Mix(bone, ToothInteriorHU(-skull, 1.0), crown);
  }
  return skull;
}

double
HeadAnatomy::CraniumOuter(const Vec3 & x) const
{
  return m_Real ? m_Real->Cranium(x) : this->Cranium(x);
}

double
HeadAnatomy::Cranium(const Vec3 & x, double * interiorHU) const
{
  if (m_Real)
  {
    return this->RealCranium(x, interiorHU);
  }
  const auto   bb = this->GetCraniumBounds();
  const double lb = BoxLowerBound(x, Vec3(bb[0], bb[1], bb[2]), Vec3(bb[3], bb[4], bb[5]));
  if (lb > 6.0)
  {
    if (interiorHU)
    {
      *interiorHU = CorticalBoneHU;
    }
    return lb;
  }
  const double ax = std::abs(x.x());
  const Vec3   m(ax, x.y(), x.z()); // mirrored to the left half

  // Vault shell; diploe between the tables.
  const double body = this->VaultBody(x);
  double       vault = std::abs(body + 0.5 * kVaultThickness) - 0.5 * kVaultThickness;
  // Mastoid processes and the roots of the zygomatic arches join the vault.
  if (x.y() > -10.0 && x.z() < 10.0)
  {
    vault = SMin(vault, Ellipsoid(m - Vec3(50.0, 20.0, -16.0), Vec3(9.0, 10.0, 13.0)), 4.0);
    vault = SMin(vault, Capsule(m, Vec3(59.0, 2.0, -4.0), Vec3(52.0, 8.0, -2.0), 5.0), 3.0);
    // Tympanic part of the temporal bone around the external acoustic meatus.
    vault = SMin(vault, Ellipsoid(m - Vec3(55.0, 12.0, -12.0), Vec3(8.0, 7.0, 8.0)), 3.0);
  }
  double skull = vault;

  // Face skeleton.
  double face = 1e9;
  if (x.y() < -20.0 && x.z() < 45.0)
  {
    // Supraorbital ridges (brow): prominence varies with the subject map (sex dimorphism).
    double brow = Capsule(m, Vec3(0.0, -85.0, 36.0), Vec3(38.0, -75.0, 34.0), 6.0);
    // Upper facial block: frontal process, zygomatic frontal processes, interorbital region.
    double       upper = RoundBox(x - Vec3(0.0, -69.0, 8.0), Vec3(56.0, 17.0, 20.0), 6.0);
    const double zyg = Ellipsoid(m - Vec3(50.0, -66.0, -6.0), Vec3(13.0, 12.0, 13.0));
    upper = SMin(upper, zyg, 4.0);
    const double nasal = Capsule(m, Vec3(4.0, -86.0, 18.0), Vec3(4.0, -96.0, -4.0), 4.0);
    upper = SMin(upper, nasal, 3.0);
    // Maxilla: rounded block cut by the parabolic front of the dental arch.
    double       maxilla = RoundBox(x - Vec3(0.0, -61.0, -33.0), Vec3(33.0, 23.0, 24.0), 6.0);
    const double c = 0.045;
    const double par = (-84.0 + c * x.x() * x.x() - x.y()) / std::sqrt(1.0 + 4.0 * c * c * x.x() * x.x());
    maxilla = SMax(maxilla, par, 4.0);
    face = SMin(upper, maxilla, 5.0);
    // Orbits carved out.
    const double orbit = Ellipsoid(m - kOrbitCenter, kOrbitRadii);
    face = SMax(face, -orbit, 2.0);
    face = SMin(face, brow, 5.0);
  }
  // Zygomatic arches: bars (elliptical section 8 x 12 mm) bridging the zygoma and the temporal root, with
  // the temporal fossa open behind them.
  if (ax > 45.0 && x.y() > -70.0 && x.y() < 12.0 && x.z() > -20.0 && x.z() < 10.0)
  {
    // Bowed outward: the zygion (most lateral point) lies mid-arch.
    const Vec3 q(ax, x.y(), x.z() * (4.0 / 6.0));
    double     arch = Capsule(q, Vec3(57.0, -58.0, -6.0 * 4.0 / 6.0), Vec3(62.5, -30.0, -5.0 * 4.0 / 6.0), 4.0);
    arch = SMin(arch, Capsule(q, Vec3(62.5, -30.0, -5.0 * 4.0 / 6.0), Vec3(59.0, 2.0, -4.0 * 4.0 / 6.0), 4.0), 2.0);
    face = SMin(face, arch, 3.0);
  }
  const bool isFace = face < vault;
  skull = SMin(skull, face, 6.0);

  // Foramen magnum, external acoustic meatus, nasal cavity and sinuses.
  if (x.z() < -5.0 && std::abs(x.y() - 22.0) < 20.0 && ax < 16.0)
  {
    skull = SMax(skull, -Ellipsoid(x - Vec3(0.0, 22.0, -40.0), Vec3(14.0, 17.0, 32.0)), 2.0);
  }
  if (ax > 45.0 && std::abs(x.y() - 12.0) < 6.0 && std::abs(x.z() + 12.0) < 6.0)
  {
    skull = SMax(skull, -Capsule(m, Vec3(53.0, 12.0, -12.0), Vec3(75.0, 12.0, -12.0), 3.5), 1.5);
  }
  skull = SMax(skull, -this->AirCarve(x), 1.5);

  // Upper teeth (enamel), set in the alveolar ridge.
  double teeth = 1e9;
  if (ax < 36.0 && x.y() > -88.0 && x.y() < -36.0 && x.z() > -68.0 && x.z() < -48.0)
  {
    teeth = Teeth(m_UpperTeeth, x);
  }
  const double d = std::min(skull, teeth);
  if (interiorHU)
  {
    if (teeth < 0.0 && teeth <= skull + 1.0)
    {
      // Crown below the maxilla's alveolar border, root above.
      *interiorHU = ToothInteriorHU(-teeth, SmoothStep(kUpperCervical + 1.0, kUpperCervical - 1.0, x.z()));
    }
    else if (!isFace && body < -kVaultThickness + 0.2 && body > -kVaultThickness - 0.2)
    {
      *interiorHU = CorticalBoneHU;
    }
    else if (!isFace)
    {
      const double outer = -body, inner = body + kVaultThickness;
      const double dip = SmoothStep(kTableThickness - 0.4, kTableThickness + 0.4, outer) *
                         SmoothStep(kTableThickness - 0.4, kTableThickness + 0.4, inner);
      *interiorHU = Mix(CorticalBoneHU, CancellousBoneHU, dip);
    }
    else
    {
      *interiorHU = Mix(CorticalBoneHU, CancellousBoneHU + 100.0, SmoothStep(1.5, 3.5, -d));
    }
  }
  return d;
}

double
HeadAnatomy::MandibleSolid(const Vec3 & x, bool closed) const
{
  const double ax = std::abs(x.x());
  const Vec3   m(ax, x.y(), x.z());
  double       d = 1e9;
  // Body: rounded plate swept along the arch polyline, from the alveolar crest to the lower border.
  for (int i = 0; i + 1 < kBodyPoints; ++i)
  {
    double       t;
    const double dh = Segment2(ax, x.y(), kBodyX[i], kBodyY[i], kBodyX[i + 1], kBodyY[i + 1], &t);
    const double half = Mix(kBodyHalf[i], kBodyHalf[i + 1], t);
    const double low = Mix(kBodyLow[i], kBodyLow[i + 1], t);
    const double hz = 0.5 * (kAlveolarTop - low), zc = 0.5 * (kAlveolarTop + low);
    d = SMin(d, Round2(dh - half, std::abs(x.z() - zc) - hz, 3.0), 3.0);
  }
  // Mental protuberance (chin).
  d = SMin(d, Ellipsoid(x - Vec3(0.0, -83.0, -87.0), Vec3(14.0, 6.0, 8.0)), 4.0);
  // Ramus: a plate in the y-z plane, 9 mm thick.
  {
    double       t;
    const double dyz = Segment2(x.y(), x.z(), -10.0, -82.0, -6.0, -48.0, &t) - 14.0;
    d = SMin(d, Round2(dyz, std::abs(ax - 48.0) - 4.5, 2.0), 5.0);
  }
  if (!closed)
  {
    // Condylar neck and condyle, coronoid process (the sigmoid notch lies between them).
    d = SMin(d, Capsule(m, Vec3(49.0, -1.0, -40.0), Vec3(50.0, 0.0, -17.0), 4.5), 3.0);
    d = SMin(d, Ellipsoid(m - Vec3(50.0, 0.0, -17.0), Vec3(10.0, 4.8, 5.0)), 3.0);
    d = SMin(d, Capsule(m, Vec3(47.0, -18.0, -40.0), Vec3(46.0, -24.0, -22.0), 3.5), 3.0);
  }
  return d;
}

double
HeadAnatomy::Mandible(const Vec3 & x, double * interiorHU) const
{
  if (m_Real)
  {
    const double d = m_Real->Mandible(x);
    if (interiorHU)
    {
      // As for the upper crowns (RealCranium): enamel, dentine and pulp above the alveolar crest.
      const double crown = SmoothStep(-71.5, -68.5, x.z()) * SmoothStep(-28.0, -32.0, x.y()) *
                           (1.0 - SmoothStep(40.0, 44.0, std::abs(x.x())));
      const double bone = Mix(CorticalBoneHU, CancellousBoneHU + 100.0, SmoothStep(1.5, 3.5, -d));
      *interiorHU = Mix(bone, ToothInteriorHU(-d, 1.0), crown);
    }
    return d;
  }
  const auto   bb = this->GetMandibleBounds();
  const double lb = BoxLowerBound(x, Vec3(bb[0], bb[1], bb[2]), Vec3(bb[3], bb[4], bb[5]));
  if (lb > 6.0)
  {
    if (interiorHU)
    {
      *interiorHU = CorticalBoneHU;
    }
    return lb;
  }
  const double bone = this->MandibleSolid(x, false);
  double       teeth = 1e9;
  if (std::abs(x.x()) < 36.0 && x.y() > -86.0 && x.y() < -34.0 && x.z() > -82.0 && x.z() < -62.0)
  {
    teeth = Teeth(m_LowerTeeth, x);
  }
  const double d = std::min(bone, teeth);
  if (interiorHU)
  {
    // A tooth's crown above the alveolar crest, its root below.
    *interiorHU = (teeth < 0.0 && teeth <= bone + 1.0)
                    ? ToothInteriorHU(-teeth, SmoothStep(kAlveolarTop - 1.0, kAlveolarTop + 1.0, x.z()))
                    : Mix(CorticalBoneHU, CancellousBoneHU + 100.0, SmoothStep(1.5, 3.5, -d));
  }
  return d;
}

namespace
{
// Where the line through x along n (unit) enters the field's zero set (outside to inside) nearest to x within
// +-reach, as the signed distance along n; false when the line does not enter it. Sampled every `step`, then
// bisected.
template <typename Field>
bool
NearestEntryAlongLine(const Field & f, const HeadAnatomy::Vec3 & x, const HeadAnatomy::Vec3 & n, double reach,
                      double step, double & entry)
{
  bool   found = false;
  double previous = f(HeadAnatomy::Vec3(x - reach * n));
  for (double t = -reach + step; t <= reach; t += step)
  {
    const double d = f(HeadAnatomy::Vec3(x + t * n));
    if (previous > 0.0 && d <= 0.0)
    {
      double lo = t - step, hi = t;
      for (int it = 0; it < 30; ++it)
      {
        const double mid = 0.5 * (lo + hi);
        (f(HeadAnatomy::Vec3(x + mid * n)) > 0.0 ? lo : hi) = mid;
      }
      const double e = 0.5 * (lo + hi);
      if (!found || std::abs(e) < std::abs(entry))
      {
        entry = e;
        found = true;
      }
    }
    previous = d;
  }
  return found;
}
} // namespace

HeadAnatomy::Vec3
HeadAnatomy::ProjectOntoClosedBone(const Vec3 & x0, const Vec3 & inward) const
{
  // Where the line through x0 along `inward` enters the closed bone, the entry nearest to x0 within
  // kMaximumAnchorShift. A line rather than the distance's gradient: from a start in front of a concave part (the
  // orbits' rims, the chin) the gradient slides into the hollow.
  const Vec3 n = inward.normalized();
  double     entry = 0.0;
  if (NearestEntryAlongLine(
        [this](const Vec3 & p) { return this->ClosedBone(p); }, x0, n, kMaximumAnchorShift, 0.5, entry))
  {
    return x0 + entry * n;
  }
  // The line misses the bone (it passes in front of the chin or under the arch): Newton steps on the distance, a few
  // mm at a time; a point that does not land, or lands too far, stays where it was.
  Vec3 x = x0;
  for (int it = 0; it < 40; ++it)
  {
    const double d = this->ClosedBone(x);
    Vec3         g;
    for (int c = 0; c < 3; ++c)
    {
      Vec3 e = Vec3::Zero();
      e[c] = 0.25;
      g[c] = (this->ClosedBone(x + e) - this->ClosedBone(x - e)) / 0.5;
    }
    if (g.squaredNorm() < 0.04 || std::abs(d) < 1e-3)
    {
      break;
    }
    x -= Clamp(d, -2.0, 2.0) * g / g.squaredNorm();
  }
  const bool landed = std::abs(this->ClosedBone(x)) < 0.5 * kAnchorOnBone && (x - x0).norm() < kMaximumAnchorShift;
  return landed ? x : x0;
}

double
HeadAnatomy::BoneBehindClosedBone(const Vec3 & x, const Vec3 & inward) const
{
  // The bone's entry along the line nearest to x (the bone: cranium's outer surface or mandible), as a signed
  // distance along `inward` (negative: the bone stands out of the closed bone there); 0 when the line misses it.
  constexpr double kReach = 15.0;
  double           entry = 0.0;
  const auto       bone = [this](const Vec3 & p) { return std::min(this->CraniumOuter(p), this->Mandible(p)); };
  return NearestEntryAlongLine(bone, x, inward.normalized(), kReach, 0.25, entry) ? entry : 0.0;
}

double
HeadAnatomy::FaceDepthCorrection(const Vec3 & x) const
{
  double c = m_FaceCorrectionConstant;
  for (size_t k = 0; k < m_FaceCorrectionWeights.size(); ++k)
  {
    const double r2 = (x - m_FaceCorrectionCenters[k]).squaredNorm() * kFaceCorrectionInvTwoSigma2;
    c += r2 < 30.0 ? m_FaceCorrectionWeights[k] * std::exp(-r2) : 0.0;
  }
  return c;
}

double
HeadAnatomy::ClosedBone(const Vec3 & x) const
{
  // The bone envelope the skin is draped over: no orbits, aperture or fossae; eyes in the orbits.
  const double ax = std::abs(x.x());
  const Vec3   m(ax, x.y(), x.z());
  if (m_Real)
  {
    // The real skull closed by a ball (envelopeRadius in real_head.json, made by the data generator), the eyes, and
    // the masseter and buccal mass under the zygoma.
    double d = m_Real->Envelope(x);
    if (d < 30.0 && x.y() < -10.0)
    {
      if (!m_Real->HasFace) // the real face has its own eyes
      {
        d = SMin(d, Sphere(m - kEyeCenter - m_Real->EyeOffset, kEyeRadius + 0.5), 5.0);
      }
      d = SMin(d, Ellipsoid(m - kCheekMassCenter, kCheekMassRadii), 8.0);
    }
    return d;
  }
  double d = this->VaultBody(x);
  if (x.y() < -10.0 || x.z() < 0.0)
  {
    double face = RoundBox(x - Vec3(0.0, -69.0, 8.0), Vec3(56.0, 17.0, 20.0), 6.0);
    face = SMin(face, Capsule(m, Vec3(0.0, -85.0, 36.0), Vec3(38.0, -75.0, 34.0), 6.0), 6.0);
    face = SMin(face, Ellipsoid(m - Vec3(50.0, -66.0, -6.0), Vec3(13.0, 12.0, 13.0)), 6.0);
    const double c = 0.045;
    double       maxilla = RoundBox(x - Vec3(0.0, -61.0, -33.0), Vec3(33.0, 23.0, 24.0), 6.0);
    maxilla = SMax(maxilla, (-84.0 + c * x.x() * x.x() - x.y()) / std::sqrt(1.0 + 4.0 * c * c * x.x() * x.x()), 4.0);
    face = SMin(face, maxilla, 8.0);
    face = SMin(face, Capsule(m, Vec3(4.0, -86.0, 18.0), Vec3(4.0, -96.0, -4.0), 4.0), 4.0);
    const Vec3 q(ax, x.y(), x.z() * (4.0 / 6.0));
    face = SMin(face, Capsule(q, Vec3(57.0, -58.0, -4.0), Vec3(62.5, -30.0, -3.3), 4.0), 8.0);
    face = SMin(face, Capsule(q, Vec3(62.5, -30.0, -3.3), Vec3(59.0, 2.0, -2.7), 4.0), 8.0);
    face = SMin(face, Sphere(m - kEyeCenter, kEyeRadius + 0.5), 5.0);
    face = SMin(face, Ellipsoid(m - Vec3(50.0, 20.0, -16.0), Vec3(9.0, 10.0, 13.0)), 6.0);
    // Masseter and buccal fat: fill the hollow under the zygoma between maxilla and ramus, so that the
    // skin is an offset of a convex cheek rather than a deep cleft under the arch.
    face = SMin(face, Ellipsoid(m - kCheekMassCenter, kCheekMassRadii), 8.0);
    // The mandible only changes the union within the blend radius (8): skip it when its box is far.
    const auto mb = this->GetMandibleBounds();
    if (BoxLowerBound(x, Vec3(mb[0], mb[1], mb[2]), Vec3(mb[3], mb[4], mb[5])) < face + 20.0)
    {
      face = SMin(face, this->MandibleSolid(x, true), 8.0);
    }
    d = SMin(d, face, 10.0);
  }
  return d;
}

namespace
{
// One row per anchor of the tissue-depth field (schematic positions; a mirrored row is the left anchor, +x, and its
// mirror image the right one). Primary anchors are the Shepard blend the mean skin is made of (their mean depths:
// Modules/Phantom/README.md, "Tissue depths"); secondary anchors add local detail (nasolabial region, jowls, under the
// chin, mouth corners, upper lids) with a mean depth equal to the primary field there, so they do not change the
// mean skin. Covariate effects (README: De Greef et al. 2006, Stephan & Simpson 2008, Ramaut et al. 2019, ...):
//   depth = mean + Bmi (b + BmiCurvature b^2 / 20) + Age (a - 45) + AgeLate (max(0, a - 50)^2 - ...) / 30
//           + Male * sex / 2,    b = BMI - 25.5 kg/m2, a = age in years, sex = +1 male, -1 female.
struct AnchorRow
{
  const char * Name;
  double       x, y, z;
  double       Sigma; // radius of influence (mm)
  bool         Mirror;
  bool         Primary;
  double       Depth;        // mean depth (primary anchors), mm
  double       Bmi;          // mm per kg/m2 at the mean BMI
  double       BmiCurvature; // > 0: steeper at high BMI (e.g. the double chin)
  double       Age;          // mm per year
  double       AgeLate;      // mm per 30 year^2 above 50 years (ageing accelerates)
  double       Male;         // male minus female, mm
  char         Axis;         // the depth is measured along: 'y' front to back, 'x' lateral, 'z' from below
  // Over a bony landmark where the schematic's closed bone is bone (not teeth, muscle, the eyeball or the cheek's
  // mass): on the real head the depth is kept from the bone.
  bool OnBone;
};
const AnchorRow kAnchorRows[] = {
  // name, position, sigma, mirror, primary, depth, bmi, curvature, age, late, male, axis, on bone
  { "glabella", 0.0, -91.0, 36.0, 12.0, false, true, 5.5, 0.08, 0.0, 0.005, 0.0, 0.5, 'y', true },
  { "nasion", 0.0, -86.0, 22.0, 7.0, false, true, 3.0, 0.06, 0.0, 0.005, 0.0, 0.2, 'y', true },
  { "rhinion", 0.0, -96.0, -4.0, 6.0, false, true, 3.0, 0.03, 0.0, 0.008, 0.0, 0.3, 'y', true },
  { "mid_philtrum", 0.0, -85.0, -45.0, 8.0, false, true, 11.5, 0.12, 0.0, -0.03, -0.05, 1.6, 'y', false },
  { "labrale_superius", 0.0, -83.0, -58.0, 6.0, false, true, 12.5, 0.10, 0.0, -0.06, -0.10, 1.3, 'y', false },
  { "labrale_inferius", 0.0, -82.0, -73.0, 6.0, false, true, 13.5, 0.10, 0.0, -0.04, -0.06, 1.0, 'y', false },
  { "mentolabial_sulcus", 0.0, -86.0, -81.0, 5.0, false, true, 10.5, 0.15, 0.0, 0.0, 0.0, 0.6, 'y', false },
  { "pogonion", 0.0, -89.0, -87.0, 7.0, false, true, 11.5, 0.25, 0.0, 0.0, 0.0, 0.8, 'y', true },
  { "menton", 0.0, -80.0, -96.0, 8.0, false, true, 7.5, 0.30, 0.5, 0.01, 0.15, 0.5, 'z', true },
  { "supraorbital", 33.0, -88.0, 30.0, 9.0, true, true, 6.0, 0.08, 0.0, 0.0, 0.0, 0.3, 'y', true },
  { "infraorbital", 33.0, -86.0, -12.0, 7.0, true, true, 7.0, 0.15, 0.0, -0.01, 0.0, -0.2, 'y', false },
  { "malar", 50.0, -78.0, -14.0, 11.0, true, true, 9.5, 0.35, 0.0, -0.01, -0.10, -1.0, 'y', false },
  { "zygomatic_arch", 67.0, -30.0, -4.0, 11.0, true, true, 7.0, 0.20, 0.0, 0.01, 0.0, -0.2, 'x', true },
  { "buccal", 44.0, -62.0, -58.0, 16.0, true, true, 17.0, 0.45, 0.2, 0.0, 0.10, -1.0, 'x', false },
  { "mid_ramus", 54.0, -10.0, -55.0, 16.0, true, true, 15.0, 0.40, 0.0, -0.02, 0.0, 1.0, 'x', false },
  { "gonion", 50.0, -8.0, -90.0, 13.0, true, true, 12.0, 0.35, 0.2, 0.0, 0.10, 0.3, 'x', true },
  { "nasolabial", 22.0, -68.0, -40.0, 7.0, true, false, 0.0, 0.30, 0.0, -0.03, -0.15, 0.3, 'y', false },
  { "cheilion", 24.0, -72.0, -66.0, 6.0, true, false, 0.0, 0.25, 0.0, -0.02, -0.05, 0.6, 'y', false },
  { "jowl", 40.0, -60.0, -88.0, 8.0, true, false, 0.0, 0.45, 0.3, 0.01, 0.35, 0.3, 'y', false },
  { "submental", 0.0, -60.0, -100.0, 10.0, false, false, 0.0, 0.50, 0.6, 0.01, 0.30, 0.5, 'z', false },
  { "upper_eyelid", 33.0, -84.0, 16.0, 5.0, true, false, 0.0, 0.05, 0.0, 0.0, 0.05, 0.0, 'y', false },
};
// The scalp far from every anchor (constant weight 0.02); listed at the vertex.
const AnchorRow kBackgroundRow = {
  "background", 0.0, 5.0, 102.0, 0.0, false, true, 5.5, 0.04, 0.0, 0.0, 0.0, 0.2, 'z'
};
const double kBackgroundWeight = 0.02;

// The local depth modes: which anchors (by row name; both sides of a mirrored row) each one thickens, per mm.
struct ModeLoading
{
  double HeadAnatomy::SoftTissueParameters::*Member;
  const char *                               Anchor;
  double                                     Loading;
};
using P = HeadAnatomy::SoftTissueParameters;
const ModeLoading kModeLoadings[] = {
  { &P::UpperLip, "labrale_superius", 1.0 },
  { &P::LowerLip, "labrale_inferius", 1.0 },
  { &P::LipProtrusion, "mid_philtrum", 1.0 },
  { &P::LipProtrusion, "labrale_superius", 0.5 },
  { &P::LipProtrusion, "labrale_inferius", 0.5 },
  { &P::MouthCorners, "cheilion", 1.0 },
  { &P::NasolabialFold, "nasolabial", -1.0 },
  { &P::Brow, "glabella", 1.0 },
  { &P::Brow, "supraorbital", 0.8 },
  { &P::UpperEyelid, "upper_eyelid", 1.0 },
  { &P::CheekFullness, "malar", 1.0 },
  { &P::CheekFullness, "infraorbital", 0.5 },
  { &P::Buccal, "buccal", 1.0 },
  { &P::ChinPad, "pogonion", 1.0 },
  { &P::ChinPad, "mentolabial_sulcus", 0.4 },
  { &P::Jowl, "jowl", 1.0 },
  { &P::Jowl, "gonion", 0.3 },
  { &P::Submental, "submental", 1.0 },
  { &P::Submental, "menton", 0.6 },
  { &P::NasalRoot, "nasion", 1.0 },
};
const Vec3   kSubnasale(0.0, -97.0, -40.0);  // the nose rides on the upper lip's tissue here
const Vec3   kRhinion(3.0, -99.9, -4.0);     // the nose warp moves with the real head's rhinion
const Vec3   kSagCenter(45.0, -45.0, -75.0); // the sag moves with the nearest landmark (a gonion)
const double kMinimumDepth = 0.5;
const double kMidlineBlend = 5.0; // mm each side of the midline over which left and right anchors or offsets blend
} // namespace

struct HeadAnatomy::DepthField
{
  struct Anchor
  {
    Vec3   Mirrored; // (|x|, y, z) of the position
    double InvTwoSigma2{ 0.0 };
    double Depth{ 0.0 }, Bmi{ 0.0 }, BmiCurvature{ 0.0 }, Age{ 0.0 }, AgeLate{ 0.0 }, Male{ 0.0 };
    Vec3   Position;
  };
  struct Slot // a primary anchor, or a left/right pair blended across the midline
  {
    int Left{ -1 }, Right{ -1 };
  };
  std::vector<Anchor>                                      Anchors;
  std::vector<Vec3>                                        Positions;
  std::vector<std::string>                                 Names;
  std::vector<Slot>                                        Slots;
  int                                                      Background{ -1 };
  std::vector<int>                                         Secondary;
  Eigen::MatrixXd                                          PrimaryAt;   // primary field at the secondary anchors
  Eigen::MatrixXd                                          BumpInverse; // inverse of the bumps at the secondary anchors
  std::vector<double>                                      MeanDepths;
  std::vector<double>                                      SubnasaleWeights;
  std::vector<std::vector<std::pair<int, double>>>         ModeAnchors;
  std::vector<double HeadAnatomy::SoftTissueParameters::*> ModeMembers;
  Vec3                                                     NoseOffset{ Vec3::Zero() };
  Vec3 SagOffsetLeft{ Vec3::Zero() }, SagOffsetRight{ Vec3::Zero() };

  double
  Primary(const Vec3 & x, const double * d) const
  {
    const Vec3 m(std::abs(x.x()), x.y(), x.z());
    double     wsum = kBackgroundWeight, tsum = kBackgroundWeight * d[Background];
    auto       weight = [&](int k) {
      const double r2 =
        (m - Anchors[static_cast<size_t>(k)].Mirrored).squaredNorm() * Anchors[static_cast<size_t>(k)].InvTwoSigma2;
      return r2 > 12.0 ? 0.0 : std::exp(-r2);
    };
    for (const auto & s : Slots)
    {
      if (s.Right < 0)
      {
        const double w = weight(s.Left);
        if (w > 0.0)
        {
          wsum += w;
          tsum += w * d[s.Left];
        }
        continue;
      }
      // Each side's anchor on its side, blended over |x| < 5 mm (equal to the mirrored anchor for a symmetric head).
      const double h = SmoothStep(-kMidlineBlend, kMidlineBlend, x.x());
      const double wl = h > 0.0 ? weight(s.Left) : 0.0;
      const double wr = h < 1.0 ? weight(s.Right) : 0.0;
      if (wl > 0.0 || wr > 0.0)
      {
        wsum += h * wl + (1.0 - h) * wr;
        tsum += h * wl * d[s.Left] + (1.0 - h) * wr * d[s.Right];
      }
    }
    return tsum / wsum;
  }
};

HeadAnatomy::Vec3
HeadAnatomy::NearestLandmarkOffset(const Vec3 & schematicPosition, bool midline) const
{
  if (!m_Real)
  {
    return Vec3::Zero();
  }
  double      best = 1e300;
  std::string name;
  for (const auto & l : m_Real->SchematicLandmarks)
  {
    const double d = (l.second - schematicPosition).squaredNorm();
    if (d < best && m_Real->Landmarks.count(l.first))
    {
      best = d;
      name = l.first;
    }
  }
  Vec3 o = name.empty() ? Vec3::Zero() : this->LandmarkOffset(name);
  if (midline)
  {
    o.x() = 0.0;
  }
  return o;
}

void
HeadAnatomy::BuildDepthField()
{
  auto f = std::make_unique<DepthField>();
  auto add = [&](const AnchorRow & r, double side) {
    DepthField::Anchor a;
    const Vec3         schematic(side * r.x, r.y, r.z);
    double             depth = r.Depth;
    a.Position = schematic + this->NearestLandmarkOffset(schematic, !r.Mirror);
    if (m_Real && r.Primary)
    {
      // The published depths are measured from the bone: on the real head the anchor goes onto the closed bone the
      // skin is offset from (the landmark offsets alone leave it up to ~12 mm off the real bone, e.g. at the chin).
      // Along the axis its published depth is measured in on a CT (the schematic bone's normals follow the schematic
      // head's own concavities: the orbit's floor turns the infraorbital's upward, the mouth the lower lip's down).
      const Vec3 line =
        r.Axis == 'x' ? Vec3(-side, 0.0, 0.0) : (r.Axis == 'z' ? Vec3(0.0, 0.0, 1.0) : Vec3(0.0, 1.0, 0.0));
      a.Position = this->ProjectOntoClosedBone(a.Position, line);
      // The table's depths are from the schematic head's closed bone, whose distance from the schematic bone along
      // the line is not the real one's (the schematic fills the nasion, the real envelope lies inside the convex
      // glabella and chin): keep the depth from the bone, which is what the published tables give.
      const HeadAnatomy & reference = Instance(HeadAnatomyKind::Schematic);
      const Vec3          onReference = reference.ProjectOntoClosedBone(schematic, line);
      if (r.OnBone && std::abs(reference.ClosedBone(onReference)) < 0.5 * kAnchorOnBone &&
          std::abs(this->ClosedBone(a.Position)) < 0.5 * kAnchorOnBone)
      {
        depth += reference.BoneBehindClosedBone(onReference, line) - this->BoneBehindClosedBone(a.Position, line);
      }
    }
    a.Mirrored = Vec3(std::abs(a.Position.x()), a.Position.y(), a.Position.z());
    a.InvTwoSigma2 = r.Sigma > 0.0 ? 1.0 / (2.0 * r.Sigma * r.Sigma) : 0.0;
    a.Depth = depth;
    a.Bmi = r.Bmi;
    a.BmiCurvature = r.BmiCurvature;
    a.Age = r.Age;
    a.AgeLate = r.AgeLate;
    a.Male = r.Male;
    f->Anchors.push_back(a);
    f->Positions.push_back(a.Position);
    f->Names.push_back(std::string(r.Name) + (r.Mirror ? (side > 0.0 ? "_L" : "_R") : ""));
    return static_cast<int>(f->Anchors.size()) - 1;
  };
  for (const auto & r : kAnchorRows)
  {
    DepthField::Slot slot;
    slot.Left = add(r, 1.0);
    if (r.Mirror)
    {
      slot.Right = add(r, -1.0);
    }
    if (r.Primary)
    {
      f->Slots.push_back(slot);
    }
    else
    {
      f->Secondary.push_back(slot.Left);
      if (slot.Right >= 0)
      {
        f->Secondary.push_back(slot.Right);
      }
    }
  }
  f->Background = add(kBackgroundRow, 1.0);
  f->Anchors.back().Position = f->Positions.back() = Vec3(kBackgroundRow.x, kBackgroundRow.y, kBackgroundRow.z);

  // Secondary anchors: a Gaussian bump each, with amplitudes r solving G r = d_s - Primary(anchor), so that the field
  // takes the given depth at every secondary anchor. Primary() is linear in the depths: tabulate it on unit vectors.
  const auto          n = static_cast<Eigen::Index>(f->Anchors.size());
  const auto          ns = static_cast<Eigen::Index>(f->Secondary.size());
  Eigen::MatrixXd     W = Eigen::MatrixXd::Zero(ns, n), G(ns, ns);
  std::vector<double> unit(static_cast<size_t>(n), 0.0);
  for (Eigen::Index j = 0; j < ns; ++j)
  {
    const Vec3 & aj = f->Anchors[static_cast<size_t>(f->Secondary[static_cast<size_t>(j)])].Position;
    for (Eigen::Index k = 0; k < n; ++k)
    {
      unit[static_cast<size_t>(k)] = 1.0;
      W(j, k) = f->Primary(aj, unit.data());
      unit[static_cast<size_t>(k)] = 0.0;
    }
    for (Eigen::Index l = 0; l < ns; ++l)
    {
      const auto & al = f->Anchors[static_cast<size_t>(f->Secondary[static_cast<size_t>(l)])];
      G(j, l) = std::exp(-(aj - al.Position).squaredNorm() * al.InvTwoSigma2);
    }
  }
  f->PrimaryAt = W;
  f->BumpInverse = G.inverse();
  // Mean depth of a secondary anchor: the primary field there (the mean skin is the primary blend), computed as
  // InterpolateDepths computes it, so that the corrections of the mean vanish exactly.
  for (Eigen::Index j = 0; j < ns; ++j)
  {
    double v = 0.0;
    for (Eigen::Index k = 0; k < n; ++k)
    {
      v += W(j, k) * f->Anchors[static_cast<size_t>(k)].Depth;
    }
    f->Anchors[static_cast<size_t>(f->Secondary[static_cast<size_t>(j)])].Depth = v;
  }
  // Local modes.
  for (const auto & m : kModeLoadings)
  {
    auto it = std::find(f->ModeMembers.begin(), f->ModeMembers.end(), m.Member);
    if (it == f->ModeMembers.end())
    {
      f->ModeMembers.push_back(m.Member);
      f->ModeAnchors.emplace_back();
      it = f->ModeMembers.end() - 1;
    }
    auto &            list = f->ModeAnchors[static_cast<size_t>(it - f->ModeMembers.begin())];
    const std::string base = m.Anchor;
    for (size_t k = 0; k < f->Names.size(); ++k)
    {
      if (f->Names[k] == base || f->Names[k] == base + "_L" || f->Names[k] == base + "_R")
      {
        list.emplace_back(static_cast<int>(k), m.Loading);
      }
    }
    if (list.empty())
    {
      cfThrowMacro("tissue-depth mode loads an unknown anchor '" << base << "'");
    }
  }
  f->NoseOffset = this->NearestLandmarkOffset(kRhinion, true);
  f->SagOffsetLeft = this->NearestLandmarkOffset(kSagCenter);
  f->SagOffsetRight = this->NearestLandmarkOffset(Vec3(-kSagCenter.x(), kSagCenter.y(), kSagCenter.z()));
  f->SagOffsetRight.x() = -f->SagOffsetRight.x(); // in the mirrored frame
  for (const auto & a : f->Anchors)
  {
    f->MeanDepths.push_back(a.Depth);
  }
  m_Depth = std::move(f);
  // The cardinal weights at the subnasale (the field is linear in the depths).
  m_Depth->SubnasaleWeights.assign(static_cast<size_t>(n), 0.0);
  for (Eigen::Index k = 0; k < n; ++k)
  {
    unit[static_cast<size_t>(k)] = 1.0;
    m_Depth->SubnasaleWeights[static_cast<size_t>(k)] =
      this->InterpolateDepths(kSubnasale + m_Depth->NoseOffset, unit.data());
    unit[static_cast<size_t>(k)] = 0.0;
  }
}

void
HeadAnatomy::BuildFaceDepthCorrection()
{
  if (!m_Real || !m_Real->HasFace)
  {
    return;
  }
  // headsq's own tissue depth at each anchor the face covers (the anchors lie on the bone: its envelope minus its
  // skin there) minus the mean published depth. Only the anchors on the bone's envelope: the published depths are
  // measured from bone landmarks; the secondary anchors of the local modes lie off it, in the eyelids and folds.
  const auto &        anchors = this->GetDepthAnchorPositions();
  const auto          mean = this->AnchorDepths(SoftTissueParameters());
  std::vector<double> corrections;
  for (size_t k = 0; k + 1 < anchors.size(); ++k)
  {
    const bool secondary =
      std::find(m_Depth->Secondary.begin(), m_Depth->Secondary.end(), static_cast<int>(k)) != m_Depth->Secondary.end();
    if (!secondary && m_Real->FaceCovers(anchors[k]) && std::abs(this->ClosedBone(anchors[k])) < kAnchorOnBone)
    {
      m_FaceCorrectionCenters.push_back(anchors[k]);
      corrections.push_back(this->ClosedBone(anchors[k]) - m_Real->Face(anchors[k]) - mean[k]);
    }
  }
  // A Gaussian radial basis with a constant term through the corrections: smooth across the face and exact at the
  // anchors. The depth field's own Shepard blend (small radii, falling to the background between anchors) left
  // rings of correction around the orbits.
  const auto      n = static_cast<Eigen::Index>(corrections.size());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n + 1, n + 1);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n + 1);
  for (Eigen::Index i = 0; i < n; ++i)
  {
    for (Eigen::Index j = 0; j < n; ++j)
    {
      A(i, j) = std::exp(-(m_FaceCorrectionCenters[i] - m_FaceCorrectionCenters[j]).squaredNorm() *
                         kFaceCorrectionInvTwoSigma2);
    }
    A(i, i) += kFaceCorrectionSmoothing;
    A(i, n) = A(n, i) = 1.0;
    b(i) = corrections[static_cast<size_t>(i)];
  }
  if (n > 0)
  {
    const Eigen::VectorXd a = A.colPivHouseholderQr().solve(b);
    m_FaceCorrectionWeights.assign(a.data(), a.data() + n);
    m_FaceCorrectionConstant = a(n);
  }
}

const std::vector<HeadAnatomy::Vec3> &
HeadAnatomy::GetDepthAnchorPositions() const
{
  return m_Depth->Positions;
}

const std::vector<std::string> &
HeadAnatomy::GetDepthAnchorNames() const
{
  return m_Depth->Names;
}

void
HeadAnatomy::AnchorDepths(const SoftTissueParameters & p, double * depths) const
{
  const double b = p.BodyMassIndex - SoftTissueParameters::MeanBodyMassIndex;
  const double late = std::max(0.0, p.Age - 50.0);
  const double lateMean = std::max(0.0, SoftTissueParameters::MeanAge - 50.0);
  const double a = p.Age - SoftTissueParameters::MeanAge;
  const double l = (late * late - lateMean * lateMean) / 30.0;
  const auto & anchors = m_Depth->Anchors;
  for (size_t k = 0; k < anchors.size(); ++k)
  {
    const auto & r = anchors[k];
    depths[k] =
      r.Depth + r.Bmi * (b + r.BmiCurvature * b * b / 20.0) + r.Age * a + r.AgeLate * l + 0.5 * r.Male * p.Male;
  }
  for (size_t m = 0; m < m_Depth->ModeMembers.size(); ++m)
  {
    const double v = p.*(m_Depth->ModeMembers[m]);
    if (v != 0.0)
    {
      for (const auto & kv : m_Depth->ModeAnchors[m])
      {
        depths[kv.first] += kv.second * v;
      }
    }
  }
  for (size_t k = 0; k < anchors.size(); ++k)
  {
    depths[k] = std::max(depths[k], kMinimumDepth);
  }
}

std::vector<double>
HeadAnatomy::AnchorDepths(const SoftTissueParameters & p) const
{
  std::vector<double> d(m_Depth->Anchors.size());
  this->AnchorDepths(p, d.data());
  return d;
}

double
HeadAnatomy::InterpolateDepths(const Vec3 & x, const double * depths) const
{
  const auto &           f = *m_Depth;
  double                 t = f.Primary(x, depths);
  const auto             ns = static_cast<Eigen::Index>(f.Secondary.size());
  constexpr Eigen::Index kMax = 32;
  double                 bump[kMax];
  bool                   near = false;
  for (Eigen::Index j = 0; j < ns && j < kMax; ++j)
  {
    const auto & a = f.Anchors[static_cast<size_t>(f.Secondary[static_cast<size_t>(j)])];
    const double r2 = (x - a.Position).squaredNorm() * a.InvTwoSigma2;
    bump[j] = r2 > 12.0 ? 0.0 : std::exp(-r2);
    near = near || bump[j] > 0.0;
  }
  if (!near || ns > kMax)
  {
    return t;
  }
  // Residuals at the secondary anchors (zero for the mean depths), then the bump amplitudes that absorb them.
  double     e[kMax];
  const auto n = f.PrimaryAt.cols();
  bool       any = false;
  for (Eigen::Index j = 0; j < ns; ++j)
  {
    double v = 0.0;
    for (Eigen::Index k = 0; k < n; ++k)
    {
      v += f.PrimaryAt(j, k) * depths[k];
    }
    e[j] = depths[f.Secondary[static_cast<size_t>(j)]] - v;
    any = any || e[j] != 0.0;
  }
  if (!any)
  {
    return t;
  }
  for (Eigen::Index j = 0; j < ns; ++j)
  {
    if (bump[j] > 0.0)
    {
      double r = 0.0;
      for (Eigen::Index l = 0; l < ns; ++l)
      {
        r += f.BumpInverse(j, l) * e[l];
      }
      t += r * bump[j];
    }
  }
  return t;
}

double
HeadAnatomy::InterpolateDepths(const Vec3 & x, const std::vector<double> & anchorDepths) const
{
  if (anchorDepths.size() != m_Depth->Anchors.size())
  {
    cfThrowMacro("anchor depths: " << anchorDepths.size() << " values given, " << m_Depth->Anchors.size()
                                   << " expected");
  }
  return this->InterpolateDepths(x, anchorDepths.data());
}

double
HeadAnatomy::TissueThickness(const Vec3 & x, const SoftTissueParameters & p) const
{
  constexpr size_t kMax = 64;
  double           d[kMax];
  if (m_Depth->Anchors.size() > kMax)
  {
    return this->InterpolateDepths(x, this->AnchorDepths(p));
  }
  this->AnchorDepths(p, d);
  return this->InterpolateDepths(x, d);
}

HeadAnatomy::Vec3
HeadAnatomy::FaceDisplacement(const Vec3 & x, const SoftTissueParameters & p) const
{
  const auto & f = *m_Depth;
  Vec3         D = Vec3::Zero();
  const Vec3   n = x - f.NoseOffset;
  if (n.y() <= -84.0 && n.z() <= 22.0 && n.z() >= -70.0 && std::abs(n.x()) <= 32.0)
  {
    // The lower nose rides forward on the change of the upper lip's tissue thickness at the subnasale.
    constexpr size_t kMax = 64;
    double           d[kMax];
    double           lip = 0.0;
    if (f.Anchors.size() <= kMax)
    {
      this->AnchorDepths(p, d);
      for (size_t k = 0; k < f.Anchors.size(); ++k)
      {
        lip += f.SubnasaleWeights[k] * (d[k] - f.MeanDepths[k]);
      }
    }
    // Saturated at +-3 mm (the BMI, sex and lip modes together reach 6 mm), which keeps |grad D| < 0.85.
    D += NoseDisplacement(n, p, 3.0 * std::tanh(lip / 3.0));
  }
  const double sag = SagAmount(p.Age);
  if (sag != 0.0)
  {
    // Each side's offset on its side, blended across the midline (the real gonions are not mirror images: a switch at
    // x = 0 made the sag under the chin jump there).
    const double h = SmoothStep(-kMidlineBlend, kMidlineBlend, x.x());
    const Vec3   o =
      h * f.SagOffsetLeft + (1.0 - h) * Vec3(-f.SagOffsetRight.x(), f.SagOffsetRight.y(), f.SagOffsetRight.z());
    const double w = SagWeight(x - o);
    D.z() -= sag * w;
  }
  return D;
}

HeadAnatomy::Vec3
HeadAnatomy::FaceWarp(const Vec3 & x, const SoftTissueParameters & p) const
{
  // Inverse of y -> y - D(y) by fixed-point iteration (a contraction: |grad D| < 0.85).
  Vec3 y = x;
  for (int it = 0; it < 200; ++it)
  {
    const Vec3 next = x + this->FaceDisplacement(y, p);
    const bool done = (next - y).squaredNorm() < 1e-14;
    y = next;
    if (done)
    {
      break;
    }
  }
  return y;
}

double
HeadAnatomy::Skin(const Vec3 & x, const SoftTissueParameters & p, bool withNose) const
{
  const auto   bb = this->GetSkinBounds();
  const double lb = BoxLowerBound(x, Vec3(bb[0], bb[1], bb[2] - 400.0), Vec3(bb[3], bb[4], bb[5]));
  if (lb > 8.0)
  {
    return lb;
  }
  const double ax = std::abs(x.x());
  const Vec3   m(ax, x.y(), x.z());
  double       d = 1e9;
  const bool   realFace = m_Real && m_Real->HasFace;
  if (x.z() > -150.0)
  {
    double       closed = this->ClosedBone(x);
    const double w = realFace ? m_Real->FaceWeight(x) : 0.0;
    if (w > 0.0 && closed < 40.0 && closed > -30.0)
    {
      // The real face: headsq's skin (at the point the face modes carry here) with headsq's own depth added back, so
      // that subtracting the depth below leaves the published depth at the anchors and headsq's shape between them.
      const Vec3 q = x - this->FaceDisplacement(x, p);
      closed = (1.0 - w) * closed + w * (m_Real->Face(q) + this->InterpolateDepths(q, m_Depth->MeanDepths.data()) +
                                         this->FaceDepthCorrection(q));
    }
    // The thickness is at most ~30 mm: far from the envelope only the sign matters.
    if (closed > 40.0)
    {
      d = closed - 30.0;
    }
    else if (closed < -30.0)
    {
      d = closed - 3.0;
    }
    else
    {
      d = closed - this->TissueThickness(x, p);
    }
  }
  // Soft tissue under the skull base (pharynx, tongue, floor of the mouth, parotids) and the neck; the real face has
  // its own.
  if (x.z() < 0.0)
  {
    const double w = realFace ? m_Real->FaceWeight(x) : 0.0;
    double       under = SMin(d, Ellipsoid(x - Vec3(0.0, -8.0, -62.0), Vec3(50.0, 58.0, 42.0)), 15.0);
    under = SMin(under, Ellipsoid(x - Vec3(0.0, 12.0, -200.0), Vec3(50.0, 56.0, 150.0)), 20.0);
    d = w > 0.0 ? (1.0 - w) * under + w * d : under;
  }

  if (realFace)
  {
    if (!withNose)
    {
      // Without the nose (for the nose region's label): the skin lowered over a blob between the soft nasion's height
      // and the alae.
      const auto & l = m_Real->FaceLandmarks;
      const Vec3   tip = l.at("pronasale");
      const Vec3   root = m_Real->Landmarks.at("nasion") + Vec3(0.0, -6.0, -8.0);
      const double blob =
        std::min(Capsule(x, root, tip, 6.0),
                 Capsule(Vec3(ax, x.y(), x.z()), tip, 0.5 * (l.at("alare_L") + MirrorX(l.at("alare_R"))), 6.0));
      d += 3.0 * (1.0 - SmoothStep(0.0, 8.0, blob));
    }
    return d;
  }
  if (withNose && x.y() < -70.0 && x.z() < 25.0 && x.z() > -80.0 && ax < 40.0)
  {
    // Cartilaginous nose: dorsum, tip, alae, columella; the mean nose at the warped point (FaceWarp).
    const Vec3 n = x - this->FaceDisplacement(x, p);
    const Vec3 nm(std::abs(n.x()), n.y(), n.z());
    const Vec3 tip(0.0, -111.0, -24.0);
    double     nose = Capsule(n, Vec3(0.0, -93.0, 12.0), tip + Vec3(0.0, 3.0, 5.0), 5.5);
    nose = SMin(nose, Ellipsoid(n - tip, Vec3(9.0, 9.0, 8.0)), 6.0);
    nose = SMin(nose, Ellipsoid(nm - Vec3(13.0, -101.0, -32.0), Vec3(7.0, 8.0, 6.5)), 5.0);
    nose = SMin(nose, Capsule(n, tip, Vec3(0.0, -100.0, -37.0), 4.0), 4.0);
    d = SMin(d, nose, 5.0);
    // Nostrils, mouth line between the lips, closed eyelid fissures.
    d = SMax(d, -Ellipsoid(nm - Vec3(5.0, -106.0, -35.5), Vec3(2.6, 4.5, 2.2)), 1.0);
    d = SMax(d, -Ellipsoid(x - Vec3(0.0, -98.0, -65.5), Vec3(24.0, 10.0, 1.1)), 1.0);
    d = SMax(d, -Ellipsoid(m - Vec3(33.0, -90.0, 6.0), Vec3(12.0, 3.5, 0.8)), 0.8);
  }
  return d;
}

// Subcutaneous fat at m (mirrored to the left half), mm: 2 over the scalp and the forehead, up to 7 over the cheeks and
// 6 under the jaw and on the neck, none over the nose and the nasion, in the eyelids and (almost) in the lips.
// `general` receives the thickness before those reductions: at least the thickness, it changes by at most 0.8 per mm
// (the cheek's bump 0.26, the jaw's step 0.5), which SkinLayerDepth's bound uses.
double
HeadAnatomy::FatThickness(const Vec3 & m, double * general) const
{
  const double jaw = kGonion.z() + m_SoftFrame.Gonion.z();
  double       t = 2.0 + 5.0 * Bump(m - (kCheekFatCenter + m_SoftFrame.Zygoma), kCheekFatRadius) +
             4.0 * SmoothStep(jaw - 2.0, jaw - 14.0, m.z());
  t = std::min(t, kMaximumFat);
  if (general)
  {
    *general = t;
    return t;
  }
  // From below the nose up to above the nasion, in front of the face.
  const auto & f = m_SoftFrame;
  const double nose = (1.0 - SmoothStep(10.0, 18.0, m.x())) *
                      SmoothStep(f.Subnasale.y() + 15.0, f.Subnasale.y() + 9.0, m.y()) *
                      SmoothStep(f.Subnasale.z() - 9.0, f.Subnasale.z() - 1.0, m.z()) *
                      (1.0 - SmoothStep(f.NasionZ + 1.0, f.NasionZ + 9.0, m.z()));
  const double eyelid = 1.0 - SmoothStep(14.0, 20.0, (m - f.Eye).norm());
  // The lips: the orbicularis oris right under the skin.
  const double lips = (1.0 - SmoothStep(20.0, 28.0, m.x())) * SmoothStep(-76.0, -82.0, m.y()) *
                      SmoothStep(-84.0, -78.0, m.z()) * (1.0 - SmoothStep(-52.0, -46.0, m.z()));
  return t * (1.0 - std::max({ nose, eyelid, 0.8 * lips }));
}

double
HeadAnatomy::SkinLayerDepth(const Vec3 & x, double width) const
{
  // The fat and the muscle under it (thickness + 1 mm), the cartilage of the nose (2.5 mm) and, near the ear (within
  // 14 mm of the middle of its cartilage, fading over 8 mm: slope 0.84), of the ear (4.5 mm); the muscles and the
  // buccal fat pad (1 mm) all saturate by then.
  const Vec3 m(std::abs(x.x()), x.y(), x.z());
  double     general = 0.0;
  this->FatThickness(m, &general);
  const double ear = 1.0 - SmoothStep(14.0, 22.0, (m - 0.5 * (kEarCartilageStart + kEarCartilageEnd)).norm());
  return std::max(kDermis, width) + std::max(general + 1.0, 4.5 * ear);
}

double
HeadAnatomy::SoftTissue(const Vec3 & x, double width, double skinDepth) const
{
  double                  v = SoftTissueHU;
  const double            ax = std::abs(x.x());
  const Vec3              m(ax, x.y(), x.z()); // mirrored to the left half
  const SoftTissueFrame & f = m_SoftFrame;
  // The layers that follow the skin start below its ramp (s0), so that the skin iso-surface keeps the dermis' slope;
  // beyond SkinLayerDepth(x, width) every depth weight below is saturated.
  const double s = skinDepth;
  const double s0 = std::max(kDermis, width);

  // Subcutaneous fat (FatThickness). `belowFat` is 1 under the fat layer.
  double fat = 0.0, belowFat = 1.0;
  if (s < s0 + kMaximumFat + 1.0)
  {
    const double t = this->FatThickness(m, nullptr);
    fat = SmoothStep(s0, s0 + 0.8, s) * (1.0 - SmoothStep(s0 + t - 0.4, s0 + t + 0.6, s));
    belowFat = SmoothStep(s0 + t, s0 + t + 1.0, s);
  }
  const double underSkin = SmoothStep(s0, s0 + 1.0, s);

  // Muscles. Masseter: lateral to the ramus, from the zygomatic arch to the angle.
  if (ax > 40.0 && x.y() > -60.0 && x.y() < 20.0 && x.z() > -105.0 && x.z() < 0.0)
  {
    const Vec3   a = kMasseterTop + f.Zygoma, b = kMasseterBottom + f.Gonion;
    const Vec3   flat(kMasseterFlat, 1.0, 1.0);
    const double d = Capsule(m.cwiseProduct(flat), a.cwiseProduct(flat), b.cwiseProduct(flat), kMasseterRadius);
    v = Mix(v, MuscleHU, Occupancy(d, 1.5) * underSkin);
  }
  // Temporalis: fills the temporal fossa under the fat, from behind the orbit to above the ear, up to the temporal
  // line and down behind the arch (the bone and the brain replace it where they are).
  if (ax > 34.0 && x.y() > -75.0 && x.y() < 45.0 && x.z() > -40.0 && x.z() < 75.0)
  {
    const Vec3   t = m - f.Temporal;
    const double back = Mix(4.0, 30.0, SmoothStep(0.0, 16.0, t.z()));
    const double w = SmoothStep(-62.0, -52.0, t.y()) * (1.0 - SmoothStep(back - 10.0, back, t.y())) *
                     SmoothStep(-33.0, -23.0, t.z()) * (1.0 - SmoothStep(49.0, 61.0, t.z())) *
                     SmoothStep(38.0, 44.0, t.x());
    v = Mix(v, MuscleHU, w * belowFat);
  }
  // Neck: under the fat below the mandible's lower border, and behind the ear below the occiput (nuchal muscles).
  if (x.z() < -15.0)
  {
    const Vec3   g = kGonion + f.Gonion, p = kPorion + f.Temporal;
    const double w =
      std::max(SmoothStep(g.z() - 4.0, g.z() - 16.0, x.z()),
               SmoothStep(p.y() + 8.0, p.y() + 22.0, x.y()) * SmoothStep(p.z() - 14.0, p.z() - 28.0, x.z()));
    v = Mix(v, MuscleHU, w * belowFat);
  }
  // Tongue and the floor of the mouth (the pharynx's air replaces the back of the tongue).
  if (ax < 36.0 && x.y() > -92.0 && x.y() < 0.0 && x.z() > -118.0 && x.z() < -45.0)
  {
    double d = Ellipsoid(x - (kTongueCenter + f.Chin), kTongueRadii);
    d = SMin(d, Ellipsoid(x - (kMouthFloorCenter + f.Chin), kMouthFloorRadii), 4.0);
    v = Mix(v, MuscleHU, Occupancy(d, 1.5) * underSkin);
  }
  // Buccal fat pad, then the subcutaneous fat over everything.
  if (ax > 30.0 && ax < 56.0 && x.y() > -62.0 && x.y() < -30.0 && x.z() > -52.0 && x.z() < -18.0)
  {
    v = Mix(v, FatHU, Occupancy(Ellipsoid(m - kBuccalFatCenter, kBuccalFatRadii), 1.5) * underSkin);
  }
  v = Mix(v, FatHU, fat);

  // Cartilage. Nose: the lateral and alar cartilages as a shell under the skin of the lower nose, below the nasal
  // bones, and the septum in the midline; the region lies in front of this face's subnasale, between it and the
  // rhinion, inside the alae, and the shell follows the skin depth (so a subject's nose warp carries it).
  if (ax < 24.0 && x.y() < f.Subnasale.y() + 9.0 && x.z() > f.Subnasale.z() - 6.0 && x.z() < f.RhinionZ + 8.0)
  {
    const double region = (1.0 - SmoothStep(16.0, 22.0, ax)) *
                          SmoothStep(f.Subnasale.y() + 7.0, f.Subnasale.y() + 3.0, x.y()) *
                          SmoothStep(f.Subnasale.z() - 3.0, f.Subnasale.z() + 3.0, x.z()) *
                          (1.0 - SmoothStep(f.RhinionZ - 2.0, f.RhinionZ + 4.0, x.z()));
    const double shell = SmoothStep(s0, s0 + 0.5, s) * (1.0 - SmoothStep(s0 + 1.8, s0 + 2.5, s));
    const double septum = (1.0 - SmoothStep(1.0, 1.8, ax)) * SmoothStep(s0, s0 + 0.5, s);
    v = Mix(v, CartilageHU, region * std::max(shell, septum));
  }
  // Ear: the cartilaginous part of the external acoustic meatus, its outer 4 mm under the skin on the axis of the
  // synthesised bony meatus (the bone replaces it inside). The auricle is not in the skin, and the canal is not carved
  // (no air below SkinThresholdHU inside the skin).
  if (ax > 49.0 && ax < 77.0 && std::abs(x.y() - 12.0) < 6.0 && std::abs(x.z() + 12.0) < 6.0)
  {
    const double d = Capsule(m, kEarCartilageStart, kEarCartilageEnd, 3.5);
    const double shell = SmoothStep(s0, s0 + 0.5, s) * (1.0 - SmoothStep(s0 + 4.0, s0 + 4.5, s));
    v = Mix(v, CartilageHU, Occupancy(d, 1.0) * shell);
  }

  // Brain in the endocranium: cortex over white matter; CSF in the subarachnoid space under the inner table (1.4 mm:
  // as deep as the real head's endocranial field is exact) and in the lateral ventricles.
  // Both endocrania lie above the skull base (lowest at z = -30), so nothing below z = -32 needs the field.
  const double endo = x.z() < -32.0 ? 10.0
                      : m_Real      ? this->RealEndocranium(x, m_Real->Cranium(x))
                                    : this->VaultBody(x) + kVaultThickness;
  if (endo < 2.0)
  {
    const double inBrain = Occupancy(endo, 0.5);
    // The real grids saturate 1.5 mm inside the inner table: deeper, the white matter follows the schematic vault's
    // depth, moved by the vault's landmarks.
    const double depth = m_Real ? std::min(endo, this->VaultBody(x - f.Vault) + kVaultThickness) : endo;
    double       brain = Mix(BrainGreyHU, BrainWhiteHU, SmoothStep(-4.0, -9.0, depth));
    const Vec3   c = Vec3(8.0, 12.0, 45.0) + f.Vault;
    const double ventricle = Ellipsoid(m - c, Vec3(5.0, 24.0, 9.0));
    const double csf = std::max(1.0 - SmoothStep(-0.9, -1.45, endo), Occupancy(ventricle, 1.0));
    brain = Mix(brain, CerebrospinalFluidHU, csf);
    v = Mix(v, brain, inBrain);
  }
  // Eyes (vitreous, lens) and orbital fat (the orbit's soft content moves with the eye).
  const Vec3 e = m - f.Eye;
  if (e.y() < 25.0 && e.y() > -25.0 && std::abs(e.z()) < 20.0 && std::abs(e.x()) < 21.0)
  {
    const double eye = Sphere(e, kEyeRadius);
    const double orbit = Ellipsoid(e - (kOrbitCenter - kEyeCenter), kOrbitRadii);
    const double fat = SmoothStep(-9.0, -5.0, e.y()) * Occupancy(orbit + 1.0, 1.0);
    v = Mix(v, FatHU, fat);
    const double lens = Ellipsoid(e - Vec3(0.0, -9.5, 0.0), Vec3(4.5, 2.0, 4.5));
    v = Mix(v, Mix(EyeHU, LensHU, Occupancy(lens, 0.5)), Occupancy(eye, 0.6));
  }
  // Air: nasal cavity, sinuses, pharynx, trachea; not within 1 mm of the layers under the skin, so that a cavity
  // made for the schematic nose cannot open a hole in a flatter face's skin (the nostrils are the skin's).
  const double air = this->Airway(x);
  if (air < width)
  {
    v = Mix(v, AirHU, Occupancy(air, width) * SmoothStep(s0 + 1.0, s0 + 2.5, s));
  }
  return v;
}

double
HeadAnatomy::JawWeight(const Vec3 & x) const
{
  if (x.z() > -58.0 || x.z() < -130.0 || x.y() > 25.0)
  {
    return 0.0;
  }
  return SmoothStep(-58.0, -74.0, x.z()) * (1.0 - SmoothStep(-110.0, -130.0, x.z())) *
         (1.0 - SmoothStep(0.0, 25.0, x.y()));
}
} // namespace cf
