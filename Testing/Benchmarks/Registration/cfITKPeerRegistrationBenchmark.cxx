// Ours against ITK's own route on the same pair (issue 4): the cranium-like synthetic pair (3.6k-vertex sphere
// template → 180k-vertex bumpy ellipsoid) fitted by cf::MeshToMeshRegistrationFilter and by
// itk::PointSetToPointSetRegistrationMethod with an itk::BSplineTransform (control-point grid 5×5×5, cubic),
// itk::EuclideanDistancePointMetric and itk::LevenbergMarquardtOptimizer — configured as well as ITK allows: the
// metric has no analytic derivative, so vnl's Levenberg–Marquardt differentiates numerically (one cost evaluation
// per parameter), and without a distance map the metric searches the moving points by brute force, so the subject
// is subsampled to 3000 points for it. Both fits are scored the same way: mean and max exact distance of the fitted
// template vertices to the subject surface. Counters: seconds and accuracy of each, and the time ratio; the ITK route
// runs 5 and 20 Levenberg-Marquardt iterations (it converges within 5: both give the same fit).
#include "cfSyntheticRegistrationPairs.h"

#include "cfMeshToMeshRegistrationFilter.h"
#include "cfTriangleMeshPointLocator.h"

#include "itkBSplineTransform.h"
#include "itkEuclideanDistancePointMetric.h"
#include "itkLevenbergMarquardtOptimizer.h"
#include "itkPointSet.h"
#include "itkPointSetToPointSetRegistrationMethod.h"

#include <benchmark/benchmark.h>

#include <chrono>

namespace
{
using PointSetType = itk::PointSet<double, 3>;
using TransformType = itk::BSplineTransform<double, 3, 3>;

struct Score
{
  double Mean{ 0 }, Max{ 0 };
};

Score
SurfaceDistance(const cf::TriangleMesh::PointArrayType & points, const cf::TriangleMesh & subject)
{
  auto locator = cf::TriangleMeshPointLocator::New();
  locator->Build(subject);
  std::vector<cf::TriangleMeshPointLocator::Result> r;
  locator->FindClosestPoints(points, r);
  Score s;
  for (const auto & x : r)
  {
    const double d = std::sqrt(x.SquaredDistance);
    s.Mean += d / static_cast<double>(r.size());
    s.Max = std::max(s.Max, d);
  }
  return s;
}

PointSetType::Pointer
ToPointSet(const cf::TriangleMesh::PointArrayType & p, Eigen::Index stride)
{
  auto set = PointSetType::New();
  auto container = PointSetType::PointsContainer::New();
  for (Eigen::Index i = 0, k = 0; i < p.rows(); i += stride, ++k)
  {
    PointSetType::PointType q;
    for (unsigned a = 0; a < 3; ++a)
    {
      q[a] = p(i, a);
    }
    container->InsertElement(k, q);
  }
  set->SetPoints(container);
  return set;
}

double g_OursSeconds = 0.0;
double g_Epsilon = 1e-6; // vnl finite-difference step (relative)

void
BM_Ours(benchmark::State & state)
{
  const auto pair = cf::bench::MakeRegistrationPair(0);
  Score      score;
  for (auto _ : state)
  {
    const auto t0 = std::chrono::steady_clock::now();
    auto       filter = cf::MeshToMeshRegistrationFilter::New();
    filter->SetMovingMesh(pair.Template);
    filter->SetFixedMesh(pair.Subject);
    filter->Update();
    g_OursSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    score = SurfaceDistance(filter->GetOutput()->GetPoints(), *pair.Subject);
  }
  state.counters["seconds"] = g_OursSeconds;
  state.counters["mean_mm"] = score.Mean;
  state.counters["max_mm"] = score.Max;
}
BENCHMARK(BM_Ours)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

void
BM_ITKBSplinePointSetRegistration(benchmark::State & state)
{
  const auto pair = cf::bench::MakeRegistrationPair(0);
  const auto b = pair.Template->GetBounds();
  Score      score;
  double     seconds = 0.0;
  for (auto _ : state)
  {
    const auto t0 = std::chrono::steady_clock::now();
    // ITK 5.2's EuclideanDistancePointMetric maps the MOVING points by the transform and measures each against
    // the closest FIXED point: moving = template, fixed = the subsampled subject.
    auto moving = ToPointSet(pair.Template->GetPoints(), 1);
    auto fixed =
      ToPointSet(pair.Subject->GetPoints(), std::max<Eigen::Index>(1, pair.Subject->GetNumberOfPoints() / 3000));
    auto                                  transform = TransformType::New();
    TransformType::PhysicalDimensionsType size;
    TransformType::OriginType             origin;
    TransformType::MeshSizeType           mesh;
    for (unsigned a = 0; a < 3; ++a)
    {
      const double margin = 0.1 * (b[2 * a + 1] - b[2 * a]);
      origin[a] = b[2 * a] - margin;
      size[a] = b[2 * a + 1] - b[2 * a] + 2 * margin;
      mesh[a] = 2; // 5 control points per axis with the cubic kernel
    }
    transform->SetTransformDomainOrigin(origin);
    transform->SetTransformDomainPhysicalDimensions(size);
    transform->SetTransformDomainMeshSize(mesh);
    TransformType::DirectionType direction;
    direction.SetIdentity();
    transform->SetTransformDomainDirection(direction);
    TransformType::ParametersType initial(transform->GetNumberOfParameters());
    initial.Fill(0.0);
    transform->SetParameters(initial);

    auto metric = itk::EuclideanDistancePointMetric<PointSetType, PointSetType>::New();
    auto optimizer = itk::LevenbergMarquardtOptimizer::New();
    optimizer->SetUseCostFunctionGradient(false);
    optimizer->SetNumberOfIterations(static_cast<unsigned>(state.range(0)));
    optimizer->SetValueTolerance(1e-4);
    optimizer->SetGradientTolerance(1e-5);
    optimizer->SetEpsilonFunction(g_Epsilon);
    auto method = itk::PointSetToPointSetRegistrationMethod<PointSetType, PointSetType>::New();
    method->SetFixedPointSet(fixed);
    method->SetMovingPointSet(moving);
    method->SetMetric(metric);
    method->SetOptimizer(optimizer);
    method->SetTransform(transform);
    method->SetInitialTransformParameters(initial);
    method->Update();
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    transform->SetParameters(method->GetLastTransformParameters());
    cf::TriangleMesh::PointArrayType fitted = pair.Template->GetPoints();
    for (Eigen::Index i = 0; i < fitted.rows(); ++i)
    {
      TransformType::InputPointType p;
      for (unsigned a = 0; a < 3; ++a)
      {
        p[a] = fitted(i, a);
      }
      const auto q = transform->TransformPoint(p);
      for (unsigned a = 0; a < 3; ++a)
      {
        fitted(i, a) = q[a];
      }
    }
    score = SurfaceDistance(fitted, *pair.Subject);
  }
  const Score start = SurfaceDistance(pair.Template->GetPoints(), *pair.Subject);
  state.counters["seconds"] = seconds;
  state.counters["mean_mm"] = score.Mean;
  state.counters["max_mm"] = score.Max;
  state.counters["start_mean_mm"] = start.Mean;
  state.counters["parameters"] = 375;
  if (g_OursSeconds > 0)
  {
    state.counters["itk_over_ours_time"] = seconds / g_OursSeconds;
  }
}
BENCHMARK(BM_ITKBSplinePointSetRegistration)->Arg(5)->Arg(20)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
} // namespace

int
main(int argc, char ** argv)
{
  if (const char * e = std::getenv("CF_ITK_LM_EPSILON"))
  {
    g_Epsilon = std::atof(e);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
