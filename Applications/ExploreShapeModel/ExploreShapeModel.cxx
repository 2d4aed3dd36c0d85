// ExploreShapeModel: any statistical shape model file (ours or statismo's) -> its mean and mean ± k·σ of chosen
// modes as meshes, the explained variance per mode as a table and a plot, and for a skull-face model the face that
// goes with each skull mode (3D Slicer CLI module).
#include "cfCLIModule.h"
#include "cfCLIOptionGroups.h"
#include "cfFacePredictionCalibrationHDF5IO.h"
#include "cfMeshIO.h"
#include "cfShapeModelModesFiles.h"

#include <filesystem>
#include <string>
#include <vector>

int
main(int argc, char * argv[])
{
  auto                       modes = cf::ShapeModelModes::New(); // the defaults
  cf::cli::ModuleDescription m("ExploreShapeModel");
  cf::cli::DescribeCranioFaceModule(
    m,
    "Explore Shape Model",
    "Looks inside a statistical shape model file (BuildCraniofacialModel's, or any statismo model): the "
    "mean, and the mean minus and plus k standard deviations along a mode, as meshes; the variance each "
    "mode explains as a table and a plot; a folder with the mean and both sides of the first modes. For "
    "a skull-face model, the modes of the skull alone and the face predicted for the skull at mean ± k "
    "standard deviations. Modes are numbered from 1 (mode 1 has the largest variance). A model of "
    "several segments gives one mesh with all of them and the point array Segment (--segments to choose).");

  m.Group("Input/Output", "Model and what to write");
  m.AddFile("inputModel", "Model (.h5)")
    .Index(0)
    .FileExtensions(".h5")
    .Description("A statismo model file: BuildCraniofacialModel's, FitCraniofacialCohort's, statismo's or scalismo's");
  cf::cli::AddMeshOutput(m, "outputMean", "Mean").LongFlag("mean").Description("The model's mean shape");
  cf::cli::AddMeshOutput(m, "outputMinus", "Mean - k sd")
    .LongFlag("modeMinus")
    .Description("The mean minus k standard deviations along --mode");
  cf::cli::AddMeshOutput(m, "outputPlus", "Mean + k sd")
    .LongFlag("modePlus")
    .Description("The mean plus k standard deviations along --mode");
  cf::cli::AddTableOutput(m, "varianceTable", "Explained variance")
    .Description("CSV: mode, variance (mm²), standard deviation (mm), explained fraction, cumulative fraction");
  m.AddFile("variancePlot", "Explained variance plot")
    .LongFlag("variancePlot")
    .Output()
    .FileExtensions(".svg")
    .Description("SVG: each mode's explained fraction (bars) and the cumulative fraction (line)");
  m.AddDirectory("outputDirectory", "Modes folder")
    .LongFlag("outputDirectory")
    .Output()
    .Description("For batch use: mean, mode_NN_minusKsd and mode_NN_plusKsd of the first --numberOfModes modes (or "
                 "--modes), variance.csv and variance.svg; for a skull-face model also skullmode_NN_{minus,plus}Ksd_"
                 "{skull,face} and skull_variance.csv. Names sort in reading order");

  m.Group("Modes", "Which modes and how far");
  m.AddInteger("mode", "Mode")
    .LongFlag("mode")
    .Default(static_cast<long long>(modes->GetMode()))
    .Constraints(1, 10000, 1)
    .Description("The mode of --modeMinus/--modePlus and, for the skull outputs, the skull mode (from 1)");
  m.AddDouble("standardDeviations", "k (standard deviations)")
    .LongFlag("standardDeviations")
    .Default(modes->GetStandardDeviations())
    .Description("How far either side of the mean, in standard deviations of the mode (> 0)");
  m.AddInteger("numberOfModes", "Modes in the folder")
    .LongFlag("numberOfModes")
    .Default(static_cast<long long>(modes->GetNumberOfModes()))
    .Constraints(1, 10000, 1)
    .Description("--outputDirectory: the first modes written (fewer when the model has fewer)");
  m.AddIntegerVector("modes", "Mode list")
    .LongFlag("modes")
    .Description("--outputDirectory: these modes instead of the first --numberOfModes (e.g. 1,2,5)");
  m.AddStringVector("segments", "Segments")
    .LongFlag("segments")
    .Description("Only these segments in the model meshes (e.g. face); default all, side by side in one mesh");
  m.AddStringEnumeration("meshFormat", "Folder mesh format", { "vtk", "vtp", "stl", "ply", "obj" })
    .LongFlag("meshFormat")
    .Description("--outputDirectory: the meshes' file format");

  m.Group("Skull and face", "For a skull-face model: the skull's own modes and the face predicted for them");
  cf::cli::AddMeshOutput(m, "outputSkullMinus", "Skull - k sd")
    .LongFlag("skullMinus")
    .Description("The mean skull minus k standard deviations along skull mode --mode (all bone segments)");
  cf::cli::AddMeshOutput(m, "outputSkullPlus", "Skull + k sd")
    .LongFlag("skullPlus")
    .Description("The mean skull plus k standard deviations along skull mode --mode");
  cf::cli::AddMeshOutput(m, "outputFaceMinus", "Face of skull - k sd")
    .LongFlag("faceMinus")
    .Description("The face predicted for --skullMinus (with PredictedStd for posterior)");
  cf::cli::AddMeshOutput(m, "outputFacePlus", "Face of skull + k sd")
    .LongFlag("facePlus")
    .Description("The face predicted for --skullPlus");
  cf::cli::AddTableOutput(m, "skullVarianceTable", "Skull explained variance")
    .Description("CSV like --varianceTable for the skull's modes");
  cf::cli::AddPredictionMethodOption(m);

  m.Group("Results", "Figures of the model");
  m.AddReturnInteger("modelModes", "Modes of the model");
  m.AddReturnDouble("totalVariance", "Total variance (mm²)");
  m.AddReturnDouble("modeStandardDeviation", "Standard deviation of --mode (mm)");
  m.AddReturnDouble("modeExplainedFraction", "Explained fraction of --mode");

  return cf::cli::Run(argc, argv, m, [&modes](cf::cli::Context & ctx) {
    // The viewer's faces are illustrations: the reconstructor's calibration warnings would repeat for every face.
    itk::Object::GlobalWarningDisplayOff();
    ctx.StartStage("Read model");
    const std::string                            modelFile = ctx.GetString("inputModel");
    std::optional<cf::FacePredictionCalibration> calibration;
    cf::ShapeModel::Pointer model = cf::FacePredictionCalibrationHDF5IO::ReadAnyModel(modelFile, calibration);
    modes->SetModel(model, modelFile);
    modes->SetStandardDeviations(ctx.GetDouble("standardDeviations"));
    modes->SetMode(static_cast<unsigned>(ctx.GetInteger("mode")));
    modes->SetNumberOfModes(static_cast<unsigned>(ctx.GetInteger("numberOfModes")));
    if (ctx.IsSet("segments"))
    {
      modes->SetSegments(ctx.GetStringVector("segments"));
    }
    std::vector<unsigned> list;
    if (ctx.IsSet("modes"))
    {
      for (const long long j : ctx.GetIntegerVector("modes"))
      {
        list.push_back(j < 1 ? 0u : static_cast<unsigned>(j));
      }
    }
    const unsigned mode = modes->GetMode();
    const double   k = modes->GetStandardDeviations();
    modes->RequireMode(mode);
    const std::vector<unsigned> batch = modes->GetBatchModes(list);
    const auto                  variances = modes->GetModeVariances();

    // Skull modes: asked for explicitly (a one-segment model is an error), or in the folder of a skull-face model.
    const bool skullAsked = ctx.IsAnySet(
      { "outputSkullMinus", "outputSkullPlus", "outputFaceMinus", "outputFacePlus", "skullVarianceTable" });
    cf::SkullFaceModes::Pointer skull;
    if (skullAsked || ctx.IsSet("outputDirectory"))
    {
      try
      {
        skull = cf::SkullFaceModes::New();
        skull->SetModel(model, modelFile, calibration);
        skull->GetReconstructor()->SetMethod(cf::FacePredictionMethodFromName(ctx.GetString("method")));
        if (skullAsked)
        {
          skull->RequireSkullMode(mode);
        }
      }
      catch (const itk::ExceptionObject &)
      {
        if (skullAsked)
        {
          throw;
        }
        skull = nullptr; // a folder of a model without a skull holds the model's modes only
      }
    }
    ctx.EndStage();

    ctx.StartStage("Write meshes");
    const std::string title = std::filesystem::path(modelFile).filename().string();
    if (ctx.IsSet("outputMean"))
    {
      cf::WriteModelShape(*modes, modes->MakeMesh(model->GetMean()), ctx.OutputPath("outputMean"));
    }
    if (ctx.IsSet("outputMinus"))
    {
      cf::WriteModelShape(*modes, modes->MakeMesh(modes->GetModeShape(mode, -k)), ctx.OutputPath("outputMinus"));
    }
    if (ctx.IsSet("outputPlus"))
    {
      cf::WriteModelShape(*modes, modes->MakeMesh(modes->GetModeShape(mode, k)), ctx.OutputPath("outputPlus"));
    }
    if (ctx.IsSet("varianceTable"))
    {
      cf::ModeVarianceTable(variances).Write(ctx.OutputPath("varianceTable"));
    }
    if (ctx.IsSet("variancePlot"))
    {
      cf::WriteModeVariancePlot(variances, title + ": explained variance", ctx.OutputPath("variancePlot"));
    }
    const auto pathIfSet = [&ctx](const char * name) { return ctx.IsSet(name) ? ctx.OutputPath(name) : std::string(); };
    if (skullAsked)
    {
      cf::WriteSkullModeShapes(*modes, *skull, mode, -k, pathIfSet("outputSkullMinus"), pathIfSet("outputFaceMinus"));
      cf::WriteSkullModeShapes(*modes, *skull, mode, k, pathIfSet("outputSkullPlus"), pathIfSet("outputFacePlus"));
      if (ctx.IsSet("skullVarianceTable"))
      {
        cf::ModeVarianceTable(cf::ComputeModeVariances(skull->GetSkullVariance()))
          .Write(ctx.OutputPath("skullVarianceTable"));
      }
    }
    if (ctx.IsSet("outputDirectory"))
    {
      cf::WriteModesFolder(
        *modes, skull, batch, ctx.OutputPath("outputDirectory"), "." + ctx.GetString("meshFormat"), title);
    }
    ctx.EndStage();

    ctx.SetReturn("modelModes", static_cast<long long>(model->GetNumberOfModes()));
    ctx.SetReturn("totalVariance", model->GetVariance().sum());
    ctx.SetReturn("modeStandardDeviation", variances[mode - 1].StandardDeviation);
    ctx.SetReturn("modeExplainedFraction", variances[mode - 1].ExplainedFraction);
    return 0;
  });
}
