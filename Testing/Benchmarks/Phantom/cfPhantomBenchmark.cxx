// Speed of cf::HeadPhantomImageSource: one whole head at 1 mm (target <= 2 s on 2 cores; issue 12: <= 3 s on the
// real head) and 0.5 mm (target <= 15 s), with the peak resident memory growth over the volume size (target <= 2),
// on the schematic head (second argument 0) and the real head (1).
// Peer: itk::GaussianImageSource filling the same grid (a lower bound for "an analytic ITK image source"),
// timed in the same run; counters give both times and the ratio.
#include "cfHeadAnatomy.h"
#include "cfHeadPhantomImageSource.h"

#include "itkGaussianImageSource.h"

#include <benchmark/benchmark.h>

#include <chrono>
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
  // The rendering asks HeadAnatomy::Instance() for the anatomy of the default kind at every use.
  cf::HeadAnatomy::SetDefaultKind(state.range(1) ? cf::HeadAnatomyKind::Real : cf::HeadAnatomyKind::Schematic);
  state.SetLabel(state.range(1) ? "real head" : "schematic head");
  double voxels = 0, before = PeakResidentMB(), megabytes = 0, seconds = 0, peerSeconds = 0, growth = 0;
  for (auto _ : state)
  {
    auto t0 = std::chrono::steady_clock::now();
    auto source = cf::HeadPhantomImageSource::New();
    source->SetSeed(1);
    source->SetSpacing(spacing);
    source->SetNoiseSigma(20.0);
    source->Update();
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto * out = source->GetOutput();
    voxels = static_cast<double>(out->GetLargestPossibleRegion().GetNumberOfPixels());
    megabytes = voxels * sizeof(short) / 1048576.0;
    growth = (PeakResidentMB() - before) / megabytes;

    // The peer on the very same grid, in the same process (after the peak memory was read).
    state.PauseTiming();
    using ImageType = cf::HeadPhantomImageSource::OutputImageType;
    auto g = itk::GaussianImageSource<ImageType>::New();
    g->SetSize(out->GetLargestPossibleRegion().GetSize());
    g->SetSpacing(out->GetSpacing());
    g->SetOrigin(out->GetOrigin());
    g->SetScale(1000.0);
    source = nullptr;
    t0 = std::chrono::steady_clock::now();
    g->Update();
    peerSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    state.ResumeTiming();
  }
  state.counters["voxels"] = voxels;
  state.counters["volumeMB"] = megabytes;
  state.counters["peakGrowthOverVolume"] = growth;
  state.counters["phantomSeconds"] = seconds;
  state.counters["gaussianPeerSeconds"] = peerSeconds;
  state.counters["ratioToPeer"] = seconds / peerSeconds;
}
BENCHMARK(BM_HeadPhantom)
  ->Args({ 10, 0 })
  ->Args({ 10, 1 })
  ->Args({ 5, 0 })
  ->Args({ 5, 1 })
  ->Unit(benchmark::kMillisecond)
  ->Iterations(1);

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
