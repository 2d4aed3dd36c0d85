// Template fitting speed and accuracy on synthetic pairs of the sizes the issue names, beside ITK's own route
// (PointSetToPointSetRegistrationMethod + EuclideanDistancePointMetric on a 1 mm distance map + cubic
// BSplineTransform + LevenbergMarquardtOptimizer) on the same pair, in the same process.
//   cranium-like: closed 3.5k-vertex template onto a ≈180k-vertex bumpy ellipsoid;
//   face-like:    open 5.8k-vertex template (front half) onto a ≈60k-vertex bumpy ellipsoid (the whole "head").
// Accuracy is always measured the same way: exact mean/max distance of the fitted template vertices to the subject
// surface (cf::TriangleMeshPointLocator), over vertices flagged valid by our filter for the open template.
#include "cfSyntheticRegistrationPairs.h"

#include "cfMeshToMeshRegistrationFilter.h"
#include "cfTriangleMeshPointLocator.h"
#include "cfVTKMeshBridge.h"

#include "itkBSplineTransform.h"
#include "itkEuclideanDistancePointMetric.h"
#include "itkImage.h"
#include "itkLevenbergMarquardtOptimizer.h"
#include "itkPointSet.h"
#include "itkPointSetToPointSetRegistrationMethod.h"
#include "itkSignedMaurerDistanceMapImageFilter.h"

#include <benchmark/benchmark.h>

#include <chrono>
#include <ctime>

namespace
{
const cf::bench::RegistrationPair &
GetPair(int which)
{
  static const cf::bench::RegistrationPair cranium = cf::bench::MakeRegistrationPair(0);
  static const cf::bench::RegistrationPair face = cf::bench::MakeRegistrationPair(1);
  return which == 0 ? cranium : face;
}

void
Distances(const cf::TriangleMesh & subject, const cf::TriangleMesh::PointArrayType & Y, const std::vector<char> & use,
          double & mean, double & mx)
{
  auto locator = cf::TriangleMeshPointLocator::New();
  locator->Build(subject);
  std::vector<cf::TriangleMeshPointLocator::Result> res;
  locator->FindClosestPoints(Y, res);
  double sum = 0;
  size_t n = 0;
  mx = 0;
  for (size_t i = 0; i < res.size(); ++i)
  {
    if (use[i])
    {
      const double d = std::sqrt(res[i].SquaredDistance);
      sum += d;
      mx = std::max(mx, d);
      ++n;
    }
  }
  mean = sum / static_cast<double>(std::max<size_t>(1, n));
}

double
Seconds(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void
BM_OctreeRegistration(benchmark::State & state)
{
  const cf::bench::RegistrationPair &       pair = GetPair(static_cast<int>(state.range(0)));
  double                                    mean = 0, mx = 0, cpu = 0;
  cf::MeshToMeshRegistrationFilter::Pointer filter;
  for (auto _ : state)
  {
    const auto    t0 = std::chrono::steady_clock::now();
    const clock_t c0 = std::clock();
    filter = cf::MeshToMeshRegistrationFilter::New();
    filter->SetMovingMesh(pair.Template);
    filter->SetFixedMesh(pair.Subject);
    filter->Update();
    cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    state.SetIterationTime(Seconds(t0));
  }
  const auto &      valid = filter->GetOutput()->GetPointData("Valid");
  std::vector<char> use(static_cast<size_t>(valid.rows()));
  for (Eigen::Index i = 0; i < valid.rows(); ++i)
    use[static_cast<size_t>(i)] = valid(i, 0) != 0;
  Distances(*pair.Subject, filter->GetOutput()->GetPoints(), use, mean, mx);
  const auto & s = filter->GetSummary();
  state.counters["template_vertices"] = static_cast<double>(pair.Template->GetNumberOfPoints());
  state.counters["subject_vertices"] = static_cast<double>(pair.Subject->GetNumberOfPoints());
  state.counters["mean_mm"] = mean;
  state.counters["max_mm"] = mx;
  state.counters["subject_to_template_mean_mm"] = s.SubjectToTemplateMean;
  state.counters["valid_fraction"] = static_cast<double>(s.ValidVertices) / static_cast<double>(use.size());
  state.counters["parameters"] = s.NumberOfParameters;
  state.counters["evaluations"] = s.Evaluations;
  state.counters["process_cpu_s"] = cpu;
  state.counters["min_det"] = s.MinimumJacobianDeterminant;
}

void
BM_ITKPointSetBSplineLM(benchmark::State & state)
{
  const cf::bench::RegistrationPair & pair = GetPair(static_cast<int>(state.range(0)));
  const int                           meshSize = static_cast<int>(state.range(1));
  using PointSetType = itk::PointSet<float, 3>;
  using ImageType = itk::Image<float, 3>;
  using TransformType = itk::BSplineTransform<double, 3, 3>;
  double mean = 0, mx = 0, cpu = 0, parameters = 0, evaluations = 0;
  for (auto _ : state)
  {
    const auto    t0 = std::chrono::steady_clock::now();
    const clock_t c0 = std::clock();
    auto          fixed = PointSetType::New();
    auto          moving = PointSetType::New();
    auto          toPointSet = [](const cf::TriangleMesh & m, PointSetType * ps) {
      auto pts = PointSetType::PointsContainer::New();
      pts->Reserve(static_cast<PointSetType::PointIdentifier>(m.GetNumberOfPoints()));
      for (Eigen::Index i = 0; i < m.GetNumberOfPoints(); ++i)
      {
        PointSetType::PointType p;
        for (unsigned a = 0; a < 3; ++a)
          p[a] = static_cast<float>(m.GetPoints()(i, a));
        pts->SetElement(static_cast<PointSetType::PointIdentifier>(i), p);
      }
      ps->SetPoints(pts);
    };
    toPointSet(*pair.Subject, fixed);
    toPointSet(*pair.Template, moving);

    // Distance map of the subject at 1 mm: vertices rasterised into a binary image, then Maurer's distance.
    const auto           b = pair.Subject->GetBounds();
    auto                 image = ImageType::New();
    ImageType::SizeType  size;
    ImageType::PointType origin;
    for (unsigned a = 0; a < 3; ++a)
    {
      origin[a] = b[2 * a] - 15.0;
      size[a] = static_cast<itk::SizeValueType>(b[2 * a + 1] - b[2 * a] + 30.0);
    }
    image->SetRegions(ImageType::RegionType(size));
    image->SetOrigin(origin);
    image->Allocate();
    image->FillBuffer(0);
    for (Eigen::Index i = 0; i < pair.Subject->GetNumberOfPoints(); ++i)
    {
      ImageType::PointType p;
      for (unsigned a = 0; a < 3; ++a)
        p[a] = pair.Subject->GetPoints()(i, a);
      ImageType::IndexType idx;
      if (image->TransformPhysicalPointToIndex(p, idx))
        image->SetPixel(idx, 1);
    }
    auto maurer = itk::SignedMaurerDistanceMapImageFilter<ImageType, ImageType>::New();
    maurer->SetInput(image);
    maurer->SetSquaredDistance(false);
    maurer->SetUseImageSpacing(true);
    maurer->SetInsideIsPositive(false);
    maurer->Update();

    auto                                  transform = TransformType::New();
    const auto                            tb = pair.Template->GetBounds();
    TransformType::PhysicalDimensionsType dims;
    TransformType::OriginType             tOrigin;
    TransformType::MeshSizeType           mesh;
    for (unsigned a = 0; a < 3; ++a)
    {
      tOrigin[a] = tb[2 * a] - 10.0;
      dims[a] = tb[2 * a + 1] - tb[2 * a] + 20.0;
      mesh[a] = static_cast<unsigned>(meshSize);
    }
    transform->SetTransformDomainOrigin(tOrigin);
    transform->SetTransformDomainPhysicalDimensions(dims);
    transform->SetTransformDomainMeshSize(mesh);
    TransformType::ParametersType initial(transform->GetNumberOfParameters());
    initial.Fill(0.0);
    transform->SetParameters(initial);

    auto metric = itk::EuclideanDistancePointMetric<PointSetType, PointSetType, ImageType>::New();
    metric->SetDistanceMap(maurer->GetOutput());
    auto optimizer = itk::LevenbergMarquardtOptimizer::New();
    optimizer->SetUseCostFunctionGradient(false);
    // Forward differences step √ε = 1 mm: smaller steps stay inside one distance-map voxel and see no change.
    optimizer->SetEpsilonFunction(1.0);
    // "Iterations" count function evaluations, one per parameter per Jacobian: allow about 8 Jacobians.
    optimizer->SetNumberOfIterations(static_cast<unsigned>(8 * (transform->GetNumberOfParameters() + 1)));
    optimizer->SetValueTolerance(1e-5);
    optimizer->SetGradientTolerance(1e-5);
    optimizer->SetEpsilonFunction(1.0);
    auto registration = itk::PointSetToPointSetRegistrationMethod<PointSetType, PointSetType>::New();
    registration->SetFixedPointSet(fixed);
    registration->SetMovingPointSet(moving);
    registration->SetMetric(metric);
    registration->SetOptimizer(optimizer);
    registration->SetTransform(transform);
    registration->SetInitialTransformParameters(initial);
    registration->Update();
    transform->SetParameters(registration->GetLastTransformParameters());
    cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    state.SetIterationTime(Seconds(t0));

    cf::TriangleMesh::PointArrayType Y(pair.Template->GetNumberOfPoints(), 3);
    for (Eigen::Index i = 0; i < Y.rows(); ++i)
    {
      TransformType::InputPointType p;
      for (unsigned a = 0; a < 3; ++a)
        p[a] = pair.Template->GetPoints()(i, a);
      const auto y = transform->TransformPoint(p);
      Y.row(i) << y[0], y[1], y[2];
    }
    // Same accuracy measure as ours; for the open template every vertex counts (ITK's route has no validity).
    Distances(*pair.Subject, Y, std::vector<char>(static_cast<size_t>(Y.rows()), 1), mean, mx);
    parameters = transform->GetNumberOfParameters();
    evaluations = optimizer->GetOptimizer()->get_num_evaluations();
  }
  state.counters["mean_mm"] = mean;
  state.counters["max_mm"] = mx;
  state.counters["parameters"] = parameters;
  state.counters["evaluations"] = evaluations;
  state.counters["process_cpu_s"] = cpu;
}
} // namespace

// range(0): 0 = cranium-like pair, 1 = face-like pair; range(1) for ITK: B-spline mesh size (2 → 375 parameters).
BENCHMARK(BM_OctreeRegistration)->Arg(0)->Arg(1)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ITKPointSetBSplineLM)
  ->Args({ 0, 2 })
  ->Args({ 1, 2 })
  ->UseManualTime()
  ->Iterations(1)
  ->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
