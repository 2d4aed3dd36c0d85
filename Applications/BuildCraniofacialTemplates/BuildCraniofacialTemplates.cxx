// BuildCraniofacialTemplates: templates (cranium, mandible, face, landmarks, face regions) from a reference subject of
// the user's own, a CT or its surfaces, in the folder format every --templates option reads. A thin shell over
// cf::CraniofacialTemplateBuilder (Modules/Pipeline); user guide: Documentation/BuildCraniofacialTemplates.md.
#include "cfCLIModule.h"
#include "cfCLIOptionGroups.h"
#include "cfCraniofacialTemplateBuilder.h"
#include "cfImageIO.h"
#include "cfLandmarkIO.h"
#include "cfMacro.h"
#include "cfMeshIO.h"

#include <algorithm>
#include <string>

int
main(int argc, char * argv[])
{
  // The defaults shown by --help and Slicer are the library object's.
  auto builder = cf::CraniofacialTemplateBuilder::New();
  auto surfaces = builder->GetFittingFilter()->GetSurfacesFilter();

  cf::cli::ModuleDescription m("BuildCraniofacialTemplates");
  cf::cli::DescribeCranioFaceModule(
    m,
    "Build Craniofacial Templates",
    "Builds a templates folder (cranium, mandible and face template meshes, landmarks, face regions) from a "
    "reference subject of your own: a CT volume, or its cranium, mandible and skin meshes. The generic templates "
    "are fitted onto the subject; the face is cut out of the skin where the fitted generic face covers it; each "
    "part is remeshed to template resolution (near-isotropic triangles, vertices on the subject's surface, by "
    "default the generic templates' vertex counts); landmarks and face regions are carried over from the fitted "
    "generic templates. The folder is what every --templates option reads (FitCraniofacialCohort, "
    "ReconstructFace, HeadPhantom's format).");

  m.Group("Input/Output", "The reference subject, the generic templates and the new templates folder");
  m.AddDirectory("outputDirectory", "Output templates folder")
    .Index(0)
    .Output()
    .Description("Where the new templates are written; must not exist or be empty (written under a temporary name "
                 "and renamed when complete)");
  m.AddImage("inputVolume", "Reference CT")
    .LongFlag("inputVolume")
    .Description("The reference subject's head CT (Hounsfield units); alternatively give the three meshes");
  cf::cli::AddDICOMSeriesOption(m);
  cf::cli::AddMeshFile(m, "craniumMesh", "Cranium mesh")
    .LongFlag("cranium")
    .Description("The reference subject's cranium surface in LPS millimetres (e.g. from CraniofacialSurfaces)");
  cf::cli::AddMeshFile(m, "mandibleMesh", "Mandible mesh")
    .LongFlag("mandible")
    .Description("The reference subject's mandible surface");
  cf::cli::AddMeshFile(m, "skinMesh", "Skin mesh")
    .LongFlag("skin")
    .Description("The reference subject's skin surface (the whole head, or at least the face)");
  m.AddDirectory("templateDirectory", "Generic templates folder")
    .LongFlag("templates")
    .Description("Required: the generic templates whose landmarks, regions and vertex counts are carried over "
                 "(HeadPhantom --templates writes one)");
  cf::cli::AddLandmarkFile(m, "subjectLandmarks", "Subject landmarks")
    .LongFlag("subjectLandmarks")
    .Description("Optional: the reference subject's landmarks (Slicer .mrk.json or .fcsv); they guide the fits and "
                 "give the new templates' landmarks for the labels the generic templates have");
  m.AddStringEnumeration("meshFormat", "Mesh format", { ".vtk", ".vtp", ".ply" })
    .LongFlag("meshFormat")
    .Description("File format of the template meshes (all three keep the face regions)");

  m.Group("Templates", "Resolution of the new templates and the face cut");
  m.AddInteger("craniumVertices", "Cranium vertices")
    .LongFlag("craniumVertices")
    .Default(static_cast<long long>(builder->GetCraniumNumberOfPoints()))
    .Constraints(0, 1000000, 100)
    .Description("Vertices of the new cranium template (within 3 %); 0 = as many as the generic one");
  m.AddInteger("mandibleVertices", "Mandible vertices")
    .LongFlag("mandibleVertices")
    .Default(static_cast<long long>(builder->GetMandibleNumberOfPoints()))
    .Constraints(0, 1000000, 100)
    .Description("Vertices of the new mandible template; 0 = as many as the generic one");
  m.AddInteger("faceVertices", "Face vertices")
    .LongFlag("faceVertices")
    .Default(static_cast<long long>(builder->GetFaceNumberOfPoints()))
    .Constraints(0, 1000000, 100)
    .Description("Vertices of the new face template; 0 = as many as the generic one");
  m.AddDouble("faceCutDistance", "Face cut distance")
    .LongFlag("faceCutDistance")
    .Default(builder->GetFaceCutDistance())
    .Constraints(0.1, 50.0, 0.5)
    .Description("Skin within this distance (mm) of the fitted generic face, and not next to its border, becomes "
                 "the new face template");
  m.AddStringEnumeration("start", "Start", { "search", "centroids", "identity" })
    .LongFlag("start")
    .Default(cf::RegistrationStartName(builder->GetStart()))
    .Description("How the generic cranium template's fit starts without landmarks (the mandible and face start "
                 "from its pose). search: finds the pose from any position and orientation; centroids: moves the "
                 "template's centroid onto the part's; identity: the meshes as they are");

  m.Group("Surfaces", "Iso-values of bone and skin in the CT (Hounsfield units)");
  cf::cli::AddCTThresholdOptions(m);

  m.Group("Checks", "When an input is refused", true);
  m.AddDouble("maximumSizeRatio", "Maximum size ratio")
    .LongFlag("maximumSizeRatio")
    .Default(builder->GetMaximumSizeRatio())
    .Constraints(1.0, 100.0, 0.1)
    .Description("A part may be at most this many times larger or smaller than the generic template (catches "
                 "metres, centimetres and meshes that are not head parts)");
  m.AddDouble("minimumValidFraction", "Minimum valid fraction")
    .LongFlag("minimumValidFraction")
    .Default(builder->GetMinimumValidFraction())
    .Constraints(0.0, 1.0, 0.05)
    .Description("The generic template must fit the part with at least this fraction of valid vertices");
  m.AddDouble("maximumFitDistance", "Maximum fit distance")
    .LongFlag("maximumFitDistance")
    .Default(builder->GetMaximumFitDistance())
    .Constraints(0.01, 100.0, 0.1)
    .Description("... and at most this mean distance (mm)");
  m.AddInteger("threads", "Threads")
    .LongFlag("threads")
    .Default(static_cast<long long>(builder->GetNumberOfThreads()))
    .Constraints(0, 256, 1)
    .Description("Threads to use; 0 = all");

  m.AddReturnInteger("craniumVertexCount", "Vertices of the new cranium template");
  m.AddReturnInteger("mandibleVertexCount", "Vertices of the new mandible template");
  m.AddReturnInteger("faceVertexCount", "Vertices of the new face template");
  m.AddReturnInteger("landmarkCount", "Landmarks carried over");
  m.AddReturnDouble("craniumFitMeanDistance", "Mean distance of the generic cranium fitted onto the subject (mm)");
  m.AddReturnDouble("mandibleFitMeanDistance", "Mean distance of the generic mandible fitted onto the subject (mm)");
  m.AddReturnDouble("faceFitMeanDistance", "Mean distance of the generic face fitted onto the skin (mm)");

  return cf::cli::Run(argc, argv, m, [&builder, &surfaces](cf::cli::Context & ctx) {
    // Everything that can be checked without reading the inputs is checked first.
    if (!ctx.IsSet("templateDirectory"))
    {
      cfThrowMacro("--templates: the generic templates folder is required (HeadPhantom --templates <folder> writes "
                   "one)");
    }
    const char * meshes[] = { "craniumMesh", "mandibleMesh", "skinMesh" };
    const char * flags[] = { "--cranium", "--mandible", "--skin" };
    const int    given = ctx.IsSet(meshes[0]) + ctx.IsSet(meshes[1]) + ctx.IsSet(meshes[2]);
    if (ctx.IsSet("inputVolume") == (given > 0))
    {
      cfThrowMacro("give the reference subject as either --inputVolume or --cranium, --mandible and --skin");
    }
    for (int p = 0; p < 3 && given > 0; ++p)
    {
      if (!ctx.IsSet(meshes[p]))
      {
        cfThrowMacro(flags[p] << ": missing (the meshes come as three: --cranium, --mandible and --skin)");
      }
    }

    // Rough shares of a run's time (reading includes a CT's surfaces); fitting the generic templates dominates.
    ctx.PlanStages({ { "Reading", 3 }, { "Build templates", 20 }, { "Writing", 1 } });
    ctx.StartStage("Reading", "generic templates and the reference subject");
    builder->SetGenericTemplates(cf::CraniofacialTemplates::Read(ctx.GetString("templateDirectory")));
    if (ctx.IsSet("subjectLandmarks"))
    {
      cf::LandmarkList list;
      for (const auto & l : cf::ReadLandmarks(ctx.GetString("subjectLandmarks")))
      {
        list.push_back({ l.Label, l.Position });
      }
      builder->SetSubjectLandmarks(list);
    }
    std::string source;
    if (ctx.IsSet("inputVolume"))
    {
      source = ctx.GetString("inputVolume");
      builder->SetInputVolume(
        cf::ReadImage<cf::CraniofacialTemplateBuilder::ImageType>(source, ctx.GetString("seriesUID")));
      builder->SetInputVolumeName(source);
      cf::cli::ApplyCTThresholdOptions(ctx, *surfaces);
    }
    else
    {
      for (unsigned int p = 0; p < 3; ++p)
      {
        const auto        part = static_cast<cf::CraniofacialPart>(p);
        const std::string path = ctx.GetString(meshes[p]);
        builder->SetInputMesh(part, cf::ReadMesh(path)); // throws "<file>: <problem>" on empty, unreadable
        builder->SetInputName(part, path);
        source += (p ? ", " : "") + path;
      }
    }
    ctx.EndStage();

    builder->SetCraniumNumberOfPoints(ctx.GetInteger("craniumVertices"));
    builder->SetMandibleNumberOfPoints(ctx.GetInteger("mandibleVertices"));
    builder->SetFaceNumberOfPoints(ctx.GetInteger("faceVertices"));
    builder->SetFaceCutDistance(ctx.GetDouble("faceCutDistance"));
    builder->SetStart(cf::RegistrationStartFromName(ctx.GetString("start")));
    builder->SetMaximumSizeRatio(ctx.GetDouble("maximumSizeRatio"));
    builder->SetMinimumValidFraction(ctx.GetDouble("minimumValidFraction"));
    builder->SetMaximumFitDistance(ctx.GetDouble("maximumFitDistance"));
    builder->SetNumberOfThreads(static_cast<unsigned int>(ctx.GetInteger("threads")));
    ctx.Observe(builder, "Build templates", "Fit the generic templates, cut the face, remesh, carry landmarks over");
    builder->Update();

    ctx.StartStage("Writing", "templates folder");
    const auto & templates = builder->GetTemplates();
    templates.Write(ctx.OutputPath("outputDirectory"), ctx.GetString("meshFormat"), source);
    ctx.EndStage();

    const char * counts[] = { "craniumVertexCount", "mandibleVertexCount", "faceVertexCount" };
    const char * fits[] = { "craniumFitMeanDistance", "mandibleFitMeanDistance", "faceFitMeanDistance" };
    long long    landmarks = 0;
    for (unsigned int p = 0; p < 3; ++p)
    {
      const auto part = static_cast<cf::CraniofacialPart>(p);
      ctx.SetReturn(counts[p], static_cast<long long>(templates.Meshes[p]->GetNumberOfPoints()));
      ctx.SetReturn(fits[p], builder->GetFitSummary(part).TemplateToSubjectMean);
      landmarks += static_cast<long long>(templates.Landmarks[p].size());
    }
    ctx.SetReturn("landmarkCount", landmarks);
    return 0;
  });
}
