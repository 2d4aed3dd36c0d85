#ifndef cfSurfaceTestUtilities_h
#define cfSurfaceTestUtilities_h

// Helpers shared by the Surface module's tests: analytic volumes and mesh-to-mesh distances.

#include "cfIsoSurfaceMeshFilter.h"
#include "cfTriangleMesh.h"
#include "cfVTKMeshBridge.h"

#include "itkCommand.h"
#include "itkImage.h"
#include "itkProcessObject.h"
#include "itkImageRegionIteratorWithIndex.h"

#include <vtkGenericCell.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStaticCellLocator.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>

namespace cf
{
namespace test
{
/** Counts the events an object invokes, e.g. itk::StartEvent to count executions of a filter. */
class EventCounter : public itk::Command
{
public:
  using Self = EventCounter;
  using Pointer = itk::SmartPointer<Self>;
  itkNewMacro(Self);
  void
  Execute(itk::Object * caller, const itk::EventObject & event) override
  {
    this->Execute(static_cast<const itk::Object *>(caller), event);
  }
  void
  Execute(const itk::Object * caller, const itk::EventObject &) override
  {
    ++Count;
    if (const auto * po = dynamic_cast<const itk::ProcessObject *>(caller))
    {
      LastProgress = po->GetProgress();
    }
  }
  int    Count{ 0 };
  double LastProgress{ 0.0 };
};

/** Attaches a counter for `event` to `object` and returns it. */
inline EventCounter::Pointer
CountEvents(const itk::Object * object, const itk::EventObject & event)
{
  auto counter = EventCounter::New();
  object->AddObserver(event, counter);
  return counter;
}

/** An image of the given size/spacing/origin/direction whose voxels hold field(physical point). */
template <typename TImage>
typename TImage::Pointer
SampleField(const typename TImage::SizeType & size, const typename TImage::SpacingType & spacing,
            const typename TImage::PointType & origin, const typename TImage::DirectionType & direction,
            const std::function<double(const typename TImage::PointType &)> & field)
{
  auto image = TImage::New();
  image->SetRegions(typename TImage::RegionType(size));
  image->SetSpacing(spacing);
  image->SetOrigin(origin);
  image->SetDirection(direction);
  image->Allocate();
  itk::ImageRegionIteratorWithIndex<TImage> it(image, image->GetBufferedRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    typename TImage::PointType p;
    image->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    it.Set(static_cast<typename TImage::PixelType>(field(p)));
  }
  return image;
}

/** The zero iso-surface of field(physical point) sampled on an axis-aligned grid of `size` voxels, `spacing` mm apart
 * in every direction, the first at `origin`. */
template <typename TImage>
TriangleMesh::Pointer
ZeroIsoSurfaceOfField(const typename TImage::SizeType & size, double spacing, const std::array<double, 3> & origin,
                      const std::function<double(const typename TImage::PointType &)> & field)
{
  typename TImage::SpacingType sp;
  sp.Fill(spacing);
  typename TImage::PointType o;
  for (unsigned d = 0; d < 3; ++d)
  {
    o[d] = origin[d];
  }
  typename TImage::DirectionType d;
  d.SetIdentity();
  auto iso = IsoSurfaceMeshFilter<TImage>::New();
  iso->SetInput(SampleField<TImage>(size, sp, o, d, field));
  iso->SetIsoValue(0.0);
  iso->Update();
  return iso->GetOutput();
}

/** Largest distance from a vertex of `from` to the surface of `to` (one-sided Hausdorff distance, mm). */
inline double
MaxDistanceToSurface(const TriangleMesh & from, const TriangleMesh & to)
{
  auto pd = TriangleMeshToPolyData(to);
  auto locator = vtkSmartPointer<vtkStaticCellLocator>::New();
  locator->SetDataSet(pd);
  locator->BuildLocator();
  auto   cell = vtkSmartPointer<vtkGenericCell>::New();
  double worst = 0.0;
  for (Eigen::Index i = 0; i < from.GetNumberOfPoints(); ++i)
  {
    double    x[3] = { from.GetPoints()(i, 0), from.GetPoints()(i, 1), from.GetPoints()(i, 2) };
    double    closest[3];
    vtkIdType cellId;
    int       subId;
    double    d2;
    locator->FindClosestPoint(x, closest, cell, cellId, subId, d2);
    worst = std::max(worst, std::sqrt(d2));
  }
  return worst;
}

inline double
HausdorffDistance(const TriangleMesh & a, const TriangleMesh & b)
{
  return std::max(MaxDistanceToSurface(a, b), MaxDistanceToSurface(b, a));
}
} // namespace test
} // namespace cf

#endif

#ifndef cfSurfaceTestPhantom_h
#define cfSurfaceTestPhantom_h
namespace cf
{
namespace test
{
/** A crude head CT in Hounsfield units (LPS, mm): skin ellipsoid (40 HU) cut by the bottom of the volume,
 * skull shell (1200 HU) with a foramen, brain (30 HU), a half-torus mandible below the skull (1200 HU),
 * an enclosed air cavity in the soft tissue, a vertebra behind the mandible and a table slab behind the
 * head (100 HU). Edges are ramps 1.5 mm wide (partial volume). With `touching`, two 5 mm bone bridges join
 * mandible and skull, as closed teeth do. */
struct HeadPhantom
{
  bool   Touching{ false };
  double Spacing{ 2.0 };
  /** A 4 mm head-rest plate (100 HU) pressed 1 mm into the back of the head, and an ear: a 4 mm flap from the left side
   * (x 85 to 100 mm, 30 mm from the skull). */
  bool HeadRestAndEar{ false };

  // Geometry, for the tests' expectations.
  static constexpr double SkullA = 70, SkullB = 85, SkullC = 75, SkullThickness = 6;
  static constexpr double MandibleZ = -95, MandibleR = 50, MandibleTube = 9;
  static constexpr double HeadCy = -5, HeadCz = -20, HeadA = 90, HeadB = 105, HeadC = 125;
  static constexpr double CavityY = -92, CavityZ = -40;
  static constexpr double TableY = 112;
  static constexpr double HeadRestY = 99, EarX = 100;

  template <typename TImage>
  typename TImage::Pointer
  Make(const typename TImage::DirectionType * direction = nullptr, double offset = 0.0) const
  {
    const double                   x0 = -100, x1 = 100, y0 = -120, y1 = 125, z0 = -130, z1 = 110;
    typename TImage::SizeType      size;
    typename TImage::SpacingType   sp;
    typename TImage::PointType     origin;
    typename TImage::DirectionType d;
    d.SetIdentity();
    if (direction)
    {
      d = *direction;
    }
    size[0] = static_cast<itk::SizeValueType>((x1 - x0) / Spacing) + 1;
    size[1] = static_cast<itk::SizeValueType>((y1 - y0) / Spacing) + 1;
    size[2] = static_cast<itk::SizeValueType>((z1 - z0) / Spacing) + 1;
    sp.Fill(Spacing);
    const double centre[3] = { 0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1) };
    for (unsigned r = 0; r < 3; ++r)
    {
      origin[r] = centre[r];
      for (unsigned c = 0; c < 3; ++c)
      {
        origin[r] -= d(r, c) * Spacing * 0.5 * static_cast<double>(size[c] - 1);
      }
    }
    const bool touching = Touching, extras = HeadRestAndEar;
    return SampleField<TImage>(size, sp, origin, d, [touching, extras, offset](const typename TImage::PointType & p) {
      return offset + Value(p[0], p[1], p[2], touching, extras);
    });
  }

  static double
  Occupancy(double signedDistance)
  {
    return std::clamp(0.5 - signedDistance / 1.5, 0.0, 1.0);
  }
  static double
  EllipsoidDistance(double x, double y, double z, double a, double b, double c)
  {
    return (std::sqrt(x * x / (a * a) + y * y / (b * b) + z * z / (c * c)) - 1.0) * std::min({ a, b, c });
  }
  static double
  Value(double x, double y, double z, bool touching, bool extras = false)
  {
    double v = -1000.0;
    auto   put = [&v](double sd, double value) { v += Occupancy(sd) * (value - v); };
    put(EllipsoidDistance(x, y - HeadCy, z - HeadCz, HeadA, HeadB, HeadC), 40.0);
    put(EllipsoidDistance(x, y - CavityY, z - CavityZ, 10, 5, 10), -1000.0);
    const double outer = EllipsoidDistance(x, y, z, SkullA, SkullB, SkullC);
    const double inner =
      EllipsoidDistance(x, y, z, SkullA - SkullThickness, SkullB - SkullThickness, SkullC - SkullThickness);
    const double foramen = 15.0 - std::sqrt(x * x + (y - 20) * (y - 20)); // > 0 inside the opening
    double       shell = std::max(outer, -inner);
    if (z < 0)
    {
      shell = std::max(shell, foramen); // the opening through the floor joins the inner and outer surfaces
    }
    put(shell, 1200.0);
    put(inner, 30.0);
    // Mandible: the anterior half (y < 0) of a torus in the plane z = MandibleZ.
    const double q = std::sqrt(x * x + y * y) - MandibleR;
    const double torus = std::sqrt(q * q + (z - MandibleZ) * (z - MandibleZ)) - MandibleTube;
    put(std::max(torus, y), 1200.0);
    if (touching)
    {
      for (double sx : { -1.0, 1.0 })
      {
        const double r = std::sqrt((x - sx * MandibleR) * (x - sx * MandibleR) + (y + 4) * (y + 4)) - 2.5;
        put(std::max(r, std::max(MandibleZ - z, z + 50.0)), 1200.0);
      }
    }
    // Vertebra behind and below, table behind the head.
    put(std::max(std::sqrt(x * x + (y - 45) * (y - 45)) - 10.0, z + 90.0), 1200.0);
    put(std::max(TableY - y, y - (TableY + 10)), 100.0);
    if (extras)
    {
      put(std::max({ HeadRestY - y, y - (HeadRestY + 4), std::abs(x) - 80, std::abs(z + 10) - 50 }), 100.0);
      put(std::max({ 80 - x, x - EarX, std::abs(y) - 2, std::abs(z + 15) - 25 }), 40.0);
    }
    return v;
  }
};
} // namespace test
} // namespace cf
#endif
