// FitCraniofacialCohort: a cohort of head CTs and the generic templates -> the templates fitted onto every subject
// (cranium.vtk, mandible.vtk, face.vtk, fit.json per subject), resumable, in parallel over subjects; optionally the
// skull-face model of the subjects fitted (3D Slicer CLI module).
#include "cfCLIModule.h"
#include "cfCLIOptionGroups.h"
#include "cfCraniofacialCohortFitter.h"
#include "cfCraniofacialCohortReader.h"
#include "cfCraniofacialModelBuilder.h"
#include "cfFacePredictionCalibrationHDF5IO.h"
#include "cfMacro.h"

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

int
main(int argc, char * argv[])
{
  cf::cli::ModuleDescription m("FitCraniofacialCohort");
  cf::cli::DescribeCranioFaceModule(
    m,
    "Fit Craniofacial Cohort",
    "Fits the generic cranium, mandible and face templates onto every CT of a cohort (surfaces, then three "
    "template fits) and writes one folder per subject with cranium.vtk, mandible.vtk, face.vtk and fit.json, "
    "ready for BuildCraniofacialModel. Input: a folder whose entries are CT files, DICOM series folders or "
    "HeadPhantom subject folders (ct.nrrd or ct_dicom/), or a text file listing CT paths. Completed subjects "
    "of an earlier run are reused (an interrupted run resumes); a subject that fails is listed with its reason "
    "in failures.csv and the others continue. Exits non-zero only when no subject could be fitted "
    "(or the model cannot be built).");

  m.Group("Input/Output", "Cohort, templates and output");
  m.AddDirectory("outputDirectory", "Output folder")
    .Index(0)
    .Description("An existing folder; one sub-folder per subject is written here, earlier results are reused");
  m.AddDirectory("inputDirectory", "Cohort folder")
    .LongFlag("inputDirectory")
    .Description("Entries: CT files (.nrrd, .nhdr, .mha, .mhd, .nii, .nii.gz), DICOM series folders, HeadPhantom "
                 "subject folders (ct.nrrd or ct_dicom/); hidden entries and other files are ignored");
  m.AddFile("inputList", "Cohort list")
    .LongFlag("inputList")
    .Description("Instead of --inputDirectory: a text file with one CT file or folder per line (relative to the "
                 "list's folder; # comments)");
  m.AddDirectory("templateDirectory", "Templates folder")
    .LongFlag("templates")
    .Description("Required: the generic templates (HeadPhantom --templates)");
  m.AddFile("outputModel", "Model (.h5)")
    .LongFlag("outputModel")
    .Output()
    .FileExtensions(".h5")
    .Description("Optional: the skull-face model (BuildCraniofacialModel's defaults) of the subjects fitted");
  cf::cli::AddCohortCovariatesOption(m);
  m.AddBoolean("useLandmarks", "Use subject landmarks")
    .LongFlag("useLandmarks")
    .Description("Guide the fits with each subject's landmarks.mrk.json (or <name>.mrk.json beside a CT file) when "
                 "present");

  m.Group("Surfaces", "Iso-values of bone and skin (Hounsfield units)");
  cf::cli::AddCTThresholdOptions(m);

  m.Group("Execution", "Parallelism", true);
  m.AddInteger("threads", "Subjects in parallel")
    .LongFlag("threads")
    .Default(static_cast<long long>(cf::CraniofacialCohortFitter::New()->GetNumberOfWorkers()))
    .Constraints(0, 256, 1)
    .Description("Subjects fitted at a time, each single-threaded (0 = one per core); results do not depend on it");

  m.AddReturnInteger("numberOfSubjectsFitted", "Subjects fitted in this run");
  m.AddReturnInteger("numberOfSubjectsReused", "Subjects reused from an earlier run");
  m.AddReturnInteger("numberOfSubjectsFailed", "Subjects that failed (see failures.csv)");

  return cf::cli::Run(argc, argv, m, [](cf::cli::Context & ctx) {
    if (!ctx.IsSet("templateDirectory"))
    {
      cfThrowMacro("--templates: the templates folder is required (HeadPhantom --templates <folder> writes one)");
    }
    if (ctx.IsSet("inputDirectory") == ctx.IsSet("inputList"))
    {
      cfThrowMacro("give the cohort as exactly one of --inputDirectory and --inputList");
    }
    const std::string input = ctx.GetString(ctx.IsSet("inputDirectory") ? "inputDirectory" : "inputList");
    const std::string out = ctx.GetString("outputDirectory");
    auto              fitter = cf::CraniofacialCohortFitter::New();
    std::vector<cf::CraniofacialCohortSubject> subjects;
    for (auto s : cf::CraniofacialCohortFitter::FindSubjects(input))
    {
      std::error_code ec;
      if (std::filesystem::equivalent(s.ImagePath, out, ec))
      {
        continue; // the output folder inside the cohort folder is not a DICOM subject
      }
      if (!ctx.GetBoolean("useLandmarks"))
      {
        s.LandmarksPath.clear();
      }
      subjects.push_back(s);
    }
    fitter->SetSubjects(subjects);
    fitter->SetTemplates(cf::CraniofacialTemplates::Read(ctx.GetString("templateDirectory")));
    fitter->SetOutputDirectory(out);
    fitter->SetNumberOfWorkers(static_cast<unsigned>(ctx.GetInteger("threads")));
    cf::cli::ApplyCTThresholdOptions(ctx, *fitter);
    fitter->SetProgressCallback([&ctx](const cf::CraniofacialCohortProgress & p) {
      ctx.Progress(double(p.Done) / double(p.Total));
      if (ctx.IsQuiet())
      {
        return;
      }
      std::ostringstream line;
      line << "FitCraniofacialCohort: [" << p.Done << "/" << p.Total << "] " << p.Last->Name << ": ";
      switch (p.Last->Status)
      {
        case cf::CraniofacialCohortOutcome::StatusType::Fitted:
          line << "fitted in " << std::fixed << std::setprecision(1) << p.Last->Seconds << " s";
          break;
        case cf::CraniofacialCohortOutcome::StatusType::Reused:
          line << "reused";
          break;
        case cf::CraniofacialCohortOutcome::StatusType::Failed:
          line << "FAILED: " << p.Last->Reason;
          break;
      }
      if (p.Done < p.Total && p.RemainingSeconds > 0.0)
      {
        line << std::fixed << std::setprecision(0) << "; about " << p.RemainingSeconds << " s left";
      }
      std::cout << line.str() << std::endl;
    });
    // Rough shares of a run's time: fitting the subjects dominates.
    std::vector<cf::cli::StageWeight> plan{ { "Fit subjects", 100 } };
    if (ctx.IsSet("outputModel"))
    {
      plan.insert(plan.end(),
                  { { "Read fitted cohort", 1 },
                    { "Procrustes alignment", 0.5 },
                    { "PCA", 0.5 },
                    { "Calibrate face prediction", 5 },
                    { "Write model", 0.2 } });
    }
    ctx.PlanStages(plan);
    ctx.StartStage("Fit subjects", "Surfaces and template fits, per subject");
    fitter->Run();
    ctx.EndStage();

    using Status = cf::CraniofacialCohortOutcome::StatusType;
    const auto fitted = fitter->GetNumberOf(Status::Fitted);
    const auto reused = fitter->GetNumberOf(Status::Reused);
    const auto failed = fitter->GetNumberOf(Status::Failed);
    ctx.SetReturn("numberOfSubjectsFitted", static_cast<long long>(fitted));
    ctx.SetReturn("numberOfSubjectsReused", static_cast<long long>(reused));
    ctx.SetReturn("numberOfSubjectsFailed", static_cast<long long>(failed));
    if (fitted + reused == 0)
    {
      cfThrowMacro(input << ": no subject could be fitted (" << failed << " failed, see " << out << "/failures.csv)");
    }
    if (!ctx.IsQuiet())
    {
      std::cout << "FitCraniofacialCohort: " << fitted << " fitted, " << reused << " reused, " << failed << " failed"
                << (failed ? " (see " + out + "/failures.csv)" : std::string()) << std::endl;
    }

    // The subjects' covariates (--covariates, or HeadPhantom's subject.json) go beside the fits, where
    // BuildCraniofacialModel finds them.
    std::vector<std::string> sources, names;
    for (const auto & o : fitter->GetOutcomes())
    {
      if (o.Status != Status::Failed)
      {
        const auto it = std::find_if(
          subjects.begin(), subjects.end(), [&o](const cf::CraniofacialCohortSubject & s) { return s.Name == o.Name; });
        sources.push_back(it != subjects.end() && !it->GroundTruthFolder.empty() ? it->GroundTruthFolder
                                                                                 : out + "/" + o.Name);
        names.push_back(o.Name);
      }
    }
    // Not the output folder's own table of an earlier run: it need not cover this run's subjects.
    const cf::CohortCovariates covariates = cf::cli::ReadCohortCovariates(ctx, sources, false);
    if (!covariates.Values.empty())
    {
      cf::WriteFaceCovariateTable(out + "/" + cf::CohortCovariatesFileName, names, covariates.Values);
    }

    if (ctx.IsSet("outputModel"))
    {
      ctx.StartStage("Read fitted cohort", "Subject meshes");
      // The subjects of this cohort only (the output folder may hold others); failed ones have no folder.
      std::vector<std::string> folders;
      for (const auto & o : fitter->GetOutcomes())
      {
        if (o.Status != Status::Failed)
        {
          folders.push_back(out + "/" + o.Name);
        }
      }
      cf::ShapeSampleSet::Pointer samples =
        cf::ReadCraniofacialCohort(folders, false, [&ctx](double f) { ctx.Progress(f); });
      ctx.EndStage();
      const cf::CraniofacialModelResult model = cf::BuildCraniofacialShapeModel(
        samples, covariates.Values, cf::CraniofacialModelOptions(), [&ctx](itk::Object * o, const std::string & s) {
          ctx.Observe(o, s);
        });
      ctx.StartStage("Write model");
      cf::FacePredictionCalibrationHDF5IO::Write(model.Model, model.GetFileContents(), ctx.OutputPath("outputModel"));
      ctx.EndStage();
      if (!ctx.IsQuiet())
      {
        std::cout << "FitCraniofacialCohort: model of " << model.NumberOfSubjects << " subjects, "
                  << model.Model->GetNumberOfModes() << " modes";
        if (model.Calibration)
        {
          std::cout << ", cross-validated face error " << model.Calibration->MeanError << " mm";
        }
        std::cout << std::endl;
      }
      if (!model.Calibration && !model.CalibrationNote.empty())
      {
        std::cerr << "FitCraniofacialCohort: warning: " << model.CalibrationNote << std::endl;
      }
    }
    return 0;
  });
}
