#include "cfHeadAnatomy.h"

#include "cfPhantomMath.h"

#include "cfMacro.h"

#include <itkImage.h>
#include <itkImageFileReader.h>
#include <itkNrrdImageIO.h>

#include <nlohmann/json.hpp>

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

// The subject's nose is the mean nose carried by a smooth displacement D (skin frame): the tip moves by
// (0, -projection, -droop), the nostrils by most of it, the alae and the root of the dorsum hardly; the
// lower nose widens by the width factor; the lower nose rides forward on the upper lip's tissue thickness.
// |grad D| < 0.85 for parameters within the latent clamp (3 mm grid, all at +-3 sd), so
// x -> x + D(x) is injective. Defining the nose by a warp (rather than by moving its parts one by one)
// gives the ground truth an exact correspondence for the nose, nostrils included.
Vec3
NoseDisplacement(const Vec3 & x, const HeadAnatomy::SoftTissueParameters & p)
{
  if (x.y() > -84.0 || x.z() > 22.0 || x.z() < -70.0 || std::abs(x.x()) > 32.0)
  {
    return Vec3::Zero();
  }
  const double ax = std::abs(x.x());
  const double lower = SmoothStep(22.0, -8.0, x.z()) * (1.0 - SmoothStep(-34.0, -66.0, x.z()));
  const double midline = 1.0 - SmoothStep(2.0, 24.0, ax);
  const double along = SmoothStep(-90.0, -112.0, x.y()) * lower * midline;
  const double droop = SmoothStep(-90.0, -108.0, x.y()) * lower * midline;
  const double base = lower * (1.0 - SmoothStep(16.0, 30.0, ax));
  const double widen = SmoothStep(-86.0, -104.0, x.y()) * base;
  // The nose sits on the upper lip: it moves forward with the lip's tissue thickness, so that a thicker or
  // thinner lip does not slide along the columella.
  const Vec3   subnasale(0.0, -97.0, -40.0);
  const double lip = HeadAnatomy::Instance().TissueThickness(subnasale, p) -
                     HeadAnatomy::Instance().TissueThickness(subnasale, HeadAnatomy::SoftTissueParameters());
  const double ride = SmoothStep(-84.0, -100.0, x.y()) * base;
  return Vec3(p.NoseWidth * x.x() * widen, -p.NoseProjection * along - lip * ride, -p.NoseDroop * droop);
}

inline double
Occupancy(double d, double width)
{
  return Clamp(0.5 - d / (2.0 * width), 0.0, 1.0);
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
  std::map<std::string, Vec3> Landmarks, SchematicLandmarks;
  std::string                 Checksum;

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
    std::uint64_t     hash = 1469598103934665603ull; // FNV-1a
    for (const char c : text)
    {
      hash = (hash ^ static_cast<unsigned char>(c)) * 1099511628211ull;
    }
    char buffer[17];
    std::snprintf(buffer, sizeof(buffer), "%016llx", static_cast<unsigned long long>(hash));
    Checksum.assign(buffer, 8);
    nlohmann::json d;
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
    }
    catch (const nlohmann::json::exception & e)
    {
      cfThrowMacro(description << ": not a real head description (" << e.what() << ")");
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
    // The schematic head stays the default until the real head's soft tissue and the tests built on the phantom
    // are ready for it (Documentation/RealHead.md).
    k = static_cast<int>(env && *env ? HeadAnatomyKindFromName(env) : HeadAnatomyKind::Schematic);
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
  const auto it = m_Real->Landmarks.find(name);
  if (it == m_Real->Landmarks.end())
  {
    return false;
  }
  position = it->second;
  return true;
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
    skull = SMax(skull, -(x.y() < -80.0 ? air : std::max(air, outer + kSinusWall)), 1.0);
  }
  if (interiorHU)
  {
    // Enamel in the crowns below the alveolar crest; elsewhere cortical near a surface, diploe and cancellous bone
    // deeper.
    const bool crown = x.z() < -55.0 && x.y() < -30.0 && ax < 42.0;
    *interiorHU = crown ? ToothHU : Mix(CorticalBoneHU, CancellousBoneHU, SmoothStep(1.6, 2.6, -skull));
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
      *interiorHU = ToothHU;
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
      const bool crown = x.z() > -70.0 && x.y() < -30.0 && std::abs(x.x()) < 42.0;
      *interiorHU = crown ? ToothHU : Mix(CorticalBoneHU, CancellousBoneHU + 100.0, SmoothStep(1.5, 3.5, -d));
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
    *interiorHU = (teeth < 0.0 && teeth <= bone + 1.0)
                    ? ToothHU
                    : Mix(CorticalBoneHU, CancellousBoneHU + 100.0, SmoothStep(1.5, 3.5, -d));
  }
  return d;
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
      d = SMin(d, Sphere(m - kEyeCenter, kEyeRadius + 0.5), 5.0);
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
struct DepthAnchor
{
  double x, y, z; // canonical position (x mirrored when Mirror)
  double Depth;   // mean soft-tissue depth (mm)
  double Sigma;   // radius of influence (mm)
  double Mass;    // response to body mass
  double Lips, Cheeks, Chin, Male;
  bool   Mirror;
};
// Mean depths in the ranges of published forensic tables (Stephan & Simpson 2008; De Greef et al. 2006),
// see Modules/Phantom/README.md.
const DepthAnchor kAnchors[] = {
  { 0.0, -91.0, 36.0, 5.5, 12.0, 0.3, 0, 0, 0, 0.3, false },      // glabella
  { 0.0, -86.0, 22.0, 3.0, 7.0, 0.3, 0, 0, 0, 0.3, false },       // nasion
  { 0.0, -96.0, -4.0, 3.0, 6.0, 0.2, 0, 0, 0, 0.0, false },       // rhinion
  { 0.0, -85.0, -45.0, 11.5, 8.0, 0.4, 0.6, 0, 0, 0.8, false },   // mid-philtrum
  { 0.0, -83.0, -58.0, 12.5, 6.0, 0.4, 1.0, 0, 0, 0.8, false },   // labrale superius
  { 0.0, -82.0, -73.0, 13.5, 6.0, 0.4, 1.0, 0, 0, 0.6, false },   // labrale inferius
  { 0.0, -86.0, -81.0, 10.5, 5.0, 0.5, 0.3, 0, 0.5, 0.5, false }, // mentolabial sulcus
  { 0.0, -89.0, -87.0, 11.5, 7.0, 0.8, 0, 0, 1.0, 0.6, false },   // pogonion
  { 0.0, -80.0, -96.0, 7.5, 8.0, 0.8, 0, 0, 0.7, 0.3, false },    // menton
  { 33.0, -88.0, 30.0, 6.0, 9.0, 0.3, 0, 0, 0, 0.2, true },       // supraorbital
  { 33.0, -86.0, -12.0, 7.0, 7.0, 0.6, 0, 0.5, 0, 0.0, true },    // infraorbital
  { 50.0, -78.0, -14.0, 9.5, 11.0, 0.8, 0, 1.0, 0, -0.3, true },  // malar
  { 67.0, -30.0, -4.0, 7.0, 11.0, 0.8, 0, 0.5, 0, 0.0, true },    // zygomatic arch
  { 44.0, -62.0, -58.0, 17.0, 16.0, 0.8, 0, 1.0, 0, -0.5, true }, // buccal
  { 54.0, -10.0, -55.0, 15.0, 16.0, 0.8, 0, 0.6, 0, 0.5, true },  // mid-ramus (masseter)
  { 50.0, -8.0, -90.0, 12.0, 13.0, 0.8, 0, 0.3, 0, 0.5, true },   // gonion
};
const double kBackgroundDepth = 5.5; // scalp
} // namespace

double
HeadAnatomy::TissueThickness(const Vec3 & x, const SoftTissueParameters & p) const
{
  double wsum = 0.02, tsum = 0.02 * kBackgroundDepth * (1.0 + 0.3 * p.BodyMass);
  for (const auto & a : kAnchors)
  {
    const double dx = (a.Mirror ? std::abs(x.x()) : x.x()) - a.x;
    const double dy = x.y() - a.y, dz = x.z() - a.z;
    const double r2 = (dx * dx + dy * dy + dz * dz) / (2.0 * a.Sigma * a.Sigma);
    if (r2 > 12.0)
    {
      continue;
    }
    const double w = std::exp(-r2);
    const double t = a.Depth * (1.0 + a.Mass * p.BodyMass) + a.Lips * p.Lips + a.Cheeks * p.Cheeks + a.Chin * p.Chin +
                     a.Male * p.Sex * 0.5;
    wsum += w;
    tsum += w * t;
  }
  return tsum / wsum;
}

HeadAnatomy::Vec3
HeadAnatomy::NoseWarp(const Vec3 & x, const SoftTissueParameters & p)
{
  // Inverse of y -> y - D(y) by fixed-point iteration (a contraction: |grad D| < 0.85).
  Vec3 y = x;
  for (int it = 0; it < 200; ++it)
  {
    const Vec3 next = x + NoseDisplacement(y, p);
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
  if (x.z() > -150.0)
  {
    const double closed = this->ClosedBone(x);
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
  // Soft tissue under the skull base (pharynx, tongue, floor of the mouth, parotids) and the neck.
  if (x.z() < 0.0)
  {
    d = SMin(d, Ellipsoid(x - Vec3(0.0, -8.0, -62.0), Vec3(50.0, 58.0, 42.0)), 15.0);
    d = SMin(d, Ellipsoid(x - Vec3(0.0, 12.0, -200.0), Vec3(50.0, 56.0, 150.0)), 20.0);
  }

  if (withNose && x.y() < -70.0 && x.z() < 25.0 && x.z() > -80.0 && ax < 40.0)
  {
    // Cartilaginous nose: dorsum, tip, alae, columella; the mean nose at the warped point (NoseWarp).
    const Vec3 n = x - NoseDisplacement(x, p);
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

double
HeadAnatomy::SoftTissue(const Vec3 & x, double width) const
{
  double       v = SoftTissueHU;
  const double ax = std::abs(x.x());
  // Brain in the endocranium: cortex over white matter, lateral ventricles.
  const double schematicEndo = this->VaultBody(x) + kVaultThickness;
  const double endo = m_Real ? this->RealEndocranium(x, m_Real->Cranium(x)) : schematicEndo;
  if (endo < 2.0)
  {
    const double inBrain = Occupancy(endo, 1.0);
    // The real grids saturate a few mm inside: the white matter follows the schematic vault's depth there.
    double brain =
      Mix(BrainGreyHU, BrainWhiteHU, SmoothStep(-4.0, -9.0, m_Real ? std::max(endo, schematicEndo) : endo));
    const double ventricle = Ellipsoid(Vec3(ax - 8.0, x.y() - 12.0, x.z() - 45.0), Vec3(5.0, 24.0, 9.0));
    brain = Mix(brain, CerebrospinalFluidHU, Occupancy(ventricle, 1.0));
    v = Mix(v, brain, inBrain);
  }
  // Eyes (vitreous, lens) and orbital fat.
  if (x.y() < -50.0 && x.y() > -100.0 && std::abs(x.z() - 8.0) < 20.0 && ax > 12.0 && ax < 54.0)
  {
    const Vec3   e = Vec3(ax, x.y(), x.z()) - kEyeCenter;
    const double eye = Sphere(e, kEyeRadius);
    const double orbit = Ellipsoid(Vec3(ax, x.y(), x.z()) - kOrbitCenter, kOrbitRadii);
    const double fat = SmoothStep(-84.0, -80.0, x.y()) * Occupancy(orbit + 1.0, 1.0);
    v = Mix(v, FatHU, fat);
    const double lens = Ellipsoid(e - Vec3(0.0, -9.5, 0.0), Vec3(4.5, 2.0, 4.5));
    v = Mix(v, Mix(EyeHU, LensHU, Occupancy(lens, 0.5)), Occupancy(eye, 0.6));
  }
  // Air: nasal cavity, sinuses, pharynx, trachea.
  const double air = this->Airway(x);
  if (air < width)
  {
    v = Mix(v, AirHU, Occupancy(air, width));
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
