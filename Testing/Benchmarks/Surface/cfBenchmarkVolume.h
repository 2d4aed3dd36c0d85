#ifndef cfBenchmarkVolume_h
#define cfBenchmarkVolume_h

// The synthetic 512×512×300 int16 head CT (HU) both Surface benchmarks use: the test phantom (skin, skull
// shell, mandible, vertebra, table) resampled finely, plus deterministic Gaussian noise (σ = 20 HU).
#include "cfSurfaceTestUtilities.h"

#include "itkImageRegionIteratorWithIndex.h"
#include "itkMultiThreaderBase.h"

#include <random>

namespace cf
{
namespace bench
{
using ShortImage = itk::Image<short, 3>;

inline ShortImage::Pointer
MakeBenchmarkVolume()
{
  auto                 image = ShortImage::New();
  ShortImage::SizeType size = { { 512, 512, 300 } };
  image->SetRegions(ShortImage::RegionType(size));
  ShortImage::SpacingType sp;
  sp[0] = 200.0 / 511;
  sp[1] = 245.0 / 511;
  sp[2] = 240.0 / 299;
  image->SetSpacing(sp);
  ShortImage::PointType origin;
  origin[0] = -100;
  origin[1] = -120;
  origin[2] = -130;
  image->SetOrigin(origin);
  image->Allocate();
  // Slices in parallel; each slice has its own seeded generator, so the volume is the same at any thread count.
  itk::MultiThreaderBase::New()->ParallelizeArray(
    0,
    300,
    [&](itk::SizeValueType k) {
      std::mt19937                     rng(static_cast<unsigned>(k) * 7919u + 1u);
      std::normal_distribution<double> noise(0.0, 20.0);
      short *                          slice = image->GetBufferPointer() + k * 512 * 512;
      const double                     z = origin[2] + sp[2] * static_cast<double>(k);
      for (int j = 0; j < 512; ++j)
      {
        const double y = origin[1] + sp[1] * j;
        for (int i = 0; i < 512; ++i)
        {
          const double x = origin[0] + sp[0] * i;
          const double v = cf::test::HeadPhantom::Value(x, y, z, false) + noise(rng);
          slice[j * 512 + i] = static_cast<short>(std::clamp(v, -1024.0, 3071.0));
        }
      }
    },
    nullptr);
  return image;
}
} // namespace bench
} // namespace cf

#endif
