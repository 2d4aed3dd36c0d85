// ReconstructFace: a skull-face model and a subject's skull (fitted cranium and mandible, raw skull surfaces, or
// the CT) -> the predicted face with its per-vertex uncertainty (3D Slicer CLI module).
#include "cfCLIModule.h"
#include "cfCLIOptionGroups.h"
#include "cfFaceFromSkullReconstructor.h"
#include "cfFacePredictionCalibrationHDF5IO.h"
#include "cfImageIO.h"
#include "cfLandmarkIO.h"
#include "cfMacro.h"
#include "cfMeshIO.h"
#include "cfSkullFaceModelSkull.h"

#include <filesystem>
#include <iostream>
#include <map>

int
main(int argc, char * argv[])
{
  cf::cli::ModuleDescription m("ReconstructFace");
  cf::cli::DescribeCranioFaceModule(
    m,
    "Reconstruct Face",
    "Predicts the face of a subject from its skull with a skull-face model (BuildCraniofacialModel). "
    "The skull is given as fitted meshes in dense correspondence with the model's templates "
    "(FitCraniofacialCohort, TemplateMeshRegistration), as raw skull surfaces (another vertex count: "
    "the templates are fitted onto them first, needs --templates), or as the CT (surfaces and "
    "template fits first, needs --templates). The skull is aligned to the model and the face "
    "comes out in the subject's frame, with point data PredictedStd (mm along the normal) for "
    "posterior.");

  m.Group("Input/Output", "Model, skull and face");
  m.AddFile("inputModel", "Model (.h5)").Index(0).FileExtensions(".h5");
  cf::cli::AddMeshOutput(m, "outputFace", "Predicted face").Index(1);
  cf::cli::AddMeshFile(m, "craniumMesh", "Cranium")
    .LongFlag("cranium")
    .Description("The subject's cranium: fitted (the model's vertex count) or a raw surface (with "
                 "--templates); or give --inputVolume instead");
  cf::cli::AddMeshFile(m, "mandibleMesh", "Mandible")
    .LongFlag("mandible")
    .Description("Optional, with --cranium: fitted or raw; without it the face is predicted from the cranium "
                 "alone");
  m.AddImage("inputVolume", "CT volume")
    .LongFlag("inputVolume")
    .Description("Instead of the meshes: the subject's head CT (a file or a DICOM folder); its cranium and mandible "
                 "are segmented and the templates fitted onto them (needs --templates)");
  cf::cli::AddDICOMSeriesOption(m);
  m.AddDirectory("templateDirectory", "Templates folder")
    .LongFlag("templates")
    .Description("The generic templates the model was built with (HeadPhantom --templates); needed for a CT or "
                 "raw skull surfaces");
  cf::cli::AddLandmarkFile(m, "landmarks", "Subject landmarks")
    .LongFlag("landmarks")
    .Description("Optional: the subject's landmarks (LPS or RAS file), guiding the template fits");
  cf::cli::AddMeshOutput(m, "outputCranium", "Fitted cranium")
    .LongFlag("outputCranium")
    .Description("Optional: the cranium the prediction used (fitted template)");
  cf::cli::AddMeshOutput(m, "outputMandible", "Fitted mandible")
    .LongFlag("outputMandible")
    .Description("Optional: the mandible the prediction used (fitted template)");

  m.Group("Surfaces", "CT iso-values (Hounsfield units), for --inputVolume", true);
  cf::cli::AddCTThresholdOptions(m);

  m.Group("Prediction", "Method");
  cf::cli::AddPredictionMethodOption(m);
  m.AddInteger("numberOfModes", "Number of modes")
    .LongFlag("numberOfModes")
    .Default(static_cast<long long>(cf::FaceFromSkullReconstructor::New()->GetNumberOfModes()))
    .Constraints(0, 10000, 1)
    .Description("Modes used; 0 = all of the model's");
  m.AddBoolean("noSkullWarp", "Without skull warp")
    .LongFlag("noSkullWarp")
    .Description("posterior: do not carry the skull's residual (what the modes do not explain) onto the face by the "
                 "thin-plate spline; use it for a model built with BuildCraniofacialModel --noSkullWarp");
  m.AddStringEnumeration("alignment", "Alignment to the model", { "similarity", "rigid", "none" })
    .LongFlag("alignment")
    .Description("How the skull is aligned to the model's mean skull before the prediction");

  m.Group("Covariates", "What is known of the subject besides the skull");
  cf::cli::AddCovariateOptions(m);
  cf::cli::AddPosteriorSampleOptions(m);

  m.AddReturnDouble("meanPredictedStd", "Mean predicted std (mm)");
  m.AddReturnDouble("mahalanobisDistance", "Mahalanobis distance of the skull");
  m.AddReturnDouble("skullResidualRMS", "Skull RMS residual (mm)");
  m.AddReturnBoolean("outsideModel", "Skull outside the model");

  return cf::cli::Run(argc, argv, m, [](cf::cli::Context & ctx) {
    // This CLI prints the reconstructor's warnings itself, in one line naming the input files (see the end).
    itk::Object::GlobalWarningDisplayOff();
    // Rough shares of a run's time: from a CT, its surfaces and the three template fits dominate.
    if (ctx.IsSet("inputVolume"))
    {
      ctx.PlanStages({ { "Read inputs", 1 },
                       { "Read CT", 2 },
                       { "Template fitting", 30 },
                       { "Face prediction", 3 },
                       { "Write face", 1 } });
    }
    else
    {
      ctx.PlanStages({ { "Read inputs", 1 }, { "Skull", 15 }, { "Face prediction", 3 }, { "Write face", 1 } });
    }
    ctx.StartStage("Read inputs");
    const std::string                             modelFile = ctx.GetString("inputModel");
    cf::FacePredictionCalibrationHDF5IO::Contents contents;
    cf::ShapeModel::Pointer      model = cf::FacePredictionCalibrationHDF5IO::Read(modelFile, contents);
    const cf::ShapeRepresenter * representer = model->GetRepresenter();
    cf::RequireSkullFaceModel(*representer, modelFile);
    auto reconstructor = cf::FaceFromSkullReconstructor::New();
    reconstructor->SetModel(model);
    reconstructor->SetCalibrations(contents.Calibrations);
    reconstructor->SetCovariateModel(contents.Covariates);
    const cf::FaceCovariateValues covariates = cf::cli::GetCovariates(ctx);
    try // before the skull's fits: a covariate the model lacks is known now
    {
      (contents.Covariates ? *contents.Covariates : cf::FaceCovariateModel()).RequireCovariates(covariates);
    }
    catch (const itk::ExceptionObject & e)
    {
      cfThrowMacro(modelFile << ": " << e.GetDescription());
    }
    reconstructor->SetCovariates(covariates);
    if (ctx.IsSet("craniumMesh") == ctx.IsSet("inputVolume"))
    {
      cfThrowMacro("give the skull as exactly one of --cranium (with optional --mandible) and --inputVolume");
    }
    if (ctx.IsSet("inputVolume") && ctx.IsSet("mandibleMesh"))
    {
      cfThrowMacro("--mandible: not with --inputVolume (the mandible is taken from the CT)");
    }
    const bool hasMandible = representer->GetSegmentIndex("mandible") >= 0;
    if (ctx.IsSet("mandibleMesh") && !hasMandible)
    {
      cfThrowMacro(modelFile << ": the model has no mandible, do not give one");
    }
    cf::CraniofacialTemplates templates;
    if (ctx.IsSet("templateDirectory"))
    {
      templates = cf::CraniofacialTemplates::Read(ctx.GetString("templateDirectory"));
    }
    const cf::LandmarkList landmarks =
      ctx.IsSet("landmarks") ? cf::ReadLandmarks(ctx.GetString("landmarks")).GetLandmarks() : cf::LandmarkList();
    std::vector<std::string>                         known{ "cranium" };
    std::map<std::string, cf::TriangleMesh::Pointer> skull;
    ctx.EndStage();
    if (ctx.IsSet("inputVolume"))
    {
      const std::string volume = ctx.GetString("inputVolume");
      if (!ctx.IsSet("templateDirectory"))
      {
        cfThrowMacro(volume << ": a CT needs the templates (--templates)");
      }
      cf::RequireModelTemplates(templates, *representer);
      using ImageType = itk::Image<short, 3>;
      auto fitter = cf::CraniofacialTemplateFittingFilter<ImageType>::New();
      ctx.StartStage("Read CT");
      fitter->SetInput(cf::ReadImage<ImageType>(volume, ctx.GetString("seriesUID")));
      ctx.EndStage();
      fitter->SetInputName(volume);
      fitter->SetTemplates(templates);
      fitter->SetSubjectLandmarks(landmarks);
      cf::cli::ApplyCTThresholdOptions(ctx, *fitter->GetSurfacesFilter());
      ctx.Observe(fitter, "Template fitting", "Surfaces, then the cranium, mandible and face templates");
      fitter->Update();
      skull = cf::ModelSkullSegments(*fitter, *representer);
    }
    else
    {
      // Fitted meshes pass through; onto a raw surface (another vertex count) the template is fitted first.
      auto fitter = cf::CraniofacialSurfacesFittingFilter::New();
      fitter->SetTemplates(templates);
      fitter->SetTemplatesName("the templates (--templates)");
      fitter->SetSubjectLandmarks(landmarks);
      for (const auto & [part, parameter] : { std::pair{ cf::CraniofacialPart::Cranium, "craniumMesh" },
                                              std::pair{ cf::CraniofacialPart::Mandible, "mandibleMesh" } })
      {
        if (ctx.IsSet(parameter))
        {
          fitter->SetSurface(part, cf::ReadMesh(ctx.GetString(parameter)), ctx.GetString(parameter));
        }
      }
      cf::SetModelFittedNumberOfPoints(*fitter, *representer);
      ctx.Observe(fitter, "Skull", "the templates fitted onto raw skull surfaces");
      fitter->Update();
      skull = cf::ModelSkullSegments(*fitter);
    }
    for (const auto & [segment, mesh] : skull)
    {
      reconstructor->SetSegmentInput(segment, mesh);
      if (segment != "cranium")
      {
        known.push_back(segment);
      }
    }
    reconstructor->SetKnownSegments(known);

    const std::string method = ctx.GetString("method");
    reconstructor->SetMethod(cf::FacePredictionMethodFromName(method));
    reconstructor->SetNumberOfModes(static_cast<unsigned>(ctx.GetInteger("numberOfModes")));
    reconstructor->SetSkullWarp(!ctx.GetBoolean("noSkullWarp"));
    const std::string alignment = ctx.GetString("alignment");
    reconstructor->SetAlignToModel(alignment != "none");
    reconstructor->SetAlignmentScaling(alignment == "similarity");
    cf::cli::ApplyPosteriorSampleOptions(ctx, *reconstructor);
    ctx.Observe(reconstructor, "Face prediction");
    reconstructor->Update();

    ctx.StartStage("Write face");
    cf::WriteMesh(reconstructor->GetOutput(), ctx.OutputPath("outputFace"));
    cf::cli::WritePosteriorSamples(
      ctx, *reconstructor, std::filesystem::path(ctx.GetString("outputFace")).extension().string());
    for (const auto & [segment, parameter] : std::vector<std::pair<std::string, std::string>>{
           { "cranium", "outputCranium" }, { "mandible", "outputMandible" } })
    {
      if (ctx.IsSet(parameter))
      {
        if (skull.count(segment) == 0)
        {
          cfThrowMacro("--" << parameter << ": no " << segment << " was given or fitted");
        }
        cf::WriteMesh(skull[segment], ctx.OutputPath(parameter));
      }
    }
    ctx.EndStage();

    ctx.SetReturn("meanPredictedStd", reconstructor->GetMeanPredictedStd());
    ctx.SetReturn("mahalanobisDistance", reconstructor->GetMahalanobisDistance());
    ctx.SetReturn("skullResidualRMS", reconstructor->GetSkullResidualRMS());
    ctx.SetReturn("outsideModel", reconstructor->GetOutsideModel());
    if (reconstructor->GetMethod() == cf::FaceFromSkullReconstructor::MethodType::Posterior &&
        !reconstructor->GetUsedModelCalibration())
    {
      std::cerr << "ReconstructFace: warning: " << modelFile << ": "
                << (!contents.Calibrations.empty()
                      ? std::string("its prediction calibration was made for other settings (segments, modes, "
                                    "--noSkullWarp or covariates)")
                      : std::string("no prediction calibration (BuildCraniofacialModel --calibrationFolds)"))
                << "; noise variance from the in-sample leave-one-out, the predicted std is too small" << std::endl;
    }
    for (const auto & warning : reconstructor->GetCovariateWarnings())
    {
      std::cerr << "ReconstructFace: warning: " << modelFile << ": " << warning << std::endl;
    }
    if (reconstructor->GetOutsideModel())
    {
      std::cerr << "ReconstructFace: warning: "
                << ctx.GetString(ctx.IsSet("inputVolume") ? "inputVolume" : "craniumMesh")
                << ": the skull lies far outside the model (Mahalanobis distance "
                << reconstructor->GetMahalanobisDistance() << ", skull RMS residual "
                << reconstructor->GetSkullResidualRMS() << " mm); the face is unreliable" << std::endl;
    }
    return 0;
  });
}
