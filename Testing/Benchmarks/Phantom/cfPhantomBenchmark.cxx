// Speed of cf::HeadPhantomImageSource: one whole head at 1 mm (target <= 2 s on 2 cores) and 0.5 mm
// (target <= 15 s), with the peak resident memory growth over the volume size (target <= 2).
// Peer: itk::GaussianImageSource filling the same grid (a lower bound for "an analytic ITK image source").
#include "cfHeadPhantomImageSource.h"

#include "itkGaussianImageSource.h"

#include <benchmark/benchmark.h>

#include <fstream>
#include <string>

namespace
{
double
PeakResidentMB()
{
  std::ifstream status("/proc/self/status");
  std::string   line;
  while (std::getline(status, line))
  {
    if (line.rfind("VmHWM:", 0) == 0)
    {
      return std::stod(line.substr(6)) / 1024.0;
    }
  }
  return 0.0;
}

void
BM_HeadPhantom(benchmark::State & state)
{
  const double spacing = state.range(0) / 10.0;
  double       voxels = 0, before = PeakResidentMB(), megabytes = 0;
  for (auto _ : state)
  {
    auto source = cf::HeadPhantomImageSource::New();
    source->SetSeed(1);
    source->SetSpacing(spacing);
    source->SetNoiseSigma(20.0);
    source->Update();
    voxels = static_cast<double>(source->GetOutput()->GetLargestPossibleRegion().GetNumberOfPixels());
    megabytes = voxels * sizeof(short) / 1048576.0;
  }
  state.counters["voxels"] = voxels;
  state.counters["volumeMB"] = megabytes;
  state.counters["peakGrowthOverVolume"] = (PeakResidentMB() - before) / megabytes;
}
BENCHMARK(BM_HeadPhantom)->Arg(10)->Arg(5)->Unit(benchmark::kMillisecond)->Iterations(1);

void
BM_GaussianPeer(benchmark::State & state)
{
  const double spacing = state.range(0) / 10.0;
  for (auto _ : state)
  {
    using ImageType = itk::Image<short, 3>;
    auto                   g = itk::GaussianImageSource<ImageType>::New();
    ImageType::SizeType    size = { { static_cast<itk::SizeValueType>(204 / spacing),
                                      static_cast<itk::SizeValueType>(266 / spacing),
                                      static_cast<itk::SizeValueType>(282 / spacing) } };
    ImageType::SpacingType sp;
    sp.Fill(spacing);
    g->SetSize(size);
    g->SetSpacing(sp);
    g->SetScale(1000.0);
    g->Update();
  }
}
BENCHMARK(BM_GaussianPeer)->Arg(10)->Arg(5)->Unit(benchmark::kMillisecond)->Iterations(1);
} // namespace

BENCHMARK_MAIN();
