// Cost of CranioFace's mesh reading (structural check + VTK reader + conversion + validation) against the
// bare VTK reader + conversion it wraps, on a skull-sized surface (≈200k points, ≈400k triangles).
#include "cfMeshIO.h"
#include "cfVTKMeshBridge.h"

#include <benchmark/benchmark.h>

#include <vtkPolyData.h>
#include <vtkPolyDataReader.h>
#include <vtkSphereSource.h>
#include <vtkXMLPolyDataReader.h>

#include <chrono>
#include <filesystem>

namespace
{
std::string
TestMesh(const std::string & extension)
{
  static const auto folder = std::filesystem::temp_directory_path() / "cranioface-io-benchmark";
  const auto        path = (folder / ("skull-sized" + extension)).string();
  if (!std::filesystem::exists(path))
  {
    std::filesystem::create_directories(folder);
    auto sphere = vtkSmartPointer<vtkSphereSource>::New();
    sphere->SetThetaResolution(450);
    sphere->SetPhiResolution(450);
    sphere->SetRadius(90.0);
    sphere->Update();
    cf::WriteMesh(cf::PolyDataToTriangleMesh(sphere->GetOutput()), path);
  }
  return path;
}

template <typename TReader>
void
CompareWithVTK(benchmark::State & state, const std::string & extension)
{
  const std::string path = TestMesh(extension);
  double            ours = 0.0;
  double            peer = 0.0;
  for (auto _ : state)
  {
    auto t0 = std::chrono::steady_clock::now();
    auto mesh = cf::ReadMesh(path);
    auto t1 = std::chrono::steady_clock::now();
    auto reader = vtkSmartPointer<TReader>::New();
    reader->SetFileName(path.c_str());
    reader->Update();
    auto plain = cf::PolyDataToTriangleMesh(reader->GetOutput());
    auto t2 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(mesh->GetNumberOfPoints() + plain->GetNumberOfPoints());
    ours += std::chrono::duration<double>(t1 - t0).count();
    peer += std::chrono::duration<double>(t2 - t1).count();
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["cranioface_s"] = ours / n;
  state.counters["vtk_s"] = peer / n;
  state.counters["ratio"] = ours / peer;
}

void
BM_ReadLegacyVTK(benchmark::State & state)
{
  CompareWithVTK<vtkPolyDataReader>(state, ".vtk");
}
void
BM_ReadVTP(benchmark::State & state)
{
  CompareWithVTK<vtkXMLPolyDataReader>(state, ".vtp");
}
BENCHMARK(BM_ReadLegacyVTK)->Unit(benchmark::kMillisecond)->Iterations(10);
BENCHMARK(BM_ReadVTP)->Unit(benchmark::kMillisecond)->Iterations(10);
} // namespace

BENCHMARK_MAIN();
