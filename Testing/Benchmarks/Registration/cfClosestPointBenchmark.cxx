// Closest point on a ≈400k-triangle surface, queries within 3 mm of it: cf::TriangleMeshPointLocator against
// vtkStaticCellLocator (one vtkGenericCell per thread), in the same process on the same queries.
#include "cfTriangleMeshPointLocator.h"
#include "cfVTKMeshBridge.h"
#include "cfMeshMeasures.h"
#include "cfSyntheticMeshes.h"

#include <vtkGenericCell.h>
#include <vtkPolyData.h>
#include <vtkSMPThreadLocalObject.h>
#include <vtkSMPTools.h>
#include <vtkStaticCellLocator.h>

#include <benchmark/benchmark.h>

#include <chrono>
#include <random>

namespace
{
struct Scene
{
  cf::TriangleMesh::Pointer        Mesh;
  vtkSmartPointer<vtkPolyData>     Poly;
  cf::TriangleMesh::PointArrayType Queries;
};

const Scene &
GetScene()
{
  static Scene scene = [] {
    Scene s;
    s.Mesh = cf::test::BumpySphere(90.0, 450, 0.08, 5, 4);
    const auto & p = s.Mesh->GetPoints();
    s.Poly = cf::TriangleMeshToPolyData(*s.Mesh);
    const auto                       normals = cf::ComputeVertexNormals(*s.Mesh);
    std::mt19937                     rng(1);
    std::uniform_int_distribution<>  pick(0, static_cast<int>(p.rows()) - 1);
    std::uniform_real_distribution<> off(-3.0, 3.0);
    const int                        n = 200000;
    s.Queries.resize(n, 3);
    for (int i = 0; i < n; ++i)
    {
      const int v = pick(rng);
      s.Queries.row(i) = p.row(v) + off(rng) * normals.row(v);
    }
    return s;
  }();
  return scene;
}

double
TimeVTK(const Scene & s, int threads, double & checksum)
{
  auto locator = vtkSmartPointer<vtkStaticCellLocator>::New();
  locator->SetDataSet(s.Poly);
  locator->BuildLocator();
  vtkSMPTools::Initialize(threads);
  vtkSMPThreadLocalObject<vtkGenericCell> cells;
  std::vector<double>                     d(static_cast<size_t>(s.Queries.rows()));
  const auto                              t0 = std::chrono::steady_clock::now();
  vtkSMPTools::For(0, s.Queries.rows(), [&](vtkIdType begin, vtkIdType end) {
    vtkGenericCell * cell = cells.Local();
    for (vtkIdType i = begin; i < end; ++i)
    {
      double    x[3] = { s.Queries(i, 0), s.Queries(i, 1), s.Queries(i, 2) }, c[3], d2;
      vtkIdType id;
      int       sub;
      locator->FindClosestPoint(x, c, cell, id, sub, d2);
      d[static_cast<size_t>(i)] = d2;
    }
  });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  checksum = 0;
  for (double v : d)
  {
    checksum += v;
  }
  return seconds;
}

void
BM_ClosestPoint(benchmark::State & state)
{
  const int     threads = static_cast<int>(state.range(0));
  const Scene & s = GetScene();
  double        buildSeconds = 0, vtkSeconds = 0, vtkChecksum = 0, ourChecksum = 0;
  for (auto _ : state)
  {
    const auto t0 = std::chrono::steady_clock::now();
    auto       locator = cf::TriangleMeshPointLocator::New();
    locator->Build(*s.Mesh);
    locator->SetNumberOfThreads(static_cast<unsigned int>(threads));
    const auto                                        t1 = std::chrono::steady_clock::now();
    std::vector<cf::TriangleMeshPointLocator::Result> results;
    locator->FindClosestPoints(s.Queries, results);
    const auto t2 = std::chrono::steady_clock::now();
    buildSeconds = std::chrono::duration<double>(t1 - t0).count();
    state.SetIterationTime(std::chrono::duration<double>(t2 - t1).count());
    ourChecksum = 0;
    for (const auto & r : results)
    {
      ourChecksum += r.SquaredDistance;
    }
    vtkSeconds = TimeVTK(s, threads, vtkChecksum);
    state.counters["ours_queries_per_s"] = s.Queries.rows() / std::chrono::duration<double>(t2 - t1).count();
    state.counters["vtk_queries_per_s"] = s.Queries.rows() / vtkSeconds;
    state.counters["speedup_vs_vtk"] = vtkSeconds / std::chrono::duration<double>(t2 - t1).count();
  }
  state.counters["triangles"] = static_cast<double>(s.Mesh->GetNumberOfTriangles());
  state.counters["ours_build_s"] = buildSeconds;
  // Both must find the same distances: the mean squared distance differs only by rounding.
  state.counters["mean_d2_ours"] = ourChecksum / s.Queries.rows();
  state.counters["mean_d2_vtk"] = vtkChecksum / s.Queries.rows();
}
} // namespace

BENCHMARK(BM_ClosestPoint)->Arg(1)->Arg(2)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
