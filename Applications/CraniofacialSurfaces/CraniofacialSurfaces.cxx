// CraniofacialSurfaces: extracts the cranium, mandible and outer skin of a head CT as triangle meshes.
// A thin shell over cf::CraniofacialSurfacesFilter (Modules/Surface); user guide:
// Documentation/CraniofacialSurfaces.md.
#include "cfCLIModule.h"
#include "cfCLIOptionGroups.h"
#include "cfCraniofacialSurfacesFilter.h"
#include "cfClosedBiteSplit.h"
#include "cfImageIO.h"
#include "cfMacro.h"
#include "cfMeshIO.h"

#include <type_traits>

namespace
{
cf::cli::ModuleDescription
Describe()
{
  const auto                 defaults = cf::CraniofacialSurfacesFilter<itk::Image<short, 3>>::New();
  cf::cli::ModuleDescription m("CraniofacialSurfaces");
  cf::cli::DescribeCranioFaceModule(
    m,
    "Craniofacial Surfaces",
    "Extracts the cranium, the mandible and the outer skin of a head CT as triangle meshes "
    "(iso-surfaces with sub-voxel accuracy in physical LPS millimetres). Bone and skin thresholds "
    "are in Hounsfield units; for uncalibrated data they are mapped through the air and "
    "soft-tissue peaks of the histogram. The mandible is separated automatically where it is "
    "disconnected from the cranium at the bone threshold or after a small erosion; otherwise "
    "give a cutting plane or seed points.");

  m.Group("Input/Output", "The CT volume and the meshes to write");
  m.AddImage("inputVolume", "Input CT volume")
    .Index(0)
    .Description("Head CT (NRRD, MetaImage, NIfTI or a DICOM folder), one scalar component, 3D");
  cf::cli::AddDICOMSeriesOption(m);
  cf::cli::AddMeshOutput(m, "craniumMesh", "Cranium")
    .LongFlag("cranium")
    .Description("Cranium surface (the skull without the mandible), written by extension");
  cf::cli::AddMeshOutput(m, "mandibleMesh", "Mandible")
    .LongFlag("mandible")
    .Description("Mandible surface; when the mandible cannot be separated the run fails (nothing is written) "
                 "and asks for a cutting plane or seeds");
  cf::cli::AddMeshOutput(m, "skinMesh", "Skin")
    .LongFlag("skin")
    .Description("Outer skin surface (no airways or internal cavities)");

  m.Group("Thresholds", "Iso-values of bone and skin");
  m.AddStringEnumeration("thresholdMode", "Threshold mode", { "auto", "fixed", "otsu" })
    .LongFlag("thresholdMode")
    .Default("auto")
    .Description("auto: the thresholds below in Hounsfield units; for uncalibrated data (1st percentile "
                 "above -500) mapped linearly so that the air peak is -1000 HU and the soft-tissue peak 0 HU. "
                 "fixed: the thresholds below in the data's own units. otsu: a three-class Otsu split of the "
                 "histogram");
  cf::cli::AddCTThresholdOptions(m);

  m.Group("Mandible", "Separation of the mandible from the cranium");
  m.AddStringEnumeration("mandibleMethod", "Mandible method", { "automatic", "plane" })
    .LongFlag("mandibleMethod")
    .Default("automatic")
    .Description("automatic: disconnected bone component or erosion; plane: bone on the side of the cutting "
                 "plane's normal is mandible");
  m.AddInteger("maximumErosionRadius", "Maximum erosion radius")
    .LongFlag("maximumErosionRadius")
    .Default(static_cast<int>(defaults->GetMaximumErosionRadius()))
    .Constraints(0, 10, 1)
    .Description("Largest erosion (voxels) tried to separate touching jaws");
  m.AddPoint("mandibleSeeds", "Mandible seeds")
    .LongFlag("mandibleSeeds")
    .Multiple()
    .Description("Points on the mandible (LPS); they choose the mandible among the separated parts");
  m.AddPoint("mandiblePlaneOrigin", "Cutting plane point")
    .LongFlag("mandiblePlaneOrigin")
    .Description("A point of the cutting plane (plane method), LPS mm");
  m.AddDoubleVector("mandiblePlaneNormal", "Cutting plane normal")
    .LongFlag("mandiblePlaneNormal")
    .Default(cf::cli::AsDoubleVector(defaults->GetMandiblePlaneNormal()))
    .Description("Normal of the cutting plane, pointing toward the mandible (LPS)");
  m.AddDirectory("templateDirectory", "Templates folder")
    .LongFlag("templates")
    .Description("Generic templates (HeadPhantom --templates): when the image shows no gap between the jaws (teeth in "
                 "occlusion, condyles in their fossae), the cranium and mandible templates are fitted onto the skull "
                 "together and split it");

  m.Group("Skin", "Outer skin options", true);
  m.AddDouble("skinOpeningRadius", "Opening radius")
    .LongFlag("skinOpeningRadius")
    .Default(defaults->GetSkinOpeningRadius())
    .Constraints(0.0, 20.0, 0.5)
    .Description("Opening (mm) before keeping the largest tissue part: detaches what touches the head through "
                 "parts thinner than twice this (head-rest, couch pad, tubes, wires); 0 = none");
  m.AddDouble("skinReachFromBone", "Reach from the bone")
    .LongFlag("skinReachFromBone")
    .Default(defaults->GetSkinMaximumDistanceFromBone())
    .Constraints(0.0, 200.0, 1.0)
    .Description("A thin part the opening detaches goes only when it reaches farther than this (mm) from the bone "
                 "(a head-rest, a tube out of the mouth); ears and nostril rims stay. 0 = every detached part goes");
  m.AddBoolean("clipSkin", "Keep skin above a plane").LongFlag("clipSkin").Default(false);
  m.AddPoint("skinPlaneOrigin", "Skin plane point").LongFlag("skinPlaneOrigin").Description("LPS mm");
  m.AddDoubleVector("skinPlaneNormal", "Skin plane normal")
    .LongFlag("skinPlaneNormal")
    .Default(cf::cli::AsDoubleVector(defaults->GetSkinPlaneNormal()))
    .Description("Points toward the part kept (LPS; 0,0,1 keeps what is superior)");

  m.Group("Clean-up", "Smoothing and decimation", true);
  m.AddInteger("smoothingIterations", "Smoothing iterations")
    .LongFlag("smoothingIterations")
    .Default(static_cast<int>(defaults->GetSmoothingIterations()))
    .Constraints(0, 200, 1)
    .Description("Windowed-sinc smoothing order (does not shrink); 0 = none");
  m.AddDouble("smoothingPassBand", "Smoothing pass band")
    .LongFlag("smoothingPassBand")
    .Default(defaults->GetSmoothingPassBand())
    .Constraints(0.001, 1.999, 0.01);
  m.AddInteger("craniumVertices", "Cranium vertices")
    .LongFlag("craniumVertices")
    .Default(static_cast<long long>(defaults->GetCraniumTargetNumberOfPoints()))
    .Description("Decimate the cranium to about this many vertices; 0 = full resolution");
  m.AddInteger("mandibleVertices", "Mandible vertices")
    .LongFlag("mandibleVertices")
    .Default(static_cast<long long>(defaults->GetMandibleTargetNumberOfPoints()));
  m.AddInteger("skinVertices", "Skin vertices")
    .LongFlag("skinVertices")
    .Default(static_cast<long long>(defaults->GetSkinTargetNumberOfPoints()));

  m.AddReturnInteger("craniumVertexCount", "Vertices of the cranium");
  m.AddReturnInteger("mandibleVertexCount", "Vertices of the mandible (0 when not separated)");
  m.AddReturnInteger("skinVertexCount", "Vertices of the skin");
  m.AddReturnDouble("boneThresholdUsed", "Bone threshold used (data units)");
  m.AddReturnDouble("skinThresholdUsed", "Skin threshold used (data units)");
  m.AddReturnString("mandibleSeparation", "How the mandible was separated");
  m.AddReturnDouble("softTissueDepth", "Median depth of the bone under the skin (mm)");
  return m;
}

template <typename TImage>
int
Extract(cf::cli::Context & ctx)
{
  using FilterType = cf::CraniofacialSurfacesFilter<TImage>;
  const std::string input = ctx.GetString("inputVolume");
  ctx.PlanStages({ { "Reading", 1 }, { "Craniofacial surfaces", 6 }, { "Split by the templates", 6 } }); // rough shares
  ctx.StartStage("Reading", input);
  auto image = cf::ReadImage<TImage>(input, ctx.GetString("seriesUID"));
  ctx.EndStage();

  auto f = FilterType::New();
  f->SetInput(image);
  f->SetInputName(input);
  f->ReleaseIntermediateDataOn(); // one run: keep the peak memory near the CT plus the meshes
  f->ReleaseInputDataOn();        // the skin stage may take over the CT's buffer: nothing reads it afterwards
  const std::string mode = ctx.GetString("thresholdMode");
  f->SetThresholdMode(mode == "fixed" ? FilterType::ThresholdModeType::Fixed
                                      : (mode == "otsu" ? FilterType::ThresholdModeType::Otsu
                                                        : FilterType::ThresholdModeType::Automatic));
  cf::cli::ApplyCTThresholdOptions(ctx, *f);
  const bool plane = ctx.GetString("mandibleMethod") == "plane";
  f->SetMandibleMethod(plane ? FilterType::MandibleMethodType::CuttingPlane
                             : FilterType::MandibleMethodType::Automatic);
  f->SetMaximumErosionRadius(static_cast<unsigned int>(ctx.GetInteger("maximumErosionRadius")));
  if (ctx.IsSet("mandibleSeeds"))
  {
    f->SetMandibleSeeds(cf::cli::GetItkPoints(ctx, "mandibleSeeds"));
  }
  if (plane)
  {
    ctx.RequireSet("mandiblePlaneOrigin",
                   "--mandibleMethod plane needs --mandiblePlaneOrigin (a point of the cutting plane)");
    f->SetMandiblePlaneOrigin(cf::cli::GetItkPoint(ctx, "mandiblePlaneOrigin"));
    f->SetMandiblePlaneNormal(cf::cli::GetItkVector(ctx, "mandiblePlaneNormal"));
  }
  f->SetSkinOpeningRadius(ctx.GetDouble("skinOpeningRadius"));
  f->SetSkinMaximumDistanceFromBone(ctx.GetDouble("skinReachFromBone"));
  if (ctx.GetBoolean("clipSkin"))
  {
    ctx.RequireSet("skinPlaneOrigin", "--clipSkin needs --skinPlaneOrigin (a point of the plane)");
    f->SetClipSkin(true);
    f->SetSkinPlaneOrigin(cf::cli::GetItkPoint(ctx, "skinPlaneOrigin"));
    f->SetSkinPlaneNormal(cf::cli::GetItkVector(ctx, "skinPlaneNormal"));
  }
  f->SetSmoothingIterations(static_cast<unsigned int>(ctx.GetInteger("smoothingIterations")));
  f->SetSmoothingPassBand(ctx.GetDouble("smoothingPassBand"));
  for (const char * name : { "craniumVertices", "mandibleVertices", "skinVertices" })
  {
    if (ctx.GetInteger(name) < 0)
    {
      cfThrowMacro("--" << name << ": must not be negative");
    }
  }
  f->SetCraniumTargetNumberOfPoints(ctx.GetInteger("craniumVertices"));
  f->SetMandibleTargetNumberOfPoints(ctx.GetInteger("mandibleVertices"));
  f->SetSkinTargetNumberOfPoints(ctx.GetInteger("skinVertices"));

  const cf::FieldOfView field = cf::FieldOfViewOfImage(*image); // before the skin stage may take the CT's buffer
  ctx.Observe(f, "Craniofacial surfaces", "bone, mandible and skin surfaces");
  f->Update();

  cf::BoneSeparation bone{ f->GetCraniumOutput(),
                           f->GetMandibleOutput(),
                           cf::MandibleSeparationImageFilter<TImage>::SeparationTypeName(f->GetSeparationMethod()) };
  auto               split = cf::TemplateBoneSplitFilter::New();
  if (bone.Mandible->GetNumberOfPoints() == 0 && ctx.IsSet("templateDirectory") &&
      ctx.IsAnySet({ "mandibleMesh", "craniumMesh" }))
  {
    const auto templates = cf::CraniofacialTemplates::Read(ctx.GetString("templateDirectory"));
    ctx.Observe(split, "Split by the templates", "cranium and mandible templates fitted onto the closed skull");
    bone = cf::SplitClosedBite(*split, bone, f->GetOtherBoneOutput(), templates, field, input);
  }
  if (bone.Mandible->GetNumberOfPoints() == 0 && ctx.IsSet("mandibleMesh"))
  {
    // Writing a cranium that still holds the jaw under the name of a separated cranium, or an empty mandible,
    // would only move the failure downstream; the run fails as a whole (nothing is written) and says how to
    // proceed. Without --mandible the run succeeds and mandibleSeparation reports "not separated".
    cfThrowMacro(input << ": the mandible could not be separated from the cranium at bone threshold "
                       << f->GetChosenBoneThreshold() << " (erosion up to " << ctx.GetInteger("maximumErosionRadius")
                       << " voxels); give --templates (the templates split a closed bite), --mandibleMethod plane "
                          "with --mandiblePlaneOrigin, or --mandibleSeeds, or leave out --mandible");
  }
  if (ctx.IsSet("craniumMesh"))
  {
    cf::WriteMesh(bone.Cranium, ctx.OutputPath("craniumMesh"));
  }
  if (ctx.IsSet("mandibleMesh"))
  {
    cf::WriteMesh(bone.Mandible, ctx.OutputPath("mandibleMesh"));
  }
  if (ctx.IsSet("skinMesh"))
  {
    cf::WriteMesh(f->GetSkinOutput(), ctx.OutputPath("skinMesh"));
  }
  ctx.SetReturn("craniumVertexCount", bone.Cranium->GetNumberOfPoints());
  ctx.SetReturn("mandibleVertexCount", bone.Mandible->GetNumberOfPoints());
  ctx.SetReturn("skinVertexCount", f->GetSkinOutput()->GetNumberOfPoints());
  ctx.SetReturn("boneThresholdUsed", f->GetChosenBoneThreshold());
  ctx.SetReturn("skinThresholdUsed", f->GetChosenSkinThreshold());
  ctx.SetReturn("mandibleSeparation", bone.Method);
  ctx.SetReturn("softTissueDepth", f->GetSoftTissueDepth());
  return 0;
}
} // namespace

int
main(int argc, char * argv[])
{
  const auto description = Describe();
  return cf::cli::Run(argc, argv, description, [](cf::cli::Context & ctx) {
    if (!ctx.IsAnySet({ "craniumMesh", "mandibleMesh", "skinMesh" }))
    {
      cfThrowMacro("no output requested: give --cranium, --mandible and/or --skin");
    }
    return cf::VisitCTImageType(ctx.GetString("inputVolume"), ctx.GetString("seriesUID"), [&ctx](auto * image) {
      return Extract<std::remove_pointer_t<decltype(image)>>(ctx);
    });
  });
}
