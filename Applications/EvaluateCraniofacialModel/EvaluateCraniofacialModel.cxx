// EvaluateCraniofacialModel: a cohort folder -> CSV tables of the skull-face model's quality (reconstruction
// error vs modes, leave-one-out face prediction per subject and region, compactness, generalisation,
// specificity) and the per-vertex mean leave-one-out error mesh (3D Slicer CLI module).
#include "cfCLIModule.h"
#include "cfCLIOptionGroups.h"
#include "cfCraniofacialCohortReader.h"
#include "cfFacePredictionCalibrator.h"
#include "cfCraniofacialModelBuilder.h"
#include "cfFacePredictionEvaluationSummary.h"
#include "cfMacro.h"
#include "cfMeshIO.h"
#include "cfShapeModelEvaluation.h"

#include <filesystem>
#include <iostream>

int
main(int argc, char * argv[])
{
  cf::cli::ModuleDescription m("EvaluateCraniofacialModel");
  cf::cli::DescribeCranioFaceModule(
    m,
    "Evaluate Craniofacial Model",
    "Evaluates the skull-face model of a cohort folder (same layout as BuildCraniofacialModel). "
    "Writes into the output folder: reconstruction_error_vs_modes.csv, loo_per_subject.csv (with one "
    "mean_error_<region> column per face Region label), loo_summary.csv, compactness.csv, "
    "generalization.csv, specificity.csv and mean_loo_error.vtk (point data MeanError, "
    "MeanPredictedStd); with covariates (sex, age, BMI: --covariates or the cohort's own) also "
    "loo_covariates.csv, the leave-one-out error given each alone and all together. The folder appears "
    "complete or not at all. For 3D Slicer, the per-subject and "
    "per-region leave-one-out tables and the error mesh are outputs of their own (give at least one "
    "output).");

  m.Group("Input/Output", "Cohort and results");
  m.AddDirectory("cohortDirectory", "Cohort folder").Index(0);
  m.AddDirectory("outputDirectory", "Results folder")
    .LongFlag("outputDirectory")
    .Output()
    .Description("Every table and the error mesh, as files of one folder (for batch use)");
  cf::cli::AddTableOutput(m, "perSubjectTable", "Leave-one-out per subject")
    .Description("loo_per_subject.csv: one row per subject (mean and maximum face error, one mean_error_<region> "
                 "column per face region, within_2sd, predicted std, Mahalanobis distance)");
  cf::cli::AddTableOutput(m, "perRegionTable", "Leave-one-out per region")
    .Description("One row per face region: region, mean_error_mm (mean over the left-out subjects)");
  cf::cli::AddMeshOutput(m, "meanErrorMesh", "Mean leave-one-out error mesh")
    .LongFlag("meanErrorMesh")
    .Description("The face template with point data MeanError (mm) and MeanPredictedStd (mm)");
  cf::cli::AddCohortReadingOptions(m);

  cf::cli::AddModelOptions(m);
  m.Group("Prediction", "Leave-one-out face prediction, as ReconstructFace predicts");
  cf::cli::AddPredictionMethodOption(m);
  m.AddBoolean("noSkullWarp", "Without skull warp")
    .LongFlag("noSkullWarp")
    .Description("posterior: predict without the skull warp (the thin-plate spline carrying the skull's residual "
                 "onto the face)");
  m.AddInteger("specificitySamples", "Specificity samples")
    .LongFlag("specificitySamples")
    .Default(static_cast<long long>(cf::DefaultSpecificitySamples))
    .Constraints(1, 100000, 1);
  m.AddInteger("calibrationFolds", "Calibration folds")
    .LongFlag("calibrationFolds")
    .Default(cf::cli::DefaultCalibrationFolds())
    .Constraints(0, 100, 1)
    .Description("posterior: each left-out model calibrated by this many folds of cross-validation on the other "
                 "subjects, as BuildCraniofacialModel does (0 = the reconstructor's in-sample fallback); "
                 "leave-one-out when the other subjects are fewer than the folds, none below 4 of them");

  m.AddReturnInteger("numberOfSubjects", "Subjects");
  m.AddReturnDouble("looMeanError", "Leave-one-out face error (mm)");
  m.AddReturnDouble("meanFaceLooError", "Leave-one-out error of the mean face (mm)");
  m.AddReturnDouble("looWithin2Sd", "Fraction of face vertices within 2 predicted std");
  m.AddReturnDouble("looMeanErrorGivenCovariates",
                    "Leave-one-out face error given all the covariates (mm; -1 = the cohort has none)");

  return cf::cli::Run(argc, argv, m, [](cf::cli::Context & ctx) {
    // Leave-one-out runs a reconstructor per subject: its calibration warnings would repeat for each.
    itk::Object::GlobalWarningDisplayOff();
    if (!ctx.IsAnySet({ "outputDirectory", "perSubjectTable", "perRegionTable", "meanErrorMesh" }))
    {
      cfThrowMacro("no output: give --outputDirectory, --perSubjectTable, --perRegionTable or --meanErrorMesh");
    }
    // Rough shares of a run's time; the leave-one-out models dominate.
    ctx.PlanStages({ { "Read cohort", 2 },
                     { "Procrustes alignment", 1 },
                     { "PCA", 1 },
                     { "Reconstruction error vs modes", 1 },
                     { "Compactness", 0.1 },
                     { "Generalisation", 5 },
                     { "Specificity", 3 },
                     { "Leave-one-out face prediction", 20 } });
    const auto [samples, covariates] = cf::cli::ReadCohort(ctx);

    // Aligned once on the whole cohort, as in the paper; each left-out model is calibrated on its own below.
    cf::CraniofacialModelOptions options = cf::cli::GetModelOptions(ctx);
    options.CalibrationFolds = 0;
    const long long n = static_cast<long long>(samples->GetNumberOfSubjects());
    if (options.NumberOfModes > 0 && options.NumberOfModes > n - 2)
    {
      cfThrowMacro("--numberOfModes: " << options.NumberOfModes << " modes need " << options.NumberOfModes + 2
                                       << " subjects for leave-one-out models, the cohort has " << n);
    }
    const cf::CraniofacialModelResult built = cf::BuildCraniofacialShapeModel(
      samples, covariates.Values, options, [&ctx](itk::Object * o, const std::string & stage) {
        ctx.Observe(o, stage);
      });
    const cf::ShapeSampleSet &    aligned = *built.AlignedSamples;
    const cf::ShapeModel::Pointer model = built.Model;
    // Evaluation needs the samples on the model's representer (a subset under minimal fitting volume).
    cf::ShapeSampleSet::Pointer onModel = cf::MapSamplesToRepresenter(aligned, model->GetRepresenter());

    // The folder's tables are computed only for the folder (the Slicer outputs need the leave-one-out alone).
    const bool                  folder = ctx.IsSet("outputDirectory");
    const std::filesystem::path out = folder ? ctx.OutputPath("outputDirectory") : std::string();
    auto                        looEstimator = cf::NewCraniofacialPCAEstimator(options);
    if (folder)
    {
      ctx.StartStage("Reconstruction error vs modes");
      cf::ComputeReconstructionErrorVersusModes(*model, *onModel, "face")
        .Write((out / "reconstruction_error_vs_modes.csv").string());
      ctx.EndStage();
      ctx.StartStage("Compactness");
      cf::ComputeCompactness(*model).Write((out / "compactness.csv").string());
      ctx.EndStage();
      ctx.StartStage("Generalisation");
      cf::ComputeGeneralization(aligned, looEstimator, "face").Write((out / "generalization.csv").string());
      ctx.EndStage();
      ctx.StartStage("Specificity");
      cf::ComputeSpecificity(*model, *onModel, "face", 0, static_cast<unsigned>(ctx.GetInteger("specificitySamples")))
        .Write((out / "specificity.csv").string());
      ctx.EndStage();
    }

    auto              reconstructor = cf::FaceFromSkullReconstructor::New();
    const std::string method = ctx.GetString("method");
    reconstructor->SetMethod(cf::FacePredictionMethodFromName(method));
    reconstructor->SetSkullWarp(!ctx.GetBoolean("noSkullWarp"));
    const long long requested = method == "posterior" ? ctx.GetInteger("calibrationFolds") : 0;
    if (requested == 1)
    {
      cfThrowMacro("--calibrationFolds: 1 (0 = none, or at least 2 folds)");
    }
    // Each left-out model is calibrated on the n − 1 others (leave-one-out when they are fewer than the folds).
    const unsigned folds = cf::FacePredictionCalibrator::FeasibleNumberOfFolds(static_cast<unsigned>(requested),
                                                                               static_cast<unsigned>(n - 1));
    if (requested > 0 && folds == 0)
    {
      std::cerr << "EvaluateCraniofacialModel: warning: " << n
                << " subjects are too few to calibrate each left-out model; using the reconstructor's in-sample "
                   "choice\n";
    }
    // With covariates: the skull alone, each covariate alone and all together, from the same left-out models.
    const auto sets = built.Covariates && method == "posterior" ? cf::EvaluatedCovariateSets(built.Covariates->Names)
                                                                : std::vector<std::vector<std::string>>{ {} };
    ctx.StartStage("Leave-one-out face prediction");
    const auto evaluations = cf::EvaluateLeaveOneOutFacePrediction(
      aligned, covariates.Values, sets, looEstimator, reconstructor, folds, options.CovariateDesign);
    const cf::FacePredictionEvaluation & loo = evaluations.front();
    ctx.EndStage();
    ctx.SetReturn("looMeanErrorGivenCovariates",
                  sets.size() > 1 ? evaluations.back().Summary.GetNumber(0, "mean_error_mm") : -1.0);
    if (folder && sets.size() > 1)
    {
      cf::CovariateEvaluationTable(sets, evaluations).Write((out / "loo_covariates.csv").string());
    }
    if (folder)
    {
      loo.PerSubject.Write((out / "loo_per_subject.csv").string());
      loo.Summary.Write((out / "loo_summary.csv").string());
      cf::WriteMesh(loo.ErrorMesh, (out / "mean_loo_error.vtk").string());
    }
    if (ctx.IsSet("perSubjectTable"))
    {
      loo.PerSubject.Write(ctx.OutputPath("perSubjectTable"));
    }
    if (ctx.IsSet("perRegionTable"))
    {
      cf::PerRegionErrorTable(loo.Summary).Write(ctx.OutputPath("perRegionTable"));
    }
    if (ctx.IsSet("meanErrorMesh"))
    {
      cf::WriteMesh(loo.ErrorMesh, ctx.OutputPath("meanErrorMesh"));
    }

    const double looError = loo.Summary.GetNumber(0, "mean_error_mm");
    const double meanFaceError = cf::LeaveOneOutMeanShapeError(aligned, "face");
    ctx.SetReturn("numberOfSubjects", n);
    ctx.SetReturn("looMeanError", looError);
    ctx.SetReturn("meanFaceLooError", meanFaceError);
    ctx.SetReturn("looWithin2Sd", cf::Within2SdFraction(loo.Summary));
    std::cout << "EvaluateCraniofacialModel: " << n << " subjects, leave-one-out face error " << looError
              << " mm (mean face " << meanFaceError << " mm)";
    if (sets.size() > 1)
    {
      std::cout << ", given " << (sets.size() > 2 ? "all the covariates" : sets.back().front()) << " "
                << evaluations.back().Summary.GetNumber(0, "mean_error_mm") << " mm";
    }
    std::cout << std::endl;
    return 0;
  });
}
