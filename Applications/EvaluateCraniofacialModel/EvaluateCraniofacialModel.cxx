// EvaluateCraniofacialModel: a cohort folder -> CSV tables of the skull-face model's quality (reconstruction
// error vs modes, leave-one-out face prediction per subject and region, compactness, generalisation,
// specificity) and the per-vertex mean leave-one-out error mesh (3D Slicer CLI module).
#include "cfCLIModule.h"
#include "cfCraniofacialCohortReader.h"
#include "cfFacePredictionCalibrator.h"
#include "cfGeneralizedProcrustesFilter.h"
#include "cfMacro.h"
#include "cfMeshIO.h"
#include "cfShapeModelEvaluation.h"

#include <filesystem>
#include <iostream>

namespace
{
// The baseline a prediction must beat: each subject's face guessed as the mean of the other subjects' faces.
double
LeaveOneOutMeanFaceError(const cf::ShapeSampleSet & samples)
{
  const cf::ShapeRepresenter * representer = samples.GetRepresenter();
  const unsigned               face = representer->RequireSegment("face");
  const Eigen::Index           offset = representer->GetSegmentPointOffset(face);
  const Eigen::Index           points = representer->GetSegmentNumberOfPoints(face);
  const auto &                 X = samples.GetData();
  const auto &                 V = samples.GetValidity();
  const Eigen::Index           n = X.cols();
  double                       total = 0.0;
  Eigen::Index                 count = 0;
  for (Eigen::Index i = 0; i < n; ++i)
  {
    for (Eigen::Index p = offset; p < offset + points; ++p)
    {
      if (!V(p, i))
      {
        continue;
      }
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      Eigen::Index    others = 0;
      for (Eigen::Index j = 0; j < n; ++j)
      {
        if (j != i && V(p, j))
        {
          sum += X.col(j).segment<3>(3 * p);
          ++others;
        }
      }
      if (others > 0)
      {
        total += (X.col(i).segment<3>(3 * p) - sum / double(others)).norm();
        ++count;
      }
    }
  }
  return count > 0 ? total / double(count) : 0.0;
}
} // namespace

int
main(int argc, char * argv[])
{
  cf::cli::ModuleDescription m("EvaluateCraniofacialModel");
  m.Title("Evaluate Craniofacial Model")
    .Category("CranioFace")
    .Version("0.1.0")
    .Description("Evaluates the skull-face model of a cohort folder (same layout as BuildCraniofacialModel). "
                 "Writes into the output folder: reconstruction_error_vs_modes.csv, loo_per_subject.csv (with one "
                 "mean_error_<region> column per face Region label), loo_summary.csv, compactness.csv, "
                 "generalization.csv, specificity.csv and mean_loo_error.vtk (point data MeanError, "
                 "MeanPredictedStd). The folder appears complete or not at all.")
    .Contributor("CranioFace developers")
    .License("Apache 2.0");

  m.Group("Input/Output", "Cohort and results");
  m.AddDirectory("cohortDirectory", "Cohort folder").Index(0);
  m.AddDirectory("outputDirectory", "Results folder").Index(1).Output();
  m.AddBoolean("groundTruth", "Ground-truth meshes")
    .LongFlag("groundTruth")
    .Description("Read the HeadPhantom ground truth *_template.vtk instead of the fitted meshes");

  m.Group("Model", "As in BuildCraniofacialModel");
  m.AddStringEnumeration("alignment", "Alignment", { "similarity", "rigid", "none" }).LongFlag("alignment");
  m.AddDouble("retainedVariance", "Retained variance")
    .LongFlag("retainedVariance")
    .Default(1.0)
    .Constraints(0.01, 1.0, 0.01);
  m.AddInteger("numberOfModes", "Number of modes")
    .LongFlag("numberOfModes")
    .Default(0)
    .Constraints(0, 10000, 1)
    .Description("Fixed number of modes of each leave-one-out model; 0 = by retained variance");
  m.AddStringEnumeration("missingData", "Missing data", { "minimalFittingVolume", "ppca" }).LongFlag("missingData");
  m.AddStringEnumeration("method", "Prediction method", { "posterior", "leastSquares", "pls" }).LongFlag("method");
  m.AddBoolean("noSkullWarp", "Without skull warp")
    .LongFlag("noSkullWarp")
    .Description("posterior: predict without the skull warp (the thin-plate spline carrying the skull's residual "
                 "onto the face)");
  m.AddInteger("specificitySamples", "Specificity samples")
    .LongFlag("specificitySamples")
    .Default(100)
    .Constraints(1, 100000, 1);
  m.AddInteger("calibrationFolds", "Calibration folds")
    .LongFlag("calibrationFolds")
    .Default(5)
    .Constraints(0, 100, 1)
    .Description("posterior: each left-out model calibrated by this many folds of cross-validation on the other "
                 "subjects, as BuildCraniofacialModel does (0 = the reconstructor's in-sample fallback); "
                 "leave-one-out when the other subjects are fewer than the folds, none below 4 of them");

  m.AddReturnInteger("numberOfSubjects", "Subjects");
  m.AddReturnDouble("looMeanError", "Leave-one-out face error (mm)");
  m.AddReturnDouble("meanFaceLooError", "Leave-one-out error of the mean face (mm)");
  m.AddReturnDouble("looWithin2Sd", "Fraction of face vertices within 2 predicted std");

  return cf::cli::Run(argc, argv, m, [](cf::cli::Context & ctx) {
    itk::Object::GlobalWarningDisplayOff();
    ctx.StartStage("Read cohort", "Subject meshes");
    cf::ShapeSampleSet::Pointer samples = cf::ReadCraniofacialCohort(
      ctx.GetString("cohortDirectory"), ctx.GetBoolean("groundTruth"), [&ctx](double f) { ctx.Progress(f); });
    ctx.EndStage();

    // Aligned once on the whole cohort, as in the paper.
    cf::ShapeSampleSet::ConstPointer aligned = samples.GetPointer();
    const std::string                alignment = ctx.GetString("alignment");
    auto                             procrustes = cf::GeneralizedProcrustesFilter::New();
    if (alignment != "none")
    {
      procrustes->SetInput(samples);
      // The whole skull, as ReconstructFace aligns a new skull to the model: the same frame for both.
      procrustes->SetAlignmentSegments({ "cranium", "mandible" });
      procrustes->SetScaling(alignment == "similarity");
      ctx.Observe(procrustes, "Procrustes alignment");
      procrustes->Update();
      aligned = procrustes->GetOutput();
    }
    const long long n = static_cast<long long>(samples->GetNumberOfSubjects());
    auto            estimator = cf::PCAShapeModelEstimator::New();
    const long long modes = ctx.GetInteger("numberOfModes");
    if (modes > 0)
    {
      if (modes > n - 2)
      {
        cfThrowMacro("numberOfModes: " << modes << " modes need " << modes + 2
                                       << " subjects for leave-one-out models, the cohort has " << n);
      }
      estimator->SetModeSelection(cf::PCAShapeModelEstimator::ModeSelectionType::NumberOfModes);
      estimator->SetNumberOfModes(static_cast<unsigned>(modes));
    }
    else
    {
      estimator->SetRetainedVariance(ctx.GetDouble("retainedVariance"));
    }
    estimator->SetMissingDataMethod(ctx.GetString("missingData") == "ppca"
                                      ? cf::PCAShapeModelEstimator::MissingDataMethodType::PPCA
                                      : cf::PCAShapeModelEstimator::MissingDataMethodType::MinimalFittingVolume);
    estimator->SetInput(aligned);
    ctx.Observe(estimator, "PCA");
    estimator->Update();
    cf::ShapeModel::Pointer model = estimator->GetOutput();
    // Evaluation needs the samples on the model's representer (a subset under minimal fitting volume).
    cf::ShapeSampleSet::Pointer onModel = cf::MapSamplesToRepresenter(*aligned, model->GetRepresenter());

    const std::filesystem::path out = ctx.OutputPath("outputDirectory");
    ctx.StartStage("Reconstruction error vs modes");
    cf::ComputeReconstructionErrorVersusModes(*model, *onModel, "face")
      .Write((out / "reconstruction_error_vs_modes.csv").string());
    ctx.EndStage();
    ctx.StartStage("Compactness");
    cf::ComputeCompactness(*model).Write((out / "compactness.csv").string());
    ctx.EndStage();

    auto looEstimator = cf::PCAShapeModelEstimator::New();
    looEstimator->SetModeSelection(estimator->GetModeSelection());
    looEstimator->SetNumberOfModes(estimator->GetNumberOfModes());
    looEstimator->SetRetainedVariance(estimator->GetRetainedVariance());
    looEstimator->SetMissingDataMethod(estimator->GetMissingDataMethod());
    ctx.StartStage("Generalisation");
    cf::ComputeGeneralization(*aligned, looEstimator, "face").Write((out / "generalization.csv").string());
    ctx.EndStage();
    ctx.StartStage("Specificity");
    cf::ComputeSpecificity(*model, *onModel, "face", 0, static_cast<unsigned>(ctx.GetInteger("specificitySamples")))
      .Write((out / "specificity.csv").string());
    ctx.EndStage();

    auto              reconstructor = cf::FaceFromSkullReconstructor::New();
    const std::string method = ctx.GetString("method");
    reconstructor->SetMethod(method == "leastSquares" ? cf::FaceFromSkullReconstructor::MethodType::LeastSquares
                             : method == "pls"        ? cf::FaceFromSkullReconstructor::MethodType::PartialLeastSquares
                                                      : cf::FaceFromSkullReconstructor::MethodType::Posterior);
    reconstructor->SetSkullWarp(!ctx.GetBoolean("noSkullWarp"));
    const long long requested = method == "posterior" ? ctx.GetInteger("calibrationFolds") : 0;
    if (requested == 1)
    {
      cfThrowMacro("calibrationFolds: 1 (0 = none, or at least 2 folds)");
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
    ctx.StartStage("Leave-one-out face prediction");
    cf::FacePredictionEvaluation loo =
      cf::EvaluateLeaveOneOutFacePrediction(*aligned, looEstimator, reconstructor, folds);
    ctx.EndStage();
    loo.PerSubject.Write((out / "loo_per_subject.csv").string());
    loo.Summary.Write((out / "loo_summary.csv").string());
    cf::WriteMesh(loo.ErrorMesh, (out / "mean_loo_error.vtk").string());

    const double looError = loo.Summary.GetNumber(0, "mean_error_mm");
    const double meanFaceError = LeaveOneOutMeanFaceError(*aligned);
    ctx.SetReturn("numberOfSubjects", n);
    ctx.SetReturn("looMeanError", looError);
    ctx.SetReturn("meanFaceLooError", meanFaceError);
    double       within = std::numeric_limits<double>::quiet_NaN();
    const auto & columns = loo.Summary.GetColumns();
    if (std::find(columns.begin(), columns.end(), "within_2sd") != columns.end() &&
        !loo.Summary.Get(0, "within_2sd").empty())
    {
      within = loo.Summary.GetNumber(0, "within_2sd");
    }
    ctx.SetReturn("looWithin2Sd", within);
    std::cout << "EvaluateCraniofacialModel: " << n << " subjects, leave-one-out face error " << looError
              << " mm (mean face " << meanFaceError << " mm)" << std::endl;
    return 0;
  });
}
