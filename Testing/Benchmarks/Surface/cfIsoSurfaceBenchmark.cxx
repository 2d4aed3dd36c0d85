// cf::IsoSurfaceMeshFilter (flying edges + mapping into cf::TriangleMesh in physical space) against
// vtkFlyingEdges3D alone, on the same 512×512×300 int16 volume in one process. Counters: Mvoxel/s of each,
// and in BM_Ratio the throughput of ours relative to VTK's (target ≥ 0.9).
#include "cfBenchmarkVolume.h"
#include "cfIsoSurfaceMeshFilter.h"

#include <benchmark/benchmark.h>

#include <vtkAOSDataArrayTemplate.h>
#include <vtkFlyingEdges3D.h>
#include <vtkImageData.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>

#include <chrono>

namespace
{
constexpr double IsoValue = 300.0; // bone, HU

const cf::bench::ShortImage *
Volume()
{
  static auto image = cf::bench::MakeBenchmarkVolume();
  return image;
}

vtkSmartPointer<vtkImageData>
Wrapped()
{
  static vtkSmartPointer<vtkImageData> wrapped;
  if (!wrapped)
  {
    // The same zero-copy wrapping our filter does, so both sides contour the same buffer.
    const auto * image = Volume();
    wrapped = vtkSmartPointer<vtkImageData>::New();
    wrapped->SetDimensions(512, 512, 300);
    wrapped->SetSpacing(image->GetSpacing()[0], image->GetSpacing()[1], image->GetSpacing()[2]);
    wrapped->SetOrigin(image->GetOrigin()[0], image->GetOrigin()[1], image->GetOrigin()[2]);
    auto scalars = vtkSmartPointer<vtkAOSDataArrayTemplate<short>>::New();
    scalars->SetArray(const_cast<short *>(image->GetBufferPointer()), 512LL * 512 * 300, 1);
    wrapped->GetPointData()->SetScalars(scalars);
  }
  return wrapped;
}

double
RunVTK(vtkIdType & points)
{
  const auto t0 = std::chrono::steady_clock::now();
  auto       fe = vtkSmartPointer<vtkFlyingEdges3D>::New();
  fe->SetInputData(Wrapped());
  fe->SetValue(0, IsoValue);
  fe->ComputeNormalsOff();
  fe->ComputeGradientsOff();
  fe->ComputeScalarsOff();
  fe->Update();
  points = fe->GetOutput()->GetNumberOfPoints();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double
RunOurs(std::int64_t & points)
{
  const auto t0 = std::chrono::steady_clock::now();
  auto       f = cf::IsoSurfaceMeshFilter<cf::bench::ShortImage>::New();
  f->SetInput(Volume());
  f->SetIsoValue(IsoValue);
  f->Update();
  points = f->GetOutput()->GetNumberOfPoints();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

constexpr double Voxels = 512.0 * 512.0 * 300.0;

void
BM_vtkFlyingEdges3D(benchmark::State & state)
{
  Wrapped(); // the volume is made before any timing
  vtkIdType points = 0;
  for (auto _ : state)
  {
    state.SetIterationTime(RunVTK(points));
  }
  state.counters["Mvoxel/s"] = benchmark::Counter(Voxels * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["points"] = static_cast<double>(points);
}

void
BM_IsoSurfaceMeshFilter(benchmark::State & state)
{
  Wrapped(); // the volume is made before any timing
  std::int64_t points = 0;
  for (auto _ : state)
  {
    state.SetIterationTime(RunOurs(points));
  }
  state.counters["Mvoxel/s"] = benchmark::Counter(Voxels * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["points"] = static_cast<double>(points);
}

// Alternates the two so that both see the same machine state, and which one goes first, since the second
// reuses the pages the first has just freed; ratio = VTK time / our time (= our throughput as a fraction of
// VTK's).
void
BM_Ratio(benchmark::State & state)
{
  Wrapped(); // the volume is made before any timing
  double       vtk = 0, ours = 0;
  vtkIdType    vp = 0;
  std::int64_t op = 0;
  bool         vtkFirst = true;
  for (auto _ : state)
  {
    if (vtkFirst)
    {
      vtk += RunVTK(vp);
      ours += RunOurs(op);
    }
    else
    {
      ours += RunOurs(op);
      vtk += RunVTK(vp);
    }
    vtkFirst = !vtkFirst;
  }
  if (vp != op)
  {
    state.SkipWithError("the two surfaces differ in their number of points");
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["vtk_s"] = vtk / n;
  state.counters["ours_s"] = ours / n;
  state.counters["vtk_Mvoxel/s"] = Voxels * 1e-6 * n / vtk;
  state.counters["ours_Mvoxel/s"] = Voxels * 1e-6 * n / ours;
  state.counters["ratio"] = vtk / ours;
}
} // namespace

BENCHMARK(BM_vtkFlyingEdges3D)->UseManualTime()->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_IsoSurfaceMeshFilter)->UseManualTime()->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Ratio)->Unit(benchmark::kMillisecond)->Iterations(10);
BENCHMARK_MAIN();
