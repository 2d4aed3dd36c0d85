// The whole pipeline per subject (issue 6: ≤ 10 s per subject on 2 cores): a phantom CT at 1 mm over the whole
// head → CraniofacialTemplateFittingFilter (surfaces, then the cranium, mandible and face templates fitted).
// Second argument: 0 = with the subject's landmarks (they start each fit), 1 = without (the cranium's pose search
// starts the fits, issue 13: ≤ 1 s more), 2 = without, and a closed bite (the templates split the skull first).
// Counters give the time of each stage and the total; rendering the CT is set-up, not timed.
// Peer: the surface stage alone is CraniofacialSurfacesFilter, whose own benchmark compares it with VTK
// (Testing/Benchmarks/Surface); here the figure that matters is the total against the target.
#include "cfTriangleMesh.h" // first: the system Eigen before any ITK header

#include "cfCraniofacialTemplateFittingFilter.h"
#include "cfHeadPhantomCohortWriter.h"
#include "cfPhantomTemplates.h"
#include "cfHeadPhantomGroundTruth.h"
#include "cfHeadPhantomImageSource.h"

#include <benchmark/benchmark.h>

#include <chrono>
#include <unistd.h>
#include <filesystem>

namespace
{
namespace fs = std::filesystem;

const cf::CraniofacialTemplates &
Templates()
{
  return cf::test::PhantomTemplates();
}

void
BM_SubjectPipeline(benchmark::State & state)
{
  const auto subjectIndex = static_cast<std::uint64_t>(state.range(0));
  const auto mode = state.range(1);
  auto       source = cf::HeadPhantomImageSource::New();
  source->SetSeed(1);
  source->SetSubjectIndex(subjectIndex);
  if (mode == 2)
  {
    source->SetMouthOpeningDegrees(-2.0); // teeth pressed together: no gap in the image
  }
  source->SetNoiseSigma(20.0);
  source->Update();
  const auto       truth = cf::HeadPhantomGroundTruth::Compute(source->MakeSubject(), false);
  cf::LandmarkList landmarks;
  for (const auto & l : truth.Landmarks)
  {
    if (mode != 0)
      break;
    landmarks.push_back(cf::Landmark{ l.Label, l.Position });
  }
  double surfaces = 0, fits[3] = { 0, 0, 0 }, total = 0, search = 0, split = 0;
  for (auto _ : state)
  {
    const auto t0 = std::chrono::steady_clock::now();
    auto       fitter = cf::CraniofacialTemplateFittingFilter<itk::Image<short, 3>>::New();
    fitter->SetInput(source->GetOutput());
    fitter->SetTemplates(Templates());
    fitter->SetSubjectLandmarks(landmarks);
    fitter->GetSurfacesFilter()->SetSkinThreshold(-400.0);
    fitter->Update();
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    surfaces += fitter->GetSurfaceSeconds();
    for (unsigned p = 0; p < 3; ++p)
    {
      fits[p] += fitter->GetSummary(static_cast<cf::CraniofacialPart>(p)).Seconds;
    }
    search += fitter->GetSummary(cf::CraniofacialPart::Cranium).PoseSearchSeconds;
    if (fitter->GetMandibleSplitByTemplates())
    {
      const auto & joint = fitter->GetBoneSplitFilter()->GetRegistrationFilter()->GetSummary();
      split += joint.Seconds;
      search += joint.PoseSearchSeconds;
    }
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["surfaces_s"] = surfaces / n;
  state.counters["cranium_fit_s"] = fits[0] / n;
  state.counters["mandible_fit_s"] = fits[1] / n;
  state.counters["face_fit_s"] = fits[2] / n;
  state.counters["pose_search_s"] = search / n;
  state.counters["closed_bite_split_fit_s"] = split / n;
  state.counters["total_s"] = total / n;
  state.counters["target_s"] = 10.0;
}
BENCHMARK(BM_SubjectPipeline)
  ->ArgsProduct({ { 0, 7 }, { 0, 1, 2 } })
  ->ArgNames({ "subject", "start" })
  ->Unit(benchmark::kSecond)
  ->Iterations(1)
  ->UseRealTime();
} // namespace

BENCHMARK_MAIN();
