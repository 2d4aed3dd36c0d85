// BuildCraniofacialModel: a cohort folder of fitted cranium / mandible / face meshes -> statismo .h5 skull-face
// model (3D Slicer CLI module).
#include "cfCLIModule.h"
#include "cfCLIOptionGroups.h"
#include "cfCraniofacialCohortReader.h"
#include "cfCraniofacialModelBuilder.h"
#include "cfFacePredictionCalibrationHDF5IO.h"
#include "cfMacro.h"

int
main(int argc, char * argv[])
{
  cf::cli::ModuleDescription m("BuildCraniofacialModel");
  cf::cli::DescribeCranioFaceModule(
    m,
    "Build Craniofacial Model",
    "Statistical skull-face model (PCA, statismo .h5) from a cohort folder with one sub-folder per "
    "subject holding its fitted cranium.vtk, mandible.vtk and face.vtk in dense correspondence (with "
    "--groundTruth: a HeadPhantom cohort's cranium_template.vtk, mandible_template.vtk, "
    "face_template.vtk).");

  m.Group("Input/Output", "Cohort and model");
  m.AddDirectory("cohortDirectory", "Cohort folder")
    .Index(0)
    .Description("One sub-folder per subject (hidden folders are skipped)");
  m.AddFile("outputModel", "Model (.h5)").Index(1).Output().FileExtensions(".h5");
  cf::cli::AddCohortReadingOptions(m);

  cf::cli::AddModelOptions(m);

  m.Group("Prediction", "Calibration of face prediction");
  m.AddInteger("calibrationFolds", "Calibration folds")
    .LongFlag("calibrationFolds")
    .Default(cf::cli::DefaultCalibrationFolds())
    .Constraints(0, 100, 1)
    .Description("k-fold cross-validation on the cohort's meshes that chooses the posterior's noise variance and "
                 "scales its predicted uncertainty (stored in the model, used by ReconstructFace); 0 = none");
  m.AddBoolean("noSkullWarp", "Without skull warp")
    .LongFlag("noSkullWarp")
    .Description("Calibrate predictions without the skull warp (the thin-plate spline that carries the skull's "
                 "residual, unexplained by the modes, onto the face; ReconstructFace must then be run with "
                 "--noSkullWarp too)");

  m.AddReturnInteger("numberOfSubjects", "Subjects");
  m.AddReturnInteger("numberOfModesUsed", "Modes in the model");
  m.AddReturnDouble("retainedVarianceFraction", "Fraction of the sample variance retained");
  m.AddReturnDouble("predictionNoiseVariance", "Posterior noise variance (mm², cross-validated; -1 = none)");
  m.AddReturnDouble("crossValidatedFaceError", "Cross-validated mean face error (mm; -1 = not calibrated)");

  return cf::cli::Run(argc, argv, m, [](cf::cli::Context & ctx) {
    // Rough shares of a run's time (the calibration's cross-validation dominates); stage names as the builder
    // reports them.
    ctx.PlanStages({ { "Read cohort", 2 },
                     { "Procrustes alignment", 1 },
                     { "PCA", 1 },
                     { "Calibrate face prediction", 10 },
                     { "Write model", 1 } });
    const auto [samples, covariates] = cf::cli::ReadCohort(ctx);

    const cf::CraniofacialModelOptions options = cf::cli::GetModelOptions(ctx);
    const cf::CraniofacialModelResult  result = cf::BuildCraniofacialShapeModel(
      samples, covariates.Values, options, [&ctx](itk::Object * o, const std::string & stage) {
        ctx.Observe(o, stage);
      });
    cf::ShapeModel * model = result.Model;

    ctx.StartStage("Write model");
    cf::FacePredictionCalibrationHDF5IO::Write(model, result.GetFileContents(), ctx.OutputPath("outputModel"));
    ctx.EndStage();

    const double retained = result.RetainedVarianceFraction;
    ctx.SetReturn("numberOfSubjects", static_cast<long long>(samples->GetNumberOfSubjects()));
    ctx.SetReturn("numberOfModesUsed", static_cast<long long>(model->GetNumberOfModes()));
    ctx.SetReturn("retainedVarianceFraction", retained);
    std::cout << "BuildCraniofacialModel: " << samples->GetNumberOfSubjects() << " subjects, "
              << model->GetNumberOfModes() << " modes, " << retained * 100.0 << " % of the variance" << std::endl;
    if (result.Covariates)
    {
      std::cout << "  covariates from " << covariates.Source << ": " << *result.Covariates << std::endl;
      const auto & errors = result.CovariateNoiseVarianceErrors;
      for (size_t v = 0; v < errors.size(); ++v)
      {
        std::cout << (v == 0 ? "  noise variance chosen by cross-validation, face error given all covariates:" : ",")
                  << " " << cf::FaceCovariateDesign::NoiseVarianceCandidates()[v] << " -> " << errors[v] << " mm"
                  << (v + 1 == errors.size() ? "\n" : "");
      }
    }
    if (!result.CovariateNote.empty())
    {
      std::cerr << "BuildCraniofacialModel: warning: " << covariates.Source << ": " << result.CovariateNote
                << std::endl;
    }
    if (result.Calibration)
    {
      const auto & c = *result.Calibration;
      ctx.SetReturn("predictionNoiseVariance", c.NoiseVariance);
      ctx.SetReturn("crossValidatedFaceError", c.MeanError);
      std::cout << "  face prediction, " << c.NumberOfFolds << "-fold cross-validated: mean error " << c.MeanError
                << " mm (least squares " << c.LeastSquaresMeanError << " mm), noise variance " << c.NoiseVariance
                << " mm², uncertainty scale " << c.UncertaintyScale << ", " << c.FractionWithin2Sd * 100.0
                << " % of vertices within 2 sd" << std::endl;
      for (size_t i = 1; i < result.Calibrations.size(); ++i)
      {
        const auto & g = result.Calibrations[i];
        std::cout << "    given";
        for (const auto & name : g.KnownCovariates)
        {
          std::cout << ' ' << name;
        }
        std::cout << ": mean error " << g.MeanError << " mm, noise variance " << g.NoiseVariance
                  << " mm², uncertainty scale " << g.UncertaintyScale << ", " << g.FractionWithin2Sd * 100.0
                  << " % within 2 sd" << std::endl;
      }
    }
    else
    {
      ctx.SetReturn("predictionNoiseVariance", -1.0);
      ctx.SetReturn("crossValidatedFaceError", -1.0);
      if (!result.CalibrationNote.empty())
      {
        std::cerr << "BuildCraniofacialModel: warning: " << result.CalibrationNote << std::endl;
      }
    }
    return 0;
  });
}
