// TemplateMeshRegistration: fits a generic template mesh onto a subject's surface (dense correspondence).
// A thin shell over cf::MeshToMeshRegistrationFilter (Modules/Registration); user guide:
// Documentation/TemplateMeshRegistration.md.
#include "cfCLIModule.h"
#include "cfCLIOptionGroups.h"
#include "cfLandmarkIO.h"
#include "cfMacro.h"
#include "cfMeshIO.h"
#include "cfMeshToMeshRegistrationFilter.h"
#include "cfOctreeTrilinearTransform.h"
#include "cfStringUtilities.h"

#include "itkImageFileWriter.h"
#include "itkTransformFileWriter.h"

#include <cmath>
#include <iostream>
#include <string>

namespace
{
const char * const TransformExtensions = ".h5,.tfm";
const char * const FieldExtensions = ".nrrd,.nhdr,.nii.gz,.nii,.mha,.mhd,.h5";

cf::cli::ModuleDescription
Describe()
{
  cf::cli::ModuleDescription m("TemplateMeshRegistration");
  cf::cli::DescribeCranioFaceModule(
    m,
    "Template Mesh Registration",
    "Fits a generic template mesh (skull, mandible or face) onto a subject's surface, so that afterwards every "
    "subject is described by the template's vertices and triangles (dense correspondence). A similarity start "
    "(from paired landmarks when three or more are given) is followed by a hierarchy of trilinear deformations on "
    "an octree, found by Levenberg-Marquardt on a symmetric point-to-surface cost with an optional landmark term "
    "and a membrane regulariser. The fitted mesh carries per-vertex 'Distance' (mm to the subject surface) and "
    "'Valid' (0 where the subject has no surface, e.g. the vault missing from a scan) arrays.");

  m.Group("Input/Output", "The meshes, landmarks and results");
  cf::cli::AddMeshFile(m, "templateMesh", "Template mesh")
    .Index(0)
    .Description("Generic mesh to deform (triangles only); its vertices and triangles are kept");
  cf::cli::AddMeshFile(m, "subjectMesh", "Subject mesh")
    .Index(1)
    .Description("The subject's surface (e.g. from CraniofacialSurfaces); polygons are triangulated");
  cf::cli::AddLandmarkFile(m, "templateLandmarks", "Template landmarks")
    .LongFlag("templateLandmarks")
    .Description("Landmarks on the template (Slicer .mrk.json or .fcsv), paired with the subject's by label");
  cf::cli::AddLandmarkFile(m, "subjectLandmarks", "Subject landmarks")
    .LongFlag("subjectLandmarks")
    .Description("Landmarks on the subject, paired with the template's by label");
  cf::cli::AddMeshOutput(m, "fittedMesh", "Fitted mesh")
    .LongFlag("fittedMesh")
    .Description("The template deformed onto the subject, with point arrays Distance (mm) and Valid (0/1)");
  m.AddFile("outputTransform", "Octree transform file")
    .LongFlag("outputTransform")
    .Output()
    .FileExtensions(TransformExtensions)
    .Description("The fitted cf::OctreeTrilinearTransform (template space to subject space, LPS), written with "
                 "ITK's TransformFileWriter (.h5 or .tfm); CranioFace programs read it back. 3D Slicer does not "
                 "know this class: use the displacement field there");
  m.AddTransform("displacementField", "Displacement field (grid transform)")
    .LongFlag("displacementField")
    .Output()
    .Type("nonlinear")
    .FileExtensions(FieldExtensions)
    .Description("The fit sampled as a displacement field that 3D Slicer loads as a grid transform: grid in subject "
                 "space, vectors (LPS mm) from each subject-space point to the corresponding template point, i.e. "
                 "ITK's resampling convention with the subject fixed and the template moving. In Slicer, applying "
                 "it to the template model moves the template onto the subject. Image files (.nrrd, .nii.gz, .mha) "
                 "hold the vectors; .h5 holds an itk::DisplacementFieldTransform");
  m.AddDouble("displacementFieldSpacing", "Displacement field spacing")
    .LongFlag("displacementFieldSpacing")
    .Default(cf::OctreeTrilinearTransform::DefaultDisplacementFieldSpacing)
    .Constraints(0.1, 50.0, 0.1)
    .Description("Grid spacing (mm) of the displacement field; the grid covers the fitted template with a margin");

  cf::cli::AddRegistrationOptions(m);

  cf::cli::AddRegistrationReturnParameters(m);
  return m;
}

/** Writes the inverse of the fit sampled in subject space over the fitted template's box. */
void
WriteDisplacementField(cf::cli::Context & ctx, const cf::OctreeTrilinearTransform & transform,
                       const cf::TriangleMesh & fitted, const std::string & extension, unsigned int threads)
{
  ctx.StartStage("Displacement field", "inverse of the fit sampled in subject space");
  std::int64_t unconverged = 0;
  const auto   field = transform.ComputeInverseDisplacementFieldTransform(
    fitted.GetBounds(), ctx.GetDouble("displacementFieldSpacing"), threads, &unconverged);
  if (unconverged > 0)
  {
    std::cerr << "TemplateMeshRegistration: warning: the inverse did not converge at " << unconverged
              << " grid points (far from the template); they hold the closest Newton iterate\n";
  }
  const std::string path = ctx.OutputPath("displacementField");
  if (extension == ".h5")
  {
    auto writer = itk::TransformFileWriterTemplate<double>::New();
    writer->SetFileName(path);
    writer->SetInput(field);
    writer->Update();
  }
  else
  {
    using FieldType = cf::OctreeTrilinearTransform::DisplacementFieldTransformType::DisplacementFieldType;
    auto writer = itk::ImageFileWriter<FieldType>::New();
    writer->SetFileName(path);
    writer->SetInput(field->GetDisplacementField());
    writer->SetUseCompression(true);
    writer->Update();
  }
  ctx.EndStage();
}

int
Fit(cf::cli::Context & ctx)
{
  // Everything that can be checked without the meshes is checked first: a mistake costs no fitting time.
  if (!ctx.IsSet("fittedMesh") && !ctx.IsSet("outputTransform") && !ctx.IsSet("displacementField"))
  {
    cfThrowMacro("no output requested: give --fittedMesh, --outputTransform and/or --displacementField");
  }
  if (ctx.IsSet("templateLandmarks") != ctx.IsSet("subjectLandmarks"))
  {
    cfThrowMacro((ctx.IsSet("templateLandmarks") ? "--templateLandmarks needs --subjectLandmarks (paired by label)"
                                                 : "--subjectLandmarks needs --templateLandmarks (paired by label)"));
  }
  // The CLI library has checked each path's extension against its declared list.
  const std::string fieldExtension = cf::EndsWith(cf::ToLower(ctx.GetString("displacementField")), ".h5") ? ".h5" : "";
  const std::string templatePath = ctx.GetString("templateMesh");
  const std::string subjectPath = ctx.GetString("subjectMesh");
  // Rough shares of a run's time: the octree levels dominate.
  ctx.PlanStages({ { "Reading", 1 }, { "Template fitting", 20 }, { "Writing", 2 } });
  ctx.StartStage("Reading", "template and subject meshes");
  const auto        templ = cf::ReadTemplateMesh(templatePath); // throws "<file>: <problem>" naming what is wrong
  const auto        subject = cf::ReadMesh(subjectPath);
  cf::LandmarkList  movingLandmarks, fixedLandmarks;
  const std::string templateLandmarksPath = ctx.GetString("templateLandmarks");
  const std::string subjectLandmarksPath = ctx.GetString("subjectLandmarks");
  if (ctx.IsSet("templateLandmarks"))
  {
    movingLandmarks = cf::ReadLandmarks(templateLandmarksPath).GetLandmarks();
    fixedLandmarks = cf::ReadLandmarks(subjectLandmarksPath).GetLandmarks();
    if (movingLandmarks.empty())
    {
      cfThrowMacro(templateLandmarksPath << ": no landmarks");
    }
    if (fixedLandmarks.empty())
    {
      cfThrowMacro(subjectLandmarksPath << ": no landmarks");
    }
  }
  ctx.EndStage();

  const auto threads = static_cast<unsigned int>(ctx.GetInteger("threads"));
  auto       filter = cf::MeshToMeshRegistrationFilter::New();
  filter->SetMovingMesh(templ);
  filter->SetFixedMesh(subject);
  filter->SetMovingMeshName(templatePath);
  filter->SetFixedMeshName(subjectPath);
  filter->SetMovingLandmarks(movingLandmarks);
  filter->SetFixedLandmarks(fixedLandmarks);
  filter->SetMovingLandmarksName(templateLandmarksPath);
  filter->SetFixedLandmarksName(subjectLandmarksPath);
  cf::cli::ApplyRegistrationOptions(ctx, *filter);
  ctx.Observe(filter, "Template fitting", "similarity start and octree levels");
  filter->Update();
  if (!filter->GetUnpairedLandmarkLabels().empty())
  {
    std::string list;
    for (const auto & label : filter->GetUnpairedLandmarkLabels())
    {
      list += (list.empty() ? "" : ", ") + label;
    }
    std::cerr << "TemplateMeshRegistration: warning: landmarks without a partner, ignored: " << list << "\n";
  }

  const auto * fitted = filter->GetOutput();
  const auto * transform = filter->GetTransform();
  ctx.StartStage("Writing", "fitted mesh and transform");
  if (ctx.IsSet("fittedMesh"))
  {
    cf::WriteMesh(fitted, ctx.OutputPath("fittedMesh"));
  }
  if (ctx.IsSet("outputTransform"))
  {
    cf::OctreeTrilinearTransform::RegisterWithTransformFactory();
    auto writer = itk::TransformFileWriterTemplate<double>::New();
    writer->SetFileName(ctx.OutputPath("outputTransform"));
    writer->SetInput(transform);
    writer->Update();
  }
  ctx.EndStage();
  if (ctx.IsSet("displacementField"))
  {
    WriteDisplacementField(ctx, *transform, *fitted, fieldExtension, threads);
  }

  cf::cli::SetRegistrationReturnParameters(ctx, filter->GetSummary());
  return 0;
}
} // namespace

int
main(int argc, char * argv[])
{
  const auto description = Describe();
  return cf::cli::Run(argc, argv, description, Fit);
}
