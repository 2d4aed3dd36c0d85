// Peak memory of the CraniofacialSurfaces CLI on the 512×512×300 int16 benchmark volume (157 MB): the CLI
// runs as a child process writing cranium, mandible and skin, and its peak resident set comes from
// getrusage(RUSAGE_CHILDREN). Counters: peak_MB, volume_MB, mesh_MB (the three meshes in memory: 24 bytes
// per point, 24 per triangle) and ratio = (peak − meshes) / volume (target ≤ 2.5).
#include "cfImageIO.h"

#include "cfBenchmarkVolume.h"
#include "cfReturnParameters.h"

#include <benchmark/benchmark.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace fs = std::filesystem;

namespace
{
void
BM_CraniofacialSurfacesPeakMemory(benchmark::State & state)
{
  const fs::path dir = fs::temp_directory_path() / ("cranioface-surface-bench-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path volume = dir / "head.nrrd";
  {
    auto image = cf::bench::MakeBenchmarkVolume();
    cf::WriteImage(image.GetPointer(), volume.string(), false);
  }
  const double volumeBytes = 512.0 * 512.0 * 300.0 * sizeof(short);
  for (auto _ : state)
  {
    const std::vector<std::string> args = { CRANIOFACE_SURFACES_CLI,
                                            volume.string(),
                                            "--cranium",
                                            (dir / "cranium.vtp").string(),
                                            "--mandible",
                                            (dir / "mandible.vtp").string(),
                                            "--skin",
                                            (dir / "skin.vtp").string(),
                                            "--returnparameterfile",
                                            (dir / "ret.txt").string(),
                                            "--quiet" };
    const auto                     t0 = std::chrono::steady_clock::now();
    const pid_t                    pid = fork();
    if (pid == 0)
    {
      std::vector<char *> argv;
      for (const auto & a : args)
      {
        argv.push_back(const_cast<char *>(a.c_str()));
      }
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    {
      state.SkipWithError("CraniofacialSurfaces failed");
      break;
    }
    rusage usage{};
    getrusage(RUSAGE_CHILDREN, &usage);
    const double peak = static_cast<double>(usage.ru_maxrss) * 1024.0; // Linux: kilobytes
    auto         r = cf::regression::ReadNumericReturnParameters(dir / "ret.txt");
    const double points = r["craniumVertexCount"] + r["mandibleVertexCount"] + r["skinVertexCount"];
    const double meshBytes = points * 24.0 + 2.0 * points * 24.0; // F ≈ 2V
    state.counters["cli_s"] = seconds;
    state.counters["peak_MB"] = peak / 1e6;
    state.counters["volume_MB"] = volumeBytes / 1e6;
    state.counters["mesh_MB"] = meshBytes / 1e6;
    state.counters["ratio"] = (peak - meshBytes) / volumeBytes;
    state.counters["cranium_points"] = r["craniumVertexCount"];
    state.counters["mandible_points"] = r["mandibleVertexCount"];
    state.counters["skin_points"] = r["skinVertexCount"];
  }
  fs::remove_all(dir);
}
} // namespace

BENCHMARK(BM_CraniofacialSurfacesPeakMemory)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK_MAIN();
