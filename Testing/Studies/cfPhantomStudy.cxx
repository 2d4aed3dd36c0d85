// The phantom study: the method's accuracy measured against the phantom's ground truth, the tables of
// Documentation/Results.md (issue 4's Table 1 and partial scans, issue 5's face-prediction tables).
//
//   cfPhantomStudy <output folder> [--subjects N] [--seed S] [--threads T] [--sizes 9,30,100] [--stages
//   fit,predict,partial] [--leaveOut L] (the other options: the usage it prints)
//
// fit:      N phantom CTs (1 mm, default scanner noise 20 HU) → CraniofacialTemplateFittingFilter, with and without the
//           subject's landmarks, and (partial) with the vault cut 30 mm above nasion. Each fitted subject is kept in
//           <out>/fits-<variant>/subject_xxxxx/ (the cohort layout BuildCraniofacialModel reads) with metrics.csv;
//           a rerun reuses them, so an interrupted study resumes.
// predict:  leave-one-out face prediction at each size (first n subjects fitted with landmarks): least squares
//           (the paper) and the posterior, errors against the TRUE face, per region, beside the oracle's.
// partial:  half the subjects without vault: the missing-data (PPCA) model against the minimal fitting volume.
// Writes <out>/*.csv and <out>/results.md.
#include "cfTriangleMesh.h" // first: the system Eigen before any ITK header

#include "cfCraniofacialModelBuilder.h"
#include "cfCraniofacialTemplateFittingFilter.h"
#include "cfParallelFor.h"
#include "cfFaceFromSkullReconstructor.h"
#include "cfGeneralizedProcrustesFilter.h"
#include "cfHeadPhantomCohortWriter.h"
#include "cfHeadPhantomGroundTruth.h"
#include "cfHeadPhantomImageSource.h"
#include "cfHeadPhantomOracle.h"
#include "cfMeshIO.h"
#include "cfMeshMeasures.h"
#include "cfPCAShapeModelEstimator.h"
#include "cfSampleStatistics.h"
#include "cfSVGPlot.h"
#include "cfShapeModelEvaluation.h"
#include "cfSkullWarpSettings.h"

#include "itkMultiThreaderBase.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <optional>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

namespace
{
using cf::test::Mean;
using cf::test::Quantile;
namespace fs = std::filesystem;
using ImageType = itk::Image<short, 3>;
using Clock = std::chrono::steady_clock;
constexpr unsigned P = cf::NumberOfCraniofacialParts;
const char *       kPart[P] = { "cranium", "mandible", "face" };

struct Options
{
  fs::path              Out;
  unsigned              Subjects{ 20 };
  std::uint64_t         Seed{ 1 };
  unsigned              Threads{ 2 };
  std::vector<unsigned> Sizes{ 9, 30, 100 };
  std::string           Stages{ "fit,predict,partial" };
  bool                  CompareLandmarks{ true }; ///< also fit without landmarks (Table 1's second column)
  double                NoiseVariance{ -1.0 };    ///< --noiseVariance: a fixed σ² for the posterior (< 0: calibrated)
  unsigned              Modes{ 0 };               ///< --modes: models with this many modes (0: all)
  bool GroundTruthTraining{ false }; ///< --groundTruthTraining 1: predict from the true meshes (the model's limit)
  /** The posterior's skull warp: --skullWarpPoints (ControlPoints; 0: without it), --skullWarpSmoothing (mm). */
  cf::SkullWarpSettings SkullWarp;
  bool CompareWithoutWarp{ true }; ///< --compareWithoutWarp 0|1: also the posterior without the skull warp
  bool Covariates{ true };         ///< --covariates 0|1: the posterior given sex, age and BMI (the covariate table)
  cf::FaceCovariateDesign CovariateDesign; ///< --covariateNoiseVariance ν, --covariateDegree
  /** --leaveOut L: the leave-one-out folds of the prediction tables leave out only the first L subjects of each
   * cohort (each model still from the n − 1 others); 0: all n. An estimate of the full mean at L/n of the cost. */
  unsigned LeaveOut{ 0 };
  /** --faceStartsFromBones 0|1: the face's fit from the template carried by the bones' fits, or from the cranium's
   * pose; unset: the fitting filter's default. */
  std::optional<bool> FaceStartsFromBones;
  unsigned
  FoldsOf(size_t n) const
  {
    return LeaveOut > 0 && LeaveOut < n ? LeaveOut : static_cast<unsigned>(n);
  }
  bool
  Stage(const std::string & s) const
  {
    return ("," + Stages + ",").find("," + s + ",") != std::string::npos;
  }
};

double
Seconds(Clock::time_point t0)
{
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string
SubjectName(unsigned i)
{
  std::ostringstream s;
  s << "subject_" << std::setw(5) << std::setfill('0') << i;
  return s.str();
}

/** The vault cut of the partial-scan variant: 30 mm above nasion (the level of the orbits' roofs). */
double
VaultCutHeight(const cf::HeadPhantomGroundTruth & truth)
{
  return truth.GetLandmark("nasion").Position[2] + 30.0;
}

cf::LandmarkList
Landmarks(const cf::HeadPhantomGroundTruth & truth, double maximumHeight)
{
  cf::LandmarkList l;
  for (const auto & m : truth.Landmarks)
  {
    if (m.Position[2] < maximumHeight - 2.0) // a user marks only what the scan shows
    {
      l.push_back(cf::Landmark{ m.Label, m.Position });
    }
  }
  return l;
}

const cf::TriangleMesh *
TruthMesh(const cf::HeadPhantomGroundTruth & t, unsigned p)
{
  return p == 0   ? t.CraniumTemplate.GetPointer()
         : p == 1 ? t.MandibleTemplate.GetPointer()
                  : t.FaceTemplate.GetPointer();
}


// ---------------------------------------------------------------------------------------------------------------
// Stage "fit"

enum class Variant
{
  Landmarks,
  NoLandmarks,
  PartialScan
};
const char *
VariantName(Variant v)
{
  return v == Variant::Landmarks ? "landmarks" : v == Variant::NoLandmarks ? "nolandmarks" : "vault";
}

/** Column names of a subject's metrics.csv (one row). */
std::vector<std::string>
MetricNames()
{
  std::vector<std::string> n{ "subject", "render_s", "surfaces_s" };
  for (const char * p : kPart)
  {
    for (const char * m : { "fit_s",
                            "dist_mean",
                            "dist_p99",
                            "dist_max",
                            "corr_mean",
                            "corr_p95",
                            "corr_max",
                            "valid_fraction",
                            "min_jacobian",
                            "landmarks",
                            "covered_corr_mean",
                            "covered_dist_mean",
                            "covered_dist_max",
                            "uncovered_flagged" })
    {
      n.push_back(std::string(p) + "_" + m);
    }
  }
  return n;
}

/** Fits one subject and writes its folder atomically; returns the metrics row. */
std::vector<double>
FitSubject(const Options & o, Variant v, unsigned index, const cf::CraniofacialTemplates & templates,
           const fs::path & folder)
{
  auto       source = cf::HeadPhantomImageSource::New();
  const auto t0 = Clock::now();
  source->SetSeed(o.Seed);
  source->SetSubjectIndex(index);
  source->SetNoiseSigma(20.0);
  const auto   truth = cf::HeadPhantomGroundTruth::Compute(source->MakeSubject(), false);
  const double cut = v == Variant::PartialScan ? VaultCutHeight(truth) : std::numeric_limits<double>::infinity();
  if (v == Variant::PartialScan)
  {
    source->SetVaultCutHeight(cut);
  }
  source->Update();
  const double render = Seconds(t0);

  auto fitter = cf::CraniofacialTemplateFittingFilter<ImageType>::New();
  fitter->SetInput(source->GetOutput());
  fitter->SetInputName(SubjectName(index));
  fitter->SetTemplates(templates);
  fitter->SetNumberOfThreads(1);
  fitter->GetSurfacesFilter()->SetSkinThreshold(-400.0); // the phantom skin's iso-value
  if (o.FaceStartsFromBones)
  {
    fitter->SetFaceStartsFromBones(*o.FaceStartsFromBones);
  }
  if (v != Variant::NoLandmarks)
  {
    fitter->SetSubjectLandmarks(Landmarks(truth, cut));
  }
  fitter->Update();

  std::vector<double> row{ static_cast<double>(index), render, fitter->GetSurfaceSeconds() };
  const fs::path      partial = folder.parent_path() / ("." + folder.filename().string() + ".partial");
  fs::remove_all(partial);
  fs::create_directories(partial);
  for (unsigned p = 0; p < P; ++p)
  {
    const auto               part = static_cast<cf::CraniofacialPart>(p);
    const cf::TriangleMesh * fit = fitter->GetOutput(part);
    const cf::TriangleMesh * gt = TruthMesh(truth, p);
    const auto &             valid = fit->GetPointData("Valid");
    const auto &             dist = fit->GetPointData("Distance");
    std::vector<double>      corr, coveredCorr, coveredDist;
    long                     uncovered = 0, uncoveredFlagged = 0;
    for (Eigen::Index i = 0; i < fit->GetNumberOfPoints(); ++i)
    {
      const double z = gt->GetPoints()(i, 2);
      const bool   isValid = valid(i, 0) > 0.5;
      if (z > cut + 2.0) // the anatomy here was not scanned
      {
        ++uncovered;
        uncoveredFlagged += isValid ? 0 : 1;
      }
      if (!isValid)
      {
        continue;
      }
      const double e = (fit->GetPoints().row(i) - gt->GetPoints().row(i)).norm();
      corr.push_back(e);
      if (z < cut - 5.0) // well inside the scanned part
      {
        coveredCorr.push_back(e);
        coveredDist.push_back(dist(i, 0));
      }
    }
    const auto & s = fitter->GetSummary(part);
    const double n = static_cast<double>(fit->GetNumberOfPoints());
    for (double x : { s.Seconds,
                      s.TemplateToSubjectMean,
                      s.TemplateToSubjectP99,
                      s.TemplateToSubjectMax,
                      Mean(corr),
                      Quantile(corr, 0.95),
                      corr.empty() ? 0.0 : *std::max_element(corr.begin(), corr.end()),
                      static_cast<double>(corr.size()) / n,
                      s.MinimumJacobianDeterminant,
                      static_cast<double>(s.MatchedLandmarks),
                      Mean(coveredCorr),
                      Mean(coveredDist),
                      coveredDist.empty() ? 0.0 : *std::max_element(coveredDist.begin(), coveredDist.end()),
                      uncovered ? static_cast<double>(uncoveredFlagged) / static_cast<double>(uncovered) : 1.0 })
    {
      row.push_back(x);
    }
    cf::WriteMesh(fit, (partial / (std::string(kPart[p]) + ".vtk")).string());
  }
  std::ofstream csv(partial / "metrics.csv");
  const auto    names = MetricNames();
  for (size_t k = 0; k < names.size(); ++k)
  {
    csv << names[k] << (k + 1 < names.size() ? "," : "\n");
  }
  csv << std::setprecision(10);
  for (size_t k = 0; k < row.size(); ++k)
  {
    csv << row[k] << (k + 1 < row.size() ? "," : "\n");
  }
  csv.close();
  fs::remove_all(folder);
  fs::rename(partial, folder);
  return row;
}

std::vector<double>
ReadMetrics(const fs::path & folder)
{
  std::ifstream in(folder / "metrics.csv");
  std::string   header, line;
  std::getline(in, header);
  std::getline(in, line);
  std::vector<double> row;
  std::stringstream   ss(line);
  for (std::string cell; std::getline(ss, cell, ',');)
  {
    row.push_back(std::stod(cell));
  }
  if (row.size() != MetricNames().size())
  {
    throw std::runtime_error((folder / "metrics.csv").string() + ": malformed (delete the folder to refit)");
  }
  return row;
}

size_t
Column(const std::string & name);

/** Fits subjects 0..n-1 of a variant (reusing complete folders), in parallel over subjects. */
std::vector<std::vector<double>>
FitCohort(const Options & o, Variant v, unsigned n, const cf::CraniofacialTemplates & templates)
{
  const fs::path dir = o.Out / (std::string("fits-") + VariantName(v));
  fs::create_directories(dir);
  std::vector<std::vector<double>> rows(n);
  unsigned                         done = 0, reused = 0; // under `print`
  std::mutex                       print;
  const auto                       t0 = Clock::now();
  cf::RunJobsOnWorkerThreads(n, o.Threads, [&](size_t i) {
    const auto     index = static_cast<unsigned>(i);
    const fs::path folder = dir / SubjectName(index);
    const bool     reuse = fs::exists(folder / "metrics.csv");
    try
    {
      rows[i] = reuse ? ReadMetrics(folder) : FitSubject(o, v, index, templates, folder);
    }
    catch (const std::exception & e)
    {
      throw std::runtime_error(SubjectName(index) + ": " + e.what());
    }
    std::lock_guard<std::mutex> lock(print);
    ++done;
    if (reuse)
    {
      ++reused;
      return;
    }
    const double       elapsed = Seconds(t0);
    std::ostringstream line; // not on std::cout directly: its formatting state must not change
    line << "[fit " << VariantName(v) << "] " << done << "/" << n << " " << SubjectName(index) << "  face corr "
         << std::fixed << std::setprecision(2) << rows[i][Column("face_corr_mean")] << " mm  elapsed "
         << std::setprecision(0) << elapsed << " s  ETA " << elapsed / (done - reused) * (n - done) << " s";
    std::cout << line.str() << std::endl;
  });
  if (reused > 0)
  {
    std::cout << "[fit " << VariantName(v) << "] " << reused << " of " << n << " subjects reused from " << dir.string()
              << std::endl;
  }
  return rows;
}

size_t
Column(const std::string & name)
{
  const auto names = MetricNames();
  return static_cast<size_t>(std::find(names.begin(), names.end(), name) - names.begin());
}

/** Mean over subjects of a column (or the maximum for "max" columns). */
double
Aggregate(const std::vector<std::vector<double>> & rows, const std::string & name, bool maximum = false)
{
  std::vector<double> v;
  for (const auto & r : rows)
  {
    v.push_back(r[Column(name)]);
  }
  return maximum ? *std::max_element(v.begin(), v.end()) : Mean(v);
}

double
Minimum(const std::vector<std::vector<double>> & rows, const std::string & name)
{
  double m = std::numeric_limits<double>::infinity();
  for (const auto & r : rows)
  {
    m = std::min(m, r[Column(name)]);
  }
  return m;
}

void
WriteRegistrationTables(const Options & o, std::ostream & md, const std::vector<std::vector<double>> & lm,
                        const std::vector<std::vector<double>> & nolm)
{
  std::ofstream csv(o.Out / "registration_table.csv");
  csv << "landmarks,part,dist_mean,dist_p99_mean,dist_max,corr_mean,corr_p95_mean,corr_max,valid_fraction,"
         "min_jacobian,fit_seconds\n";
  const double paper[P][2] = { { 4, 36 }, { 2, 8 }, { 1, 5 } };
  const double target[P] = { 1.5, 1.5, 1.0 };
  md << "## Template fitting (paper Table 1)\n\n"
     << lm.size() << " phantom subjects (seed " << o.Seed
     << "), CT at 1 mm with 20 HU noise, templates fitted onto the surfaces CraniofacialSurfaces extracts (not onto "
        "the ground truth). Distance: template vertex → subject surface (valid vertices; mean over subjects of each "
        "subject's mean and 99th percentile, maximum over all). Correspondence: fitted vertex → ground-truth "
        "position of the same anatomical point. Paper: mean / max distance on 9 CT subjects.\n\n"
     << "| part | landmarks | distance mean | p99 | max | correspondence mean | p95 | max | valid | min det J | "
        "paper mean / max | targets |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  md << std::fixed << std::setprecision(2);
  for (unsigned p = 0; p < P; ++p)
  {
    for (int withLandmarks = 1; withLandmarks >= 0; --withLandmarks)
    {
      const auto &      rows = withLandmarks ? lm : nolm;
      const std::string c = kPart[p];
      if (rows.empty())
      {
        continue;
      }
      const double v[] = { Aggregate(rows, c + "_dist_mean"),      Aggregate(rows, c + "_dist_p99"),
                           Aggregate(rows, c + "_dist_max", true), Aggregate(rows, c + "_corr_mean"),
                           Aggregate(rows, c + "_corr_p95"),       Aggregate(rows, c + "_corr_max", true),
                           Aggregate(rows, c + "_valid_fraction"), Minimum(rows, c + "_min_jacobian"),
                           Aggregate(rows, c + "_fit_s") };
      csv << (withLandmarks ? "yes" : "no") << "," << c;
      for (double x : v)
      {
        csv << "," << x;
      }
      csv << "\n";
      md << "| " << c << " | " << (withLandmarks ? "yes" : "no") << " | " << v[0] << " | " << v[1] << " | " << v[2]
         << " | " << v[3] << " | " << v[4] << " | " << v[5] << " | " << std::setprecision(3) << v[6] << " | " << v[7]
         << std::setprecision(2) << " | " << paper[p][0] << " / " << paper[p][1]
         << " | ≤0.3 / p99 ≤1.5 / max ≤3; corr ≤" << target[p] << " |\n";
    }
  }
  md << "\nFit time per subject (s, one thread each, " << o.Threads << " subjects at a time): surfaces "
     << Aggregate(lm, "surfaces_s") << ", cranium " << Aggregate(lm, "cranium_fit_s") << ", mandible "
     << Aggregate(lm, "mandible_fit_s") << ", face " << Aggregate(lm, "face_fit_s") << "; rendering the CT "
     << Aggregate(lm, "render_s") << ".\n\n"
     << std::defaultfloat;
}

void
WritePartialScanTable(const Options & o, std::ostream & md, const std::vector<std::vector<double>> & vault)
{
  std::ofstream csv(o.Out / "partial_scan_table.csv");
  csv << "part,covered_dist_mean,covered_dist_max,covered_corr_mean,uncovered_flagged_fraction,valid_fraction\n";
  md << "## Partial scans: vault cut 30 mm above nasion\n\n"
     << vault.size()
     << " subjects, same CTs with nothing scanned above the cut; landmarks below the cut only. Covered: template "
        "vertices whose true position is more than 5 mm below the cut. Uncovered: true position more than 2 mm above "
        "it; flagged = marked invalid by the fit (not dragged onto the cut).\n\n"
     << "| part | covered: distance mean | max | correspondence mean | uncovered flagged | valid |\n"
     << "|---|---|---|---|---|---|\n"
     << std::fixed << std::setprecision(2);
  for (unsigned p = 0; p < P; ++p)
  {
    const std::string c = kPart[p];
    const double      v[] = { Aggregate(vault, c + "_covered_dist_mean"),
                              Aggregate(vault, c + "_covered_dist_max", true),
                              Aggregate(vault, c + "_covered_corr_mean"),
                              Aggregate(vault, c + "_uncovered_flagged"),
                              Aggregate(vault, c + "_valid_fraction") };
    csv << c << "," << v[0] << "," << v[1] << "," << v[2] << "," << v[3] << "," << v[4] << "\n";
    md << "| " << c << " | " << v[0] << " | " << v[1] << " | " << v[2] << " | " << std::setprecision(3) << v[3] << " | "
       << v[4] << std::setprecision(2) << " |\n";
  }
  md << "\n" << std::defaultfloat;
}

// ---------------------------------------------------------------------------------------------------------------
// Stage "predict"

struct Subject
{
  std::array<cf::TriangleMesh::Pointer, P> Fit;
  cf::TriangleMesh::Pointer                TrueFace;
  cf::HeadPhantomOracle::Result            Oracle;
  double                                   OracleGivenCovariates{ 0 }; ///< E[face | skull, sex, age, BMI], mean error
  cf::FaceCovariateValues                  Covariates;                 ///< sex (as recorded: male / female), age, BMI
};

std::vector<Subject>
LoadSubjects(const Options & o, const std::vector<std::pair<Variant, unsigned>> & which)
{
  std::vector<Subject> s(which.size());
  cf::RunJobsOnWorkerThreads(which.size(), o.Threads, [&](size_t k) {
    const fs::path folder = o.Out / (std::string("fits-") + VariantName(which[k].first)) / SubjectName(which[k].second);
    for (unsigned p = 0; p < P && !o.GroundTruthTraining; ++p)
    {
      s[k].Fit[p] = cf::ReadMesh((folder / (std::string(kPart[p]) + ".vtk")).string());
    }
    const cf::HeadPhantomSubject subject(o.Seed, which[k].second);
    const auto                   truth = cf::HeadPhantomGroundTruth::Compute(subject, false);
    s[k].TrueFace = truth.FaceTemplate;
    if (o.GroundTruthTraining)
    {
      // The model's own limit: the subjects' true template-resolution meshes in place of the fitted ones.
      s[k].Fit = { truth.CraniumTemplate, truth.MandibleTemplate, truth.FaceTemplate };
    }
    s[k].Oracle = cf::HeadPhantomOracle::Estimate(subject);
    s[k].Covariates.Set(cf::FaceCovariate::Sex, subject.IsMale() ? 1.0 : -1.0, SubjectName(which[k].second));
    s[k].Covariates.Set(cf::FaceCovariate::Age, subject.GetAge(), SubjectName(which[k].second));
    s[k].Covariates.Set(cf::FaceCovariate::BodyMassIndex, subject.GetBodyMassIndex(), SubjectName(which[k].second));
    s[k].OracleGivenCovariates =
      cf::HeadPhantomOracle::Estimate(subject, 32, 0, cf::HeadPhantomOracle::Conditioning::SkullSexAgeBodyMassIndex)
        .MeanError;
    if (s[k].TrueFace->GetNumberOfPoints() != s[k].Fit[2]->GetNumberOfPoints())
    {
      throw std::runtime_error(folder.string() + ": fitted with other templates than this phantom's (" +
                               std::to_string(s[k].Fit[2]->GetNumberOfPoints()) + " face vertices, not " +
                               std::to_string(s[k].TrueFace->GetNumberOfPoints()) + "); delete the study folder");
    }
  });
  return s;
}

cf::ShapeRepresenter::Pointer
MakeRepresenter(const cf::CraniofacialTemplates & templates)
{
  auto r = cf::ShapeRepresenter::New();
  for (unsigned p = 0; p < P; ++p)
  {
    auto mesh = cf::TriangleMesh::New();
    mesh->Graft(templates.Meshes[p]);
    if (mesh->HasPointData("region") && !mesh->HasPointData(cf::ShapeRepresenter::RegionArrayName))
    {
      auto copy = cf::TriangleMesh::New();
      copy->SetPoints(mesh->GetPoints());
      copy->SetTriangles(mesh->GetTriangles());
      copy->SetPointData(cf::ShapeRepresenter::RegionArrayName, mesh->GetPointData("region"), true);
      mesh = copy;
    }
    r->AddSegment(kPart[p], mesh);
  }
  return r;
}

struct FoldResult
{
  std::array<double, cf::NumberOfFaceRegions> RegionSum{};
  std::array<long, cf::NumberOfFaceRegions>   RegionCount{};
  double                                      MeanError{ 0 }, MeanErrorVsFit{ 0 }, Within2Sd{ -1 }, MeanStd{ 0 };
  Eigen::VectorXd           VertexError; ///< per face-template vertex, NaN where the model has no point
  cf::TriangleMesh::Pointer Face;        ///< the predicted face (model points)
};

/** One row of the prediction table: the method and, for the posterior, whether it uses the skull warp. */
struct Predictor
{
  std::string                                Name;
  cf::FaceFromSkullReconstructor::MethodType Method;
  bool                                       SkullWarp;
  std::vector<std::string>                   Covariates{}; ///< what the prediction is given besides the skull
};

/** The skull warp of a predictor's predictions: the study's settings, on when the predictor and the settings use it. */
cf::SkullWarpSettings
SkullWarpOf(const Options & o, bool predictorWarp)
{
  cf::SkullWarpSettings warp = o.SkullWarp;
  warp.Enabled = predictorWarp && o.SkullWarp.ControlPoints > 0;
  return warp;
}

/** A model (Procrustes on the skull, PCA) from the subjects for which `use` is true, as BuildCraniofacialModel
 * builds it; `calibrate`: with its cross-validated face-prediction calibration (σ² of the posterior and the
 * uncertainty scale, FacePredictionCalibrator, for predictions with or without the skull warp). */
cf::CraniofacialModelResult
TrainModel(const Options & o, const std::vector<Subject> & subjects, const std::vector<char> & use,
           const cf::ShapeRepresenter * representer, cf::PCAShapeModelEstimator::MissingDataMethodType missing,
           bool calibrate, bool skullWarp, const std::vector<std::string> & covariates = {})
{
  auto samples = cf::ShapeSampleSet::New();
  samples->SetRepresenter(representer);
  std::vector<cf::FaceCovariateValues> values;
  for (size_t k = 0; k < subjects.size(); ++k)
  {
    if (use[k])
    {
      samples->AddSubject(SubjectName(static_cast<unsigned>(k)),
                          { subjects[k].Fit[0], subjects[k].Fit[1], subjects[k].Fit[2] });
      values.push_back(subjects[k].Covariates.Restricted(covariates));
    }
  }
  cf::CraniofacialModelOptions options;
  options.PPCA = missing == cf::PCAShapeModelEstimator::MissingDataMethodType::PPCA;
  options.NumberOfModes = o.Modes;
  options.CalibrationFolds = calibrate ? 5 : 0;
  options.SkullWarp = SkullWarpOf(o, skullWarp);
  options.CovariateDesign = o.CovariateDesign;
  return cf::BuildCraniofacialShapeModel(
    samples, covariates.empty() ? std::vector<cf::FaceCovariateValues>() : values, options);
}

/** The face of `subject` predicted from its fitted skull, in its frame. σ² < 0: the reconstructor's default (the
 * model's calibration). */
cf::TriangleMesh::Pointer
PredictFace(const Options & o, const cf::CraniofacialModelResult & model, const Subject & subject,
            const Predictor & predictor)
{
  auto reconstructor = cf::FaceFromSkullReconstructor::New();
  reconstructor->SetModel(model.Model);
  reconstructor->SetCalibrations(model.Calibrations);
  reconstructor->SetCovariateModel(model.Covariates);
  reconstructor->SetCovariates(subject.Covariates.Restricted(predictor.Covariates));
  reconstructor->SetSegmentInput("cranium", subject.Fit[0]);
  reconstructor->SetSegmentInput("mandible", subject.Fit[1]);
  reconstructor->SetKnownSegments({ "cranium", "mandible" });
  reconstructor->SetTargetSegment("face");
  reconstructor->SetMethod(predictor.Method);
  reconstructor->SetSkullWarp(SkullWarpOf(o, predictor.SkullWarp));
  if (o.NoiseVariance >= 0)
  {
    reconstructor->SetNoiseVarianceSelection(cf::FaceFromSkullReconstructor::NoiseVarianceSelectionType::Fixed);
    reconstructor->SetNoiseVariance(o.NoiseVariance);
  }
  reconstructor->Update();
  auto face = cf::TriangleMesh::New();
  face->Graft(reconstructor->GetOutput());
  return face;
}

/** The covariates a group of predictors is given between them (the model of their fold is built with all of them
 * and calibrated for each one's knowledge, as BuildCraniofacialModel does). */
std::vector<std::string>
CovariatesOf(const std::vector<Predictor> & predictors)
{
  std::vector<std::string> all;
  for (const auto & p : predictors)
  {
    for (const auto & c : p.Covariates)
    {
      if (std::find(all.begin(), all.end(), c) == all.end())
      {
        all.push_back(c);
      }
    }
  }
  return all;
}

/** The face of `subjects[left]` predicted by `predictor` with `trained` (built without it), against its truth. */
FoldResult
EvaluateLeftOut(const Options & o, const std::vector<Subject> & subjects, size_t left,
                const cf::ShapeRepresenter * representer, const Predictor & predictor,
                const cf::CraniofacialModelResult & trained)
{
  const cf::ShapeModel *   model = trained.Model;
  const auto               reconstructed = PredictFace(o, trained, subjects[left], predictor);
  const cf::TriangleMesh * face = reconstructed;
  // A minimal-fitting-volume model keeps only the face vertices valid in every training subject: the predicted
  // face then has fewer vertices, point k being template vertex ids[k].
  const auto & ids = model->GetRepresenter()->GetSegmentTemplatePointIds(2);
  auto         templateId = [&ids](Eigen::Index k) { return ids.empty() ? k : static_cast<Eigen::Index>(ids[k]); };
  const cf::TriangleMesh & truth = *subjects[left].TrueFace;
  const cf::TriangleMesh & fitted = *subjects[left].Fit[2];
  const auto &             region =
    representer->GetSegmentMesh(2)->GetPointData(cf::ShapeRepresenter::RegionArrayName); // template's
  const bool hasStd = face->HasPointData(cf::FaceFromSkullReconstructor::PredictedStdArrayName);
  // Vertex normals of the true face, for the calibration of the normal-direction standard deviation.
  const Eigen::MatrixXd normals = cf::ComputeVertexNormals(truth);
  FoldResult            r;
  r.VertexError = Eigen::VectorXd::Constant(truth.GetNumberOfPoints(), std::numeric_limits<double>::quiet_NaN());
  r.Face = cf::TriangleMesh::New();
  r.Face->Graft(face);
  long   within = 0;
  double sum = 0, sumFit = 0, sumStd = 0;
  for (Eigen::Index k = 0; k < face->GetNumberOfPoints(); ++k)
  {
    const Eigen::Index    i = templateId(k);
    const Eigen::Vector3d d = face->GetPoints().row(k) - truth.GetPoints().row(i);
    const double          e = d.norm();
    r.VertexError[i] = e;
    sum += e;
    sumFit += (face->GetPoints().row(k) - fitted.GetPoints().row(i)).norm();
    const int g = std::clamp(static_cast<int>(region(i, 0)), 0, cf::NumberOfFaceRegions - 1);
    r.RegionSum[g] += e;
    ++r.RegionCount[g];
    if (hasStd)
    {
      const double sd = face->GetPointData(cf::FaceFromSkullReconstructor::PredictedStdArrayName)(k, 0);
      const double en = std::abs(d.dot(normals.row(i).normalized()));
      within += en <= 2.0 * sd ? 1 : 0;
      sumStd += sd;
    }
  }
  Eigen::VectorXd pointError(face->GetNumberOfPoints());
  for (Eigen::Index k = 0; k < face->GetNumberOfPoints(); ++k)
  {
    pointError[k] = r.VertexError[templateId(k)];
  }
  r.Face->SetPointData("Error", pointError); // mm to the true face, for the pictures
  const double n = static_cast<double>(face->GetNumberOfPoints());
  r.MeanError = sum / n;
  r.MeanErrorVsFit = sumFit / n;
  if (hasStd)
  {
    r.Within2Sd = static_cast<double>(within) / n;
    r.MeanStd = sumStd / n;
  }
  return r;
}

struct LOOSummary
{
  double                                      Mean{ 0 }, MeanVsFit{ 0 }, Within2Sd{ 0 }, MeanStd{ 0 }, Oracle{ 0 };
  double                                      OracleGivenCovariates{ 0 };
  std::array<double, cf::NumberOfFaceRegions> Region{}, OracleRegion{};
  std::vector<double>                         SubjectError, SubjectOracle;
  Eigen::VectorXd                             MeanVertexError; ///< per face-template vertex over the folds
  std::vector<FoldResult>                     Folds;
};

LOOSummary
Summarise(const std::vector<Subject> & subjects, std::vector<FoldResult> folds, const std::string & label,
          double seconds);

/** Leave-one-out of every predictor of a group that shares the skull warp: per left-out subject (the first
 * Options::FoldsOf(n)) one model from the others (with the covariates of the whole group, calibrated for each
 * predictor's knowledge when one of them is a calibrated posterior), then each predictor's face from its fitted skull.
 * One summary per predictor; the time of the group is printed with each. */
std::vector<LOOSummary>
LeaveOneOut(const Options & o, const std::vector<Subject> & subjects, const cf::ShapeRepresenter * representer,
            const std::vector<Predictor> & predictors, cf::PCAShapeModelEstimator::MissingDataMethodType missing,
            const std::vector<std::string> & labels)
{
  const bool skullWarp = predictors.front().SkullWarp;
  bool       calibrate = false;
  for (const auto & p : predictors)
  {
    if (p.SkullWarp != skullWarp)
    {
      throw std::logic_error("LeaveOneOut: the predictors of one group must share the skull warp");
    }
    calibrate = calibrate || (p.Method == cf::FaceFromSkullReconstructor::MethodType::Posterior && o.NoiseVariance < 0);
  }
  const auto                           covariates = CovariatesOf(predictors);
  std::vector<std::vector<FoldResult>> folds(predictors.size(), std::vector<FoldResult>(o.FoldsOf(subjects.size())));
  const auto                           t0 = Clock::now();
  cf::RunJobsOnWorkerThreads(folds.front().size(), o.Threads, [&](size_t k) {
    std::vector<char> use(subjects.size(), 1);
    use[k] = 0;
    const auto trained = TrainModel(o, subjects, use, representer, missing, calibrate, skullWarp, covariates);
    for (size_t p = 0; p < predictors.size(); ++p)
    {
      folds[p][k] = EvaluateLeftOut(o, subjects, k, representer, predictors[p], trained);
    }
  });
  const double            seconds = Seconds(t0);
  std::vector<LOOSummary> out;
  for (size_t p = 0; p < predictors.size(); ++p)
  {
    out.push_back(Summarise(subjects, std::move(folds[p]), labels[p], seconds));
  }
  return out;
}

LOOSummary
LeaveOneOut(const Options & o, const std::vector<Subject> & subjects, const cf::ShapeRepresenter * representer,
            const Predictor & predictor, cf::PCAShapeModelEstimator::MissingDataMethodType missing,
            const std::string & label)
{
  return LeaveOneOut(o, subjects, representer, std::vector<Predictor>{ predictor }, missing, { label }).front();
}

LOOSummary
Summarise(const std::vector<Subject> & subjects, std::vector<FoldResult> folds, const std::string & label,
          double seconds)
{
  LOOSummary                                  s;
  std::array<double, cf::NumberOfFaceRegions> regionSum{}, oracleSum{};
  std::array<long, cf::NumberOfFaceRegions>   regionCount{}, oracleCount{};
  const double                                n = static_cast<double>(folds.size()); // the left-out subjects
  bool                                        allHaveStd = true;
  for (size_t k = 0; k < folds.size(); ++k)
  {
    s.Mean += folds[k].MeanError / n;
    s.MeanVsFit += folds[k].MeanErrorVsFit / n;
    allHaveStd = allHaveStd && folds[k].Within2Sd >= 0;
    s.Within2Sd += folds[k].Within2Sd / n;
    s.MeanStd += folds[k].MeanStd / n;
    s.Oracle += subjects[k].Oracle.MeanError / n;
    s.OracleGivenCovariates += subjects[k].OracleGivenCovariates / n;
    for (int g = 0; g < cf::NumberOfFaceRegions; ++g)
    {
      regionSum[g] += folds[k].RegionSum[g];
      regionCount[g] += folds[k].RegionCount[g];
      oracleSum[g] += subjects[k].Oracle.RegionError[g] * subjects[k].Oracle.RegionCount[g];
      oracleCount[g] += subjects[k].Oracle.RegionCount[g];
    }
  }
  if (!allHaveStd)
  {
    s.Within2Sd = -1;
  }
  s.MeanVertexError = Eigen::VectorXd::Zero(subjects[0].TrueFace->GetNumberOfPoints());
  Eigen::VectorXd count = Eigen::VectorXd::Zero(s.MeanVertexError.size());
  for (size_t k = 0; k < folds.size(); ++k)
  {
    s.SubjectError.push_back(folds[k].MeanError);
    s.SubjectOracle.push_back(subjects[k].Oracle.MeanError);
    for (Eigen::Index i = 0; i < s.MeanVertexError.size(); ++i)
    {
      if (std::isfinite(folds[k].VertexError[i]))
      {
        s.MeanVertexError[i] += folds[k].VertexError[i];
        count[i] += 1.0;
      }
    }
  }
  s.MeanVertexError = s.MeanVertexError.cwiseQuotient(count.cwiseMax(1.0));
  s.Folds = std::move(folds);
  for (int g = 0; g < cf::NumberOfFaceRegions; ++g)
  {
    s.Region[g] = regionCount[g] ? regionSum[g] / regionCount[g] : 0.0;
    s.OracleRegion[g] = oracleCount[g] ? oracleSum[g] / oracleCount[g] : 0.0;
  }
  std::ostringstream line;
  line << "[predict] " << label << ": LOO face error " << std::fixed << std::setprecision(2) << s.Mean << " mm (oracle "
       << s.Oracle << ", given sex, age and BMI " << s.OracleGivenCovariates << ") in " << std::setprecision(1)
       << seconds << " s";
  std::cout << line.str() << std::endl;
  return s;
}

const int kRegions[] = { cf::RegionForehead, cf::RegionEyes, cf::RegionNose, cf::RegionCheeks,
                         cf::RegionLips,     cf::RegionChin, cf::RegionJaw,  cf::RegionBoundary };

/** Figures 6-8 of the paper on our data, and the meshes behind the pictures of the demo report. */
void
WritePredictionFigures(const Options & o, std::ostream & md, const std::vector<Subject> & all,
                       const cf::ShapeRepresenter * representer, const std::vector<double> & sizes,
                       const std::vector<Predictor> & predictors, const std::vector<std::vector<double>> & errors,
                       const std::vector<double> & oracle, const LOOSummary & last)
{
  const unsigned n = o.Sizes.back();
  const unsigned folds = static_cast<unsigned>(last.SubjectError.size()); // the left-out subjects of Fig. 7
  // Fig. 6: reconstruction error of the training faces against the number of modes.
  auto samples = cf::ShapeSampleSet::New();
  samples->SetRepresenter(representer);
  for (unsigned k = 0; k < n; ++k)
  {
    samples->AddSubject(SubjectName(k), { all[k].Fit[0], all[k].Fit[1], all[k].Fit[2] });
  }
  auto procrustes = cf::GeneralizedProcrustesFilter::New();
  procrustes->SetInput(samples);
  procrustes->SetAlignmentSegments({ "cranium", "mandible" });
  auto estimator = cf::PCAShapeModelEstimator::New();
  estimator->SetInput(procrustes->GetOutput());
  estimator->SetModeSelection(cf::PCAShapeModelEstimator::ModeSelectionType::NumberOfModes);
  estimator->SetNumberOfModes(std::min(n - 1, 30u));
  estimator->Update();
  const cf::CSVTable modes =
    cf::ComputeReconstructionErrorVersusModes(*estimator->GetOutput(), *procrustes->GetOutput(), "face");
  cf::SVGPlot fig6("Fig. 6: face reconstruction error vs modes (n = " + std::to_string(n) + ")", "modes", "error (mm)");
  cf::SVGPlot::Series mean{ "mean", {}, {}, "#1f77b4" }, maximum{ "max", {}, {}, "#d62728", false, true };
  for (size_t r = 0; r < modes.GetNumberOfRows(); ++r)
  {
    mean.X.push_back(modes.GetNumber(r, "modes"));
    mean.Y.push_back(modes.GetNumber(r, "mean_error_mm"));
    maximum.X.push_back(modes.GetNumber(r, "modes"));
    maximum.Y.push_back(modes.GetNumber(r, "max_error_mm"));
  }
  fig6.Add(mean);
  fig6.Add(maximum);
  fig6.Write((o.Out / "fig6_error_vs_modes.svg").string());
  // Fig. 7: leave-one-out error per subject, with the oracle.
  cf::SVGPlot         fig7("Fig. 7: leave-one-out face error per subject (posterior, n = " + std::to_string(n) +
                     (folds < n ? ", the first " + std::to_string(folds) + " left out" : std::string()) + ")",
                   "subject",
                   "mean error (mm)");
  cf::SVGPlot::Series err{ "prediction", {}, last.SubjectError, "#1f77b4", true },
    orc{ "oracle (limit)", {}, last.SubjectOracle, "#ff7f0e", true };
  for (unsigned k = 0; k < folds; ++k)
  {
    err.X.push_back(k);
    orc.X.push_back(k);
  }
  fig7.Add(err);
  fig7.Add(orc);
  fig7.Write((o.Out / "fig7_loo_per_subject.svg").string());
  // Error against the cohort size.
  cf::SVGPlot size("Leave-one-out face error vs cohort size", "subjects", "mean error (mm)");
  for (size_t p = 0; p < predictors.size(); ++p)
  {
    const bool ls = predictors[p].Method == cf::FaceFromSkullReconstructor::MethodType::LeastSquares;
    size.Add({ ls ? "least squares (paper)" : predictors[p].Name,
               sizes,
               errors[p],
               ls                                  ? "#d62728"
               : predictors[p].Name == "posterior" ? "#1f77b4"
                                                   : "#9467bd" });
  }
  size.Add({ "oracle", sizes, oracle, "#2ca02c", false, true });
  size.Write((o.Out / "error_vs_cohort_size.svg").string());
  // Fig. 8: the mean leave-one-out error per vertex on the template face, and a few left-out predictions.
  auto errorMesh = cf::TriangleMesh::New();
  errorMesh->SetPoints(representer->GetSegmentMesh(2)->GetPoints());
  errorMesh->SetTriangles(representer->GetSegmentMesh(2)->GetTriangles());
  errorMesh->SetPointData("MeanError", last.MeanVertexError);
  cf::WriteMesh(errorMesh, (o.Out / "mean_loo_error.vtk").string());
  const fs::path predictions = o.Out / "predictions";
  fs::create_directories(predictions);
  for (unsigned k = 0; k < std::min(folds, 3u); ++k)
  {
    cf::WriteMesh(last.Folds[k].Face, (predictions / (SubjectName(k) + "_predicted_face.vtk")).string());
    cf::WriteMesh(all[k].TrueFace, (predictions / (SubjectName(k) + "_true_face.vtk")).string());
  }
  md << "Figures: `fig6_error_vs_modes.svg`, `fig7_loo_per_subject.svg`, `error_vs_cohort_size.svg`; per-vertex "
        "mean leave-one-out error (Fig. 8) in `mean_loo_error.vtk` (point data MeanError); left-out predictions in "
        "`predictions/`.\n\n";
}

/** The posterior given what the investigator knows besides the skull (issue 17): each of sex, age and BMI alone
 * and all three, against the skull alone and the oracle with the same knowledge. */
void
WriteCovariateTable(const Options & o, std::ostream & md, const std::vector<Subject> & all,
                    const cf::ShapeRepresenter * representer, const std::vector<LOOSummary> & skullOnly)
{
  using Method = cf::FaceFromSkullReconstructor::MethodType;
  const std::vector<Predictor> predictors{ { "sex", Method::Posterior, true, { "sex" } },
                                           { "age", Method::Posterior, true, { "age" } },
                                           { "BMI", Method::Posterior, true, { "bmi" } },
                                           { "sex age and BMI", Method::Posterior, true, { "sex", "age", "bmi" } } };
  std::ofstream                csv(o.Out / "covariate_table.csv");
  csv << "subjects,given,mean_error_mm,change_vs_skull_only,oracle_same_knowledge_mm,ratio_to_oracle,within_2sd,"
         "mean_predicted_std_mm";
  for (int g : kRegions)
  {
    csv << ",error_" << cf::HeadPhantomFaceRegionName(g);
  }
  csv << "\n";
  md << "## Face prediction given sex, age and BMI\n\n"
     << "The posterior (skull warp, calibrated) given what the investigator knows besides the skull, leave-one-out "
        "as above: each left-out model is built with the other subjects' sex (as recorded, male / female), age and "
        "BMI (FaceCovariateModel, ν = "
     << (o.CovariateDesign.ChooseNoiseVariance ? std::string("chosen by each model's calibration")
                                               : (std::ostringstream() << o.CovariateDesign.NoiseVariance).str())
     << ", degree " << o.CovariateDesign.Degree
     << ") and calibrated for the same knowledge; the error is against the true face. Oracle: E[face | skull] for "
        "the skull alone and for one covariate (the phantom's oracle has no single-covariate form), E[face | skull, "
        "sex, age, BMI] for all three.\n\n"
     << "| n | given | error (mm) | vs skull only | oracle, same knowledge | ratio | within 2σ | mean σ |";
  for (int g : kRegions)
  {
    md << " " << cf::HeadPhantomFaceRegionName(g) << " |";
  }
  md << "\n|---|---|---|---|---|---|---|---|";
  for (size_t g = 0; g < std::size(kRegions); ++g)
  {
    md << "---|";
  }
  md << "\n" << std::fixed << std::setprecision(2);
  for (size_t size = 0; size < o.Sizes.size(); ++size)
  {
    const unsigned             n = o.Sizes[size];
    const std::vector<Subject> subjects(all.begin(), all.begin() + n);
    const LOOSummary &         base = skullOnly[size];
    auto                       row = [&](const std::string & given, const LOOSummary & s, double oracle) {
      const double change = s.Mean / base.Mean - 1.0;
      csv << n << "," << given << "," << s.Mean << "," << change << "," << oracle << "," << s.Mean / oracle << ","
          << s.Within2Sd << "," << s.MeanStd;
      md << "| " << n << " | " << given << " | " << s.Mean << " | " << std::showpos << std::setprecision(1)
         << 100.0 * change << " %" << std::noshowpos << std::setprecision(2) << " | " << oracle << " | "
         << s.Mean / oracle << " | " << std::to_string(s.Within2Sd).substr(0, 5) << " | "
         << std::to_string(s.MeanStd).substr(0, 4) << " |";
      for (int g : kRegions)
      {
        csv << "," << s.Region[g];
        md << " " << s.Region[g] << " |";
      }
      csv << "\n";
      md << "\n";
    };
    row("skull only", base, base.Oracle);
    // One model per left-out subject for the four rows, as a user's one model file serves every subset.
    std::vector<std::string> labels;
    for (const auto & predictor : predictors)
    {
      labels.push_back("n=" + std::to_string(n) + " posterior given " + predictor.Name);
    }
    const auto loo = LeaveOneOut(o,
                                 subjects,
                                 representer,
                                 predictors,
                                 cf::PCAShapeModelEstimator::MissingDataMethodType::MinimalFittingVolume,
                                 labels);
    for (size_t p = 0; p < predictors.size(); ++p)
    {
      row(predictors[p].Name,
          loo[p],
          predictors[p].Covariates.size() == 3 ? loo[p].OracleGivenCovariates : loo[p].Oracle);
    }
  }
  md << "\n" << std::defaultfloat;
  // Posterior samples: do 100 drawn faces spread as the predicted σ says? Subject 0 left out of the largest cohort.
  const unsigned    n = o.Sizes.back();
  std::vector<char> use(n, 1);
  use[0] = 0;
  const std::vector<Subject> subjects(all.begin(), all.begin() + n);
  const auto                 trained = TrainModel(o,
                                  subjects,
                                  use,
                                  representer,
                                  cf::PCAShapeModelEstimator::MissingDataMethodType::MinimalFittingVolume,
                                  true,
                                  true,
                                  predictors.back().Covariates);
  md << "Posterior samples (subject 0 left out of the " << n
     << " subjects, 100 faces, seed 1): median over the face vertices of the samples' standard deviation along the "
        "normal over the predicted σ:";
  for (const bool given : { false, true })
  {
    auto r = cf::FaceFromSkullReconstructor::New();
    r->SetModel(trained.Model);
    r->SetCalibrations(trained.Calibrations);
    r->SetCovariateModel(trained.Covariates);
    r->SetCovariates(given ? all[0].Covariates : cf::FaceCovariateValues());
    r->SetSegmentInput("cranium", all[0].Fit[0]);
    r->SetSegmentInput("mandible", all[0].Fit[1]);
    r->SetKnownSegments({ "cranium", "mandible" });
    r->SetNumberOfSamples(100);
    r->Update();
    const auto &        sd = r->GetOutput()->GetPointData(cf::FaceFromSkullReconstructor::PredictedStdArrayName);
    const auto &        spread = r->GetOutput()->GetPointData(cf::FaceFromSkullReconstructor::SampleStdArrayName);
    std::vector<double> ratio;
    for (Eigen::Index v = 0; v < sd.rows(); ++v)
    {
      ratio.push_back(spread(v, 0) / sd(v, 0));
    }
    md << (given ? "; given sex, age and BMI " : " skull only ") << std::setprecision(3) << Quantile(ratio, 0.5);
  }
  md << ".\n\n" << std::defaultfloat;
}

void
WritePredictionTable(const Options & o, std::ostream & md, const cf::CraniofacialTemplates & templates)
{
  const unsigned                            largest = *std::max_element(o.Sizes.begin(), o.Sizes.end());
  std::vector<std::pair<Variant, unsigned>> which;
  for (unsigned i = 0; i < largest; ++i)
  {
    which.emplace_back(Variant::Landmarks, i);
  }
  const auto    all = LoadSubjects(o, which);
  const auto    representer = MakeRepresenter(templates);
  std::ofstream csv(o.Out / "prediction_table.csv");
  csv << "subjects,method,mean_error_mm,mean_error_vs_fitted_face_mm,oracle_mm,oracle_given_sex_age_bmi_mm,"
         "ratio_to_oracle,within_2sd,"
         "mean_predicted_std_mm";
  for (int g : kRegions)
  {
    csv << ",error_" << cf::HeadPhantomFaceRegionName(g) << ",oracle_" << cf::HeadPhantomFaceRegionName(g);
  }
  csv << "\n";
  md
    << "## Face prediction from the skull (paper §3, Fig. 7)\n\n"
    << "Leave-one-out over the first n subjects fitted with landmarks: for each subject a model (Procrustes on the "
       "skull, PCA with all modes, as BuildCraniofacialModel builds it) from the others, its face predicted from its "
       "fitted cranium and mandible, the "
       "error measured per vertex against its TRUE face (the phantom's ground truth, the same anatomical point), "
       "mean over the face template and subjects. Oracle: the error of the best prediction any method can make "
       "from the skull (E[face | skull], Modules/Phantom); + covariates: from the skull and the subject's sex, age and "
       "BMI (E[face | skull, sex, age, BMI]). Within 2σ: fraction of face vertices whose error along "
       "the normal is within twice the predicted standard deviation. The paper reports ≈7 mm on 9 subjects "
       "(vertex-to-vertex against the fitted face).\n\n"
    << (o.LeaveOut > 0 ? "Folds: only the first " + std::to_string(o.LeaveOut) +
                           " subjects of each cohort are left out in turn (each model from the n − 1 others; "
                           "`--leaveOut`), an estimate of the full leave-one-out mean; the oracle over the same "
                           "subjects.\n\n"
                       : std::string())
    << "| n | method | error (mm) | vs fitted face | oracle | oracle + covariates | ratio | within 2σ | mean σ |";
  for (int g : kRegions)
  {
    md << " " << cf::HeadPhantomFaceRegionName(g) << " |";
  }
  md << "\n|---|---|---|---|---|---|---|---|---|";
  for (size_t g = 0; g < std::size(kRegions); ++g)
  {
    md << "---|";
  }
  md << "\n" << std::fixed << std::setprecision(2);
  // The paper's least squares, the posterior without the skull warp, and the posterior (with it: the default).
  using Method = cf::FaceFromSkullReconstructor::MethodType;
  std::vector<Predictor> predictors{ { "least squares", Method::LeastSquares, false } };
  const bool             warp = o.SkullWarp.ControlPoints > 0;
  if (o.CompareWithoutWarp || !warp)
  {
    // No comma in a name: it is a field of prediction_table.csv.
    predictors.push_back({ warp ? "posterior without skull warp" : "posterior", Method::Posterior, false });
  }
  if (warp)
  {
    predictors.push_back({ "posterior", Method::Posterior, true });
  }
  std::vector<double>              sizes, oracleError;
  std::vector<std::vector<double>> errors(predictors.size());
  LOOSummary                       last;
  std::vector<LOOSummary>          skullOnly; // the posterior at each size
  for (unsigned n : o.Sizes)
  {
    const std::vector<Subject> subjects(all.begin(), all.begin() + n);
    sizes.push_back(n);
    for (size_t p = 0; p < predictors.size(); ++p)
    {
      const std::string & name = predictors[p].Name;
      const auto          s = LeaveOneOut(o,
                                 subjects,
                                 representer,
                                 predictors[p],
                                 cf::PCAShapeModelEstimator::MissingDataMethodType::MinimalFittingVolume,
                                 "n=" + std::to_string(n) + " " + name);
      csv << n << "," << name << "," << s.Mean << "," << s.MeanVsFit << "," << s.Oracle << ","
          << s.OracleGivenCovariates << "," << s.Mean / s.Oracle << "," << s.Within2Sd << "," << s.MeanStd;
      md << "| " << n << " | " << name << " | " << s.Mean << " | " << s.MeanVsFit << " | " << s.Oracle << " | "
         << s.OracleGivenCovariates << " | " << s.Mean / s.Oracle << " | "
         << (s.Within2Sd >= 0 ? std::to_string(s.Within2Sd).substr(0, 5) : "—") << " | "
         << (s.Within2Sd >= 0 ? std::to_string(s.MeanStd).substr(0, 4) : "—") << " |";
      for (int g : kRegions)
      {
        csv << "," << s.Region[g] << "," << s.OracleRegion[g];
        md << " " << s.Region[g] << " (" << s.OracleRegion[g] << ") |";
      }
      csv << "\n";
      md << "\n";
      errors[p].push_back(s.Mean);
      if (p + 1 == predictors.size())
      {
        oracleError.push_back(s.Oracle);
        last = s;
        skullOnly.push_back(s);
      }
    }
  }
  md << "\nRegion columns: error (oracle). Paper, n = 9: ≈7 mm.\n\n" << std::defaultfloat;
  WritePredictionFigures(o, md, all, representer, sizes, predictors, errors, oracleError, last);
  if (o.Covariates && warp)
  {
    WriteCovariateTable(o, md, all, representer, skullOnly);
  }
}

void
WriteMissingDataTable(const Options & o, std::ostream & md, const cf::CraniofacialTemplates & templates, unsigned n)
{
  // Even subjects without vault, odd ones whole.
  std::vector<std::pair<Variant, unsigned>> which;
  for (unsigned i = 0; i < n; ++i)
  {
    which.emplace_back(i % 2 == 0 ? Variant::PartialScan : Variant::Landmarks, i);
  }
  const auto    subjects = LoadSubjects(o, which);
  const auto    representer = MakeRepresenter(templates);
  std::ofstream csv(o.Out / "missing_data_table.csv");
  csv << "method,loo_face_error_mm,loo_face_error_shared_vertices_mm,cranium_generalization_mm_at_k,k,coverage,"
         "shared_region_mm,missing_region_mm,missing_region_coverage\n";
  md << "## Missing data: half the cohort without vault\n\n"
     << n << " subjects, the even ones scanned without vault (cut 30 mm above nasion: their vault vertices are "
     << "invalid). Minimal fitting volume (the paper): the model keeps only vertices valid in every subject. PPCA: "
        "every subject's valid part (EM). Generalisation: a model from the others reconstructs each subject's valid "
        "cranium vertices (PCA at 95 % of the variance, mean error at the largest number of modes); over the whole "
        "cranium (and the fraction of "
        "it the model covers), over the shared region (the vertices every subject has: both models see the same "
        "data there) and over the missing region (the vault of the whole subjects, which the minimal fitting "
        "volume cannot represent). Face: leave-one-out, posterior (skull warp, calibrated σ²), over each model's face "
        "vertices and over the vertices both predict.\n\n"
     << "| model | LOO face error (mm) | on shared face vertices | cranium generalisation (mm) | coverage | shared "
        "region (mm) | missing region (mm) | missing region covered | modes |\n|---|---|---|---|---|---|---|---|---|\n"
     << std::fixed << std::setprecision(3);
  const std::array<cf::PCAShapeModelEstimator::MissingDataMethodType, 2> methods{
    cf::PCAShapeModelEstimator::MissingDataMethodType::MinimalFittingVolume,
    cf::PCAShapeModelEstimator::MissingDataMethodType::PPCA
  };
  std::array<LOOSummary, 2> loo;
  for (size_t m = 0; m < methods.size(); ++m)
  {
    loo[m] = LeaveOneOut(o,
                         subjects,
                         representer,
                         Predictor{ "posterior", cf::FaceFromSkullReconstructor::MethodType::Posterior, true },
                         methods[m],
                         m == 0 ? "minimal fitting volume" : "PPCA (missing data)");
  }
  // The face vertices both models predict (a minimal-fitting-volume model drops those missing in any subject):
  // the like-for-like face comparison.
  std::array<double, 2> sharedFace{ 0.0, 0.0 };
  for (size_t k = 0; k < subjects.size(); ++k)
  {
    const Eigen::VectorXd & a = loo[0].Folds[k].VertexError;
    const Eigen::VectorXd & b = loo[1].Folds[k].VertexError;
    double                  sa = 0, sb = 0, c = 0;
    for (Eigen::Index v = 0; v < a.size(); ++v)
    {
      if (std::isfinite(a[v]) && std::isfinite(b[v]))
      {
        sa += a[v];
        sb += b[v];
        ++c;
      }
    }
    sharedFace[0] += sa / c / static_cast<double>(subjects.size());
    sharedFace[1] += sb / c / static_cast<double>(subjects.size());
  }
  for (size_t m = 0; m < methods.size(); ++m)
  {
    const auto         missing = methods[m];
    const std::string  name = m == 0 ? "minimal fitting volume" : "PPCA (missing data)";
    const LOOSummary & s = loo[m];
    auto               samples = cf::ShapeSampleSet::New();
    samples->SetRepresenter(representer);
    for (size_t k = 0; k < subjects.size(); ++k)
    {
      samples->AddSubject(SubjectName(static_cast<unsigned>(k)),
                          { subjects[k].Fit[0], subjects[k].Fit[1], subjects[k].Fit[2] });
    }
    auto procrustes = cf::GeneralizedProcrustesFilter::New();
    procrustes->SetInput(samples);
    procrustes->SetAlignmentSegments({ "cranium", "mandible" });
    procrustes->Update();
    auto estimator = cf::PCAShapeModelEstimator::New();
    estimator->SetMissingDataMethod(missing);
    const cf::ShapeSampleSet *               aligned = procrustes->GetOutput();
    const cf::ShapeRepresenter::ValidityType shared = aligned->GetCommonValidity();
    const cf::ShapeRepresenter::ValidityType missingRegion = !shared;
    const cf::CSVTable                       g = cf::ComputeGeneralization(*aligned, estimator, "cranium");
    const cf::CSVTable                       gs = cf::ComputeGeneralization(*aligned, estimator, "cranium", 0, shared);
    const cf::CSVTable gm = cf::ComputeGeneralization(*aligned, estimator, "cranium", 0, missingRegion);
    auto               atLast = [](const cf::CSVTable & t, const char * column) {
      return t.GetNumber(t.GetNumberOfRows() - 1, column);
    };
    const double err = atLast(g, "mean_error_mm"), k = atLast(g, "modes"), coverage = atLast(g, "coverage");
    const double sharedErr = atLast(gs, "mean_error_mm"), missingErr = atLast(gm, "mean_error_mm"),
                 missingCoverage = atLast(gm, "coverage");
    csv << name << "," << s.Mean << "," << sharedFace[m] << "," << err << "," << k << "," << coverage << ","
        << sharedErr << "," << missingErr << "," << missingCoverage << "\n";
    md << "| " << name << " | " << s.Mean << " | " << sharedFace[m] << " | " << err << " | " << coverage << " | "
       << sharedErr << " | "
       << (std::isnan(missingErr) ? std::string("not modelled") : std::to_string(missingErr).substr(0, 5)) << " | "
       << missingCoverage << " | " << k << " |\n";
  }
  md << "\n" << std::defaultfloat;
}

int
Usage()
{
  std::cerr << "usage: cfPhantomStudy <output folder> [--subjects N] [--seed S] [--threads T] [--sizes 9,30,100] "
               "[--stages fit,predict,partial] [--compareLandmarks 0|1] [--covariates 0|1] [--covariateNoiseVariance "
               "nu] [--chooseCovariateNoiseVariance 0|1] [--covariateDegree 1|2] [--noiseVariance mm2] [--modes k] "
               "[--groundTruthTraining 0|1] [--skullWarpPoints n (0: none)] [--skullWarpSmoothing mm] "
               "[--compareWithoutWarp 0|1] [--leaveOut L (0: every subject)] [--faceStartsFromBones 0|1]\n";
  return 2;
}
} // namespace

int
main(int argc, char * argv[])
{
  if (argc < 2)
  {
    return Usage();
  }
  // One line for a mistake: Slicer runs every program of a module path with --xml, which must not start a study.
  const auto refuse = [](const std::string & problem) {
    std::cerr << "cfPhantomStudy: " << problem << " (usage: cfPhantomStudy <output folder> [--option value]...)\n";
    return 2;
  };
  if (argv[1][0] == '-')
  {
    return refuse(std::string(argv[1]) + ": not an output folder (the folder comes first)");
  }
  Options o;
  o.Out = argv[1];
  for (int a = 2; a < argc; a += 2)
  {
    const std::string k = argv[a];
    if (a + 1 >= argc)
    {
      return refuse(k + ": no value");
    }
    const std::string v = argv[a + 1];
    try
    {
      if (k == "--subjects")
        o.Subjects = static_cast<unsigned>(std::stoul(v));
      else if (k == "--seed")
        o.Seed = std::stoull(v);
      else if (k == "--threads")
        o.Threads = static_cast<unsigned>(std::stoul(v));
      else if (k == "--leaveOut")
        o.LeaveOut = static_cast<unsigned>(std::stoul(v));
      else if (k == "--covariates")
      {
        o.Covariates = std::stoi(v) != 0;
      }
      else if (k == "--covariateNoiseVariance")
      {
        o.CovariateDesign.NoiseVariance = std::stod(v);
      }
      else if (k == "--chooseCovariateNoiseVariance")
      {
        o.CovariateDesign.ChooseNoiseVariance = std::stoi(v) != 0;
      }
      else if (k == "--covariateDegree")
      {
        o.CovariateDesign.Degree = static_cast<unsigned>(std::stoul(v));
      }
      else if (k == "--stages")
        o.Stages = v;
      else if (k == "--noiseVariance")
        o.NoiseVariance = std::stod(v);
      else if (k == "--modes")
        o.Modes = static_cast<unsigned>(std::stoul(v));
      else if (k == "--groundTruthTraining")
        o.GroundTruthTraining = v != "0";
      else if (k == "--skullWarpPoints")
        o.SkullWarp.ControlPoints = static_cast<unsigned>(std::stoul(v));
      else if (k == "--skullWarpSmoothing")
        o.SkullWarp.Smoothing = std::stod(v);
      else if (k == "--compareWithoutWarp")
        o.CompareWithoutWarp = v != "0";
      else if (k == "--faceStartsFromBones")
        o.FaceStartsFromBones = v != "0";
      else if (k == "--compareLandmarks")
        o.CompareLandmarks = v != "0";
      else if (k == "--sizes")
      {
        o.Sizes.clear();
        std::stringstream ss(v);
        for (std::string c; std::getline(ss, c, ',');)
          o.Sizes.push_back(static_cast<unsigned>(std::stoul(c)));
      }
      else
        return refuse("unknown option " + k);
    }
    catch (const std::logic_error &) // std::stoul and std::stod: not a number, or out of range
    {
      return refuse(k + ": '" + v + "' is not a valid number");
    }
  }
  try
  {
    // One thread per subject pipeline, subjects in parallel: the same total work, no oversubscription.
    itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(1);
    fs::create_directories(o.Out);
    const fs::path templatesFolder = o.Out / "templates";
    if (!fs::exists(templatesFolder / "template.json"))
    {
      cf::HeadPhantomCohortWriter::WriteTemplates(templatesFolder.string());
    }
    const auto templates = cf::CraniofacialTemplates::Read(templatesFolder.string());
    unsigned   needed = o.Subjects;
    if (o.Stage("predict"))
    {
      for (unsigned n : o.Sizes)
        needed = std::max(needed, n);
    }
    std::ostringstream md;
    md << "# Phantom study\n\nGenerated by `cfPhantomStudy " << o.Out.filename().string() << " --subjects "
       << o.Subjects << " --seed " << o.Seed << "` (Testing/Studies); machine: " << std::thread::hardware_concurrency()
       << " hardware threads.\n\n";
    if (o.Stage("fit"))
    {
      const auto lm = FitCohort(o, Variant::Landmarks, needed, templates);
      const auto nolm = o.CompareLandmarks ? FitCohort(o, Variant::NoLandmarks, o.Subjects, templates)
                                           : std::vector<std::vector<double>>();
      WriteRegistrationTables(o, md, std::vector<std::vector<double>>(lm.begin(), lm.begin() + o.Subjects), nolm);
    }
    if (o.Stage("partial"))
    {
      const auto vault = FitCohort(o, Variant::PartialScan, o.Subjects, templates);
      WritePartialScanTable(o, md, vault);
    }
    if (o.Stage("predict"))
    {
      if (!o.GroundTruthTraining) // trained on the true meshes: nothing to fit
      {
        FitCohort(o, Variant::Landmarks, needed, templates);
      }
      WritePredictionTable(o, md, templates);
    }
    if (o.Stage("partial") && o.Stage("predict"))
    {
      WriteMissingDataTable(o, md, templates, o.Subjects);
    }
    std::ofstream(o.Out / "results.md") << md.str();
    std::cout << md.str();
  }
  catch (const std::exception & e)
  {
    std::cerr << "cfPhantomStudy: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
