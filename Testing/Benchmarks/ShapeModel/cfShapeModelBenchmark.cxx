// Shape-model benchmarks (issue [4/5]):
// - building a PCA model of 1000 subjects × 10k vertices (Gram matrix, no d×d matrix), with peak memory, beside
//   an Eigen BDCSVD of the same centred data matrix (the peer);
// - one face prediction from a fitted skull with a 100-subject model of template size (3.5k cranium, 1.1k
//   mandible, 5.8k face vertices), beside statismo's route (form Q, QᵀQ + σ²I and solve per skull);
// - the same prediction given the subject's sex, age and BMI (the model conditioned on them, rebuilt for every new
//   subject's values) with 100 faces drawn from the posterior, through the mesh route ReconstructFace uses, beside
//   the skull-only mesh-route prediction without samples (the ratio is what covariates and sampling cost).
// Run: build/benchmarks/cfShapeModelBenchmark (the data are synthetic: low-rank shapes plus noise).

#include "cfFaceCovariateModel.h"
#include "cfFaceFromSkullReconstructor.h"
#include "cfPCAShapeModelEstimator.h"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <memory>
#include <random>
#include <sys/resource.h>

namespace
{
using namespace cf;

double
PeakRSSMegabytes()
{
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0; // kB on Linux
}

/** A grid patch of `points` vertices (topology only matters for the representer). */
TriangleMesh::Pointer
MakePatch(int points, double z)
{
  const int                    nu = static_cast<int>(std::sqrt(static_cast<double>(points)));
  const int                    nv = (points + nu - 1) / nu;
  TriangleMesh::PointArrayType P(nu * nv, 3);
  for (int i = 0; i < nu; ++i)
  {
    for (int j = 0; j < nv; ++j)
    {
      P.row(i * nv + j) << i, j, z + 0.01 * i * j;
    }
  }
  std::vector<std::array<std::int64_t, 3>> tris;
  for (int i = 0; i + 1 < nu; ++i)
  {
    for (int j = 0; j + 1 < nv; ++j)
    {
      const int a = i * nv + j, b = a + 1, c = a + nv, d = c + 1;
      tris.push_back({ a, b, d });
      tris.push_back({ a, d, c });
    }
  }
  TriangleMesh::TriangleArrayType T(static_cast<Eigen::Index>(tris.size()), 3);
  for (size_t f = 0; f < tris.size(); ++f)
  {
    T.row(static_cast<Eigen::Index>(f)) << tris[f][0], tris[f][1], tris[f][2];
  }
  auto m = TriangleMesh::New();
  m->SetPoints(P);
  m->SetTriangles(T);
  return m;
}

/** n subjects: mean + W·z (q factors with decaying scale) + noise, one column each. */
Eigen::MatrixXd
MakeData(const ShapeRepresenter * rep, int n, int q, double noise, unsigned seed)
{
  const Eigen::Index               d = rep->GetDimension();
  std::mt19937_64                  g(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd                  W(d, q), Z(q, n);
  for (Eigen::Index i = 0; i < W.size(); ++i)
  {
    W.data()[i] = normal(g);
  }
  for (int j = 0; j < q; ++j)
  {
    W.col(j) *= 5.0 / (1.0 + j) / std::sqrt(static_cast<double>(d)) * 10.0;
  }
  for (Eigen::Index i = 0; i < Z.size(); ++i)
  {
    Z.data()[i] = normal(g);
  }
  Eigen::MatrixXd X = W * Z;
  for (Eigen::Index i = 0; i < X.size(); ++i)
  {
    X.data()[i] += noise * normal(g);
  }
  Eigen::VectorXd mean(d);
  for (unsigned s = 0; s < rep->GetNumberOfSegments(); ++s)
  {
    const auto & P = rep->GetSegmentMesh(s)->GetPoints();
    for (Eigen::Index i = 0; i < P.rows(); ++i)
    {
      mean.segment<3>(3 * (rep->GetSegmentPointOffset(s) + i)) = P.row(i).transpose();
    }
  }
  X.colwise() += mean;
  return X;
}

struct BuildFixture
{
  ShapeRepresenter::Pointer Representer;
  ShapeSampleSet::Pointer   Samples;
  double                    RSSBeforeBuild{ 0.0 };
  BuildFixture()
  {
    Representer = ShapeRepresenter::New();
    Representer->AddSegment("shape", MakePatch(10000, 0.0));
    Samples = ShapeSampleSet::New();
    Samples->SetRepresenter(Representer);
    Samples->SetData(MakeData(Representer, 1000, 60, 0.1, 1));
    RSSBeforeBuild = PeakRSSMegabytes();
  }
};

BuildFixture &
Build()
{
  static BuildFixture f;
  return f;
}

double g_OurBuildSeconds = 0.0;

void
BM_PCAModel_1000Subjects_10kVertices(benchmark::State & state)
{
  auto & f = Build();
  auto   estimator = PCAShapeModelEstimator::New();
  estimator->SetRetainedVariance(0.95);
  Eigen::Index modes = 0;
  double       seconds = 0.0;
  for (auto _ : state)
  {
    const auto t0 = std::chrono::steady_clock::now();
    auto       model = estimator->Estimate(*f.Samples);
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    modes = model->GetNumberOfModes();
    benchmark::DoNotOptimize(model->GetBasis().data());
  }
  g_OurBuildSeconds = seconds;
  const double dataMB = static_cast<double>(f.Samples->GetData().size()) * 8.0 / 1048576.0;
  const double d = static_cast<double>(f.Samples->GetDimension());
  state.counters["seconds"] = seconds;
  state.counters["modes"] = static_cast<double>(modes);
  state.counters["data_MB"] = dataMB;
  state.counters["peak_RSS_MB"] = PeakRSSMegabytes();
  state.counters["peak_RSS_over_data_MB"] = PeakRSSMegabytes() - f.RSSBeforeBuild;
  state.counters["dxd_matrix_would_be_MB"] = d * d * 8.0 / 1048576.0;
}
BENCHMARK(BM_PCAModel_1000Subjects_10kVertices)->Unit(benchmark::kMillisecond)->Iterations(1);

void
BM_Peer_EigenBDCSVD_SameData(benchmark::State & state)
{
  auto & f = Build();
  double seconds = 0.0;
  for (auto _ : state)
  {
    const auto            t0 = std::chrono::steady_clock::now();
    const Eigen::MatrixXd X = f.Samples->GetData();
    const Eigen::VectorXd mean = X.rowwise().mean();
    // n × d, thin: the right singular vectors are the modes.
    const Eigen::MatrixXd          X0 = (X.colwise() - mean).transpose();
    Eigen::BDCSVD<Eigen::MatrixXd> svd(X0, Eigen::ComputeThinV);
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(svd.singularValues().data());
  }
  state.counters["seconds"] = seconds;
  state.counters["peak_RSS_MB"] = PeakRSSMegabytes();
  state.counters["peer_over_ours"] = g_OurBuildSeconds > 0 ? seconds / g_OurBuildSeconds : 0.0;
}
BENCHMARK(BM_Peer_EigenBDCSVD_SameData)->Unit(benchmark::kMillisecond)->Iterations(1);

struct PredictionFixture
{
  ShapeModel::Pointer                 Model;
  Eigen::MatrixXd                     Subjects;
  FaceFromSkullReconstructor::Pointer Reconstructor;
  double                              SetupSeconds{ 0.0 };
  PredictionFixture()
  {
    auto rep = ShapeRepresenter::New();
    rep->AddSegment("cranium", MakePatch(3500, 0.0));
    rep->AddSegment("mandible", MakePatch(1100, -50.0));
    rep->AddSegment("face", MakePatch(5800, 30.0));
    auto samples = ShapeSampleSet::New();
    samples->SetRepresenter(rep);
    samples->SetData(MakeData(rep, 100, 30, 0.5, 2));
    auto estimator = PCAShapeModelEstimator::New();
    estimator->SetRetainedVariance(1.0);
    Model = estimator->Estimate(*samples);
    Subjects = MakeData(rep, 20, 30, 0.5, 3);
    Reconstructor = FaceFromSkullReconstructor::New();
    Reconstructor->SetModel(Model);
    const auto t0 = std::chrono::steady_clock::now();
    Reconstructor->Predict(Subjects.col(0), ShapeRepresenter::ValidityType::Constant(rep->GetNumberOfPoints(), true));
    SetupSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
};

PredictionFixture &
Prediction()
{
  static PredictionFixture f;
  return f;
}

double g_OurPredictionSeconds = 0.0;

/** One prediction with the uncertainty, with the skull warp (the default; state.range(0) = 1) or without. */
void
BM_FacePrediction_Posterior(benchmark::State & state)
{
  auto &                               f = Prediction();
  const ShapeRepresenter::ValidityType valid =
    ShapeRepresenter::ValidityType::Constant(f.Model->GetRepresenter()->GetNumberOfPoints(), true);
  f.Reconstructor->SetSkullWarp(state.range(0) != 0);
  f.Reconstructor->Predict(f.Subjects.col(0), valid); // the per-mask factorisation, outside the timing
  Eigen::Index j = 0;
  for (auto _ : state)
  {
    auto p = f.Reconstructor->Predict(f.Subjects.col(j++ % f.Subjects.cols()), valid);
    benchmark::DoNotOptimize(p.Shape.data());
  }
  state.SetLabel(state.range(0) != 0 ? "with skull warp" : "without skull warp");
  g_OurPredictionSeconds = 0.0; // set from the timing below
  state.counters["modes"] = static_cast<double>(f.Model->GetNumberOfModes());
  state.counters["setup_seconds_incl_sigma2_LOO"] = f.SetupSeconds;
  state.counters["per_prediction_ms"] = benchmark::Counter(static_cast<double>(state.iterations()) * 1e-3,
                                                           benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_FacePrediction_Posterior)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

void
BM_Peer_StatismoStylePosterior(benchmark::State & state)
{
  // statismo's ComputeCoefficientsForPointIDValues: gather Q = (U·D)_g, M = QᵀQ + σ²I, invert, solve; then the
  // face. Done per skull, as statismo does.
  auto &                f = Prediction();
  const auto *          rep = f.Model->GetRepresenter();
  const Eigen::Index    g = 3 * (rep->GetSegmentNumberOfPoints(0) + rep->GetSegmentNumberOfPoints(1));
  const Eigen::MatrixXd B = f.Model->GetScaledBasis();
  const double          s2 = f.Reconstructor->GetSelectedNoiseVariance();
  Eigen::Index          j = 0;
  for (auto _ : state)
  {
    const Eigen::VectorXd x = f.Subjects.col(j++ % f.Subjects.cols());
    const Eigen::MatrixXd Q = B.topRows(g);
    Eigen::MatrixXd       M = Q.transpose() * Q;
    M.diagonal().array() += s2;
    const Eigen::VectorXd a = M.inverse() * (Q.transpose() * (x.head(g) - f.Model->GetMean().head(g)));
    const Eigen::VectorXd shape = f.Model->GetMean() + B * a;
    benchmark::DoNotOptimize(shape.data());
  }
  state.counters["per_prediction_ms"] = benchmark::Counter(static_cast<double>(state.iterations()) * 1e-3,
                                                           benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Peer_StatismoStylePosterior)->Unit(benchmark::kMillisecond);

/** The prediction model with covariates: each training subject's sex, age and BMI depend on the shape factors. */
struct CovariateFixture
{
  FaceCovariateModel                              Covariates;
  std::vector<FaceCovariateValues>                SubjectCovariates; // of the test subjects
  std::vector<std::vector<TriangleMesh::Pointer>> SubjectMeshes;
  CovariateFixture()
  {
    auto &                           f = Prediction();
    const Eigen::MatrixXd            Y = f.Model->GetTrainingCoordinates();
    std::mt19937_64                  g(4);
    std::normal_distribution<double> normal(0.0, 1.0);
    auto                             draw = [&](double a, double b, double c) {
      FaceCovariateValues v;
      v.Set(FaceCovariate::Sex, a >= 0.0 ? 1.0 : -1.0, "benchmark");
      v.Set(FaceCovariate::Age, std::clamp(45.0 + 10.0 * b + 5.0 * normal(g), 18.0, 90.0), "benchmark");
      v.Set(FaceCovariate::BodyMassIndex, std::clamp(25.0 + 3.0 * c + 2.0 * normal(g), 15.0, 45.0), "benchmark");
      return v;
    };
    std::vector<FaceCovariateValues> training;
    for (Eigen::Index i = 0; i < Y.cols(); ++i)
    {
      training.push_back(
        draw(Y(0, i), Y(1, i) / std::sqrt(f.Model->GetVariance()[1]), Y(2, i) / std::sqrt(f.Model->GetVariance()[2])));
    }
    Covariates = FaceCovariateModel::Estimate(*f.Model, training);
    for (Eigen::Index j = 0; j < f.Subjects.cols(); ++j)
    {
      SubjectCovariates.push_back(draw(normal(g), normal(g), normal(g)));
      SubjectMeshes.push_back(f.Model->VectorToMeshes(f.Subjects.col(j)));
    }
  }
};

/** CPU seconds of the whole process (every thread). */
double
ProcessCPUSeconds()
{
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
}

/** Through Update() as ReconstructFace: a new subject each iteration, with or without its covariates, `samples`
 * faces drawn. `cold`: a new reconstructor each time, as one ReconstructFace run (the model's factorisations, and
 * with covariates the conditional model, are made for it); else one reconstructor that keeps them. */
void
MeshRoutePrediction(benchmark::State & state, bool covariates, unsigned samples, bool cold)
{
  auto &                              f = Prediction();
  static CovariateFixture             c;
  FaceFromSkullReconstructor::Pointer r;
  const auto                          make = [&]() {
    r = FaceFromSkullReconstructor::New();
    r->SetModel(f.Model);
    r->SetCovariateModel(c.Covariates);
    r->SetNumberOfSamples(samples);
    r->SetNoiseVarianceSelection(FaceFromSkullReconstructor::NoiseVarianceSelectionType::Fixed);
    r->SetNoiseVariance(f.Reconstructor->GetSelectedNoiseVariance());
  };
  make();
  size_t       j = 0;
  const double cpu0 = ProcessCPUSeconds();
  for (auto _ : state)
  {
    if (cold)
    {
      make();
    }
    const size_t k = j++ % c.SubjectMeshes.size();
    r->SetSegmentInput("cranium", c.SubjectMeshes[k][0]);
    r->SetSegmentInput("mandible", c.SubjectMeshes[k][1]);
    r->SetCovariates(covariates ? c.SubjectCovariates[k] : FaceCovariateValues());
    r->Update();
    benchmark::DoNotOptimize(r->GetOutput()->GetPoints().data());
  }
  // The products run on ITK's thread pool: the process's CPU time (all threads) beside the wall time.
  state.counters["process_cpu_ms"] = 1e3 * (ProcessCPUSeconds() - cpu0) / static_cast<double>(state.iterations());
}

/** The skull-only prediction's CPU time per iteration, cold (0) and warm (1), for the ratios below. */
double g_SkullOnlySeconds[2] = { 0.0, 0.0 };

/** state.range(0): 1 = cold (a new reconstructor per prediction, as a ReconstructFace run), 0 = warm. */
void
BM_FacePrediction_MeshRoute_SkullOnly(benchmark::State & state)
{
  const double t0 = ProcessCPUSeconds();
  MeshRoutePrediction(state, false, 0, state.range(0) != 0);
  g_SkullOnlySeconds[state.range(0) != 0 ? 0 : 1] =
    (ProcessCPUSeconds() - t0) / static_cast<double>(state.iterations());
  state.SetLabel(state.range(0) != 0 ? "cold" : "warm");
}
BENCHMARK(BM_FacePrediction_MeshRoute_SkullOnly)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

void
BM_FacePrediction_MeshRoute_Covariates_100Samples(benchmark::State & state)
{
  const double t0 = ProcessCPUSeconds();
  MeshRoutePrediction(state, true, 100, state.range(0) != 0);
  const double seconds = (ProcessCPUSeconds() - t0) / static_cast<double>(state.iterations());
  const double base = g_SkullOnlySeconds[state.range(0) != 0 ? 0 : 1];
  if (base > 0.0)
  {
    state.counters["ratio_to_skull_only_cpu"] = seconds / base;
  }
  state.SetLabel(state.range(0) != 0 ? "cold" : "warm");
}
BENCHMARK(BM_FacePrediction_MeshRoute_Covariates_100Samples)
  ->Arg(1)
  ->Arg(0)
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime();
/** The machine's cost of memory touched for the first time (pages fresh from the system: a 100 MB block is always
 * mapped anew), one byte per 4 KiB page; state.range(0) = 1: the same block written again instead. What bounds the
 * cold prediction above (Modules/Prediction/README.md). */
void
BM_Machine_Touch100MB(benchmark::State & state)
{
  const size_t            bytes = size_t{ 100 } << 20;
  std::unique_ptr<char[]> kept(state.range(0) != 0 ? new char[bytes] : nullptr);
  for (auto _ : state)
  {
    std::unique_ptr<char[]> fresh(kept ? nullptr : new char[bytes]);
    char *                  p = kept ? kept.get() : fresh.get();
    for (size_t i = 0; i < bytes; i += 4096)
    {
      p[i] = 1;
    }
    benchmark::DoNotOptimize(p);
    benchmark::ClobberMemory();
  }
  state.SetLabel(state.range(0) != 0 ? "written again" : "first touch");
  state.counters["time_per_MB"] = benchmark::Counter(static_cast<double>(state.iterations()) * 100.0,
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Machine_Touch100MB)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
} // namespace

BENCHMARK_MAIN();
