// TemplateMeshRegistration: fits a generic template mesh onto a subject's surface (dense correspondence).
// A thin shell over cf::MeshToMeshRegistrationFilter (Modules/Registration); user guide:
// Documentation/TemplateMeshRegistration.md.
#include "cfCLIModule.h"
#include "cfLandmarkIO.h"
#include "cfMacro.h"
#include "cfMeshIO.h"
#include "cfMeshToMeshRegistrationFilter.h"
#include "cfOctreeTrilinearTransform.h"

#include "itkImageFileWriter.h"
#include "itkTransformFileWriter.h"

#include <vtkCellArray.h>
#include <vtkOBJReader.h>
#include <vtkPLYReader.h>
#include <vtkPolyData.h>
#include <vtkPolyDataReader.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataReader.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iostream>
#include <set>
#include <string>

namespace
{
const char * const MeshExtensions = ".vtk,.vtp,.stl,.ply,.obj";
const char * const TransformExtensions = ".h5,.tfm";
const char * const FieldExtensions = ".nrrd,.nhdr,.nii.gz,.nii,.mha,.mhd,.h5";

cf::cli::ModuleDescription
Describe()
{
  cf::cli::ModuleDescription m("TemplateMeshRegistration");
  // Every default is the filter's (one source of truth).
  const auto defaults = cf::MeshToMeshRegistrationFilter::New();
  m.Title("Template Mesh Registration")
    .Category("CranioFace")
    .Description(
      "Fits a generic template mesh (skull, mandible or face) onto a subject's surface, so that afterwards every "
      "subject is described by the template's vertices and triangles (dense correspondence). A similarity start "
      "(from paired landmarks when three or more are given) is followed by a hierarchy of trilinear deformations on "
      "an octree, found by Levenberg-Marquardt on a symmetric point-to-surface cost with an optional landmark term "
      "and a membrane regulariser. The fitted mesh carries per-vertex 'Distance' (mm to the subject surface) and "
      "'Valid' (0 where the subject has no surface, e.g. the vault missing from a scan) arrays.")
    .Version("0.1.0")
    .Contributor("CranioFace developers")
    .License("Apache-2.0");

  m.Group("Input/Output", "The meshes, landmarks and results");
  m.AddGeometry("templateMesh", "Template mesh")
    .Index(0)
    .FileExtensions(MeshExtensions)
    .Description("Generic mesh to deform (triangles only); its vertices and triangles are kept");
  m.AddGeometry("subjectMesh", "Subject mesh")
    .Index(1)
    .FileExtensions(MeshExtensions)
    .Description("The subject's surface (e.g. from CraniofacialSurfaces); polygons are triangulated");
  m.AddPointFile("templateLandmarks", "Template landmarks")
    .LongFlag("templateLandmarks")
    .FileExtensions(".mrk.json,.fcsv,.json")
    .Description("Landmarks on the template (Slicer .mrk.json or .fcsv), paired with the subject's by label");
  m.AddPointFile("subjectLandmarks", "Subject landmarks")
    .LongFlag("subjectLandmarks")
    .FileExtensions(".mrk.json,.fcsv,.json")
    .Description("Landmarks on the subject, paired with the template's by label");
  m.AddGeometry("fittedMesh", "Fitted mesh")
    .LongFlag("fittedMesh")
    .Output()
    .FileExtensions(MeshExtensions)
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
    .Default(2.0)
    .Constraints(0.1, 50.0, 0.1)
    .Description("Grid spacing (mm) of the displacement field; the grid covers the fitted template with a margin");

  m.Group("Registration", "The deformation and the cost");
  m.AddInteger("levels", "Octree levels")
    .LongFlag("levels")
    .Default(static_cast<int>(defaults->GetNumberOfLevels()))
    .Constraints(0, 8, 1)
    .Description("Levels of trilinear deformation (0: similarity only; level l has 2^l cubes per axis over the "
                 "template's box); finer levels are added only where points are farther than the refinement "
                 "distance");
  m.AddInteger("iterationsPerLevel", "Iterations per level")
    .LongFlag("iterationsPerLevel")
    .Default(static_cast<int>(defaults->GetMaximumIterationsPerLevel()))
    .Constraints(1, 200, 1)
    .Description("Maximum Levenberg-Marquardt iterations per level");
  m.AddInteger("similarityIterations", "Similarity iterations")
    .LongFlag("similarityIterations")
    .Default(static_cast<int>(defaults->GetSimilarityIterations()))
    .Constraints(0, 200, 1)
    .Description("ICP iterations of the similarity start");
  m.AddStringEnumeration("matching", "Matching", { "symmetric", "one-sided" })
    .LongFlag("matching")
    .Default(defaults->GetSymmetric() ? "symmetric" : "one-sided")
    .Description("symmetric: template-to-subject plus subject-to-template distances (keeps a sparse template "
                 "from collapsing onto part of the subject); one-sided: template-to-subject only (the paper's "
                 "cost)");
  m.AddDouble("symmetricWeight", "Symmetric weight")
    .LongFlag("symmetricWeight")
    .Default(defaults->GetSymmetricWeight())
    .Constraints(0.0, 100.0, 0.1)
    .Description("Weight of the subject-to-template term");
  m.AddDouble("landmarkWeight", "Landmark weight")
    .LongFlag("landmarkWeight")
    .Default(defaults->GetLandmarkWeight())
    .Constraints(0.0, 1000.0, 0.5)
    .Description("Weight of the paired-landmark term at the first level (mean squared distance, like the surface "
                 "terms)");
  m.AddDouble("landmarkWeightDecay", "Landmark weight decay")
    .LongFlag("landmarkWeightDecay")
    .Default(defaults->GetLandmarkWeightDecay())
    .Constraints(0.0, 1.0, 0.05)
    .Description("Factor applied to the landmark weight at each finer level (the weight decreases over the fit)");
  m.AddDouble("regularization", "Regulariser weight")
    .LongFlag("regularization")
    .Default(defaults->GetRegularizationWeight())
    .Constraints(0.0, 1000.0, 0.1)
    .Description("Weight of the membrane regulariser (smoothness of the deformation) at the first level");
  m.AddDouble("levelRegularizationFactor", "Regulariser factor per level")
    .LongFlag("levelRegularizationFactor")
    .Default(defaults->GetLevelRegularizationFactor())
    .Constraints(0.0, 1.0, 0.05)
    .Description("Factor applied to the regulariser at each finer level (smaller cubes may deform more)");
  m.AddInteger("subjectPoints", "Subject points")
    .LongFlag("subjectPoints")
    .Default(static_cast<int>(defaults->GetMaximumNumberOfSubjectPoints()))
    .Constraints(0, 10000000, 1000)
    .Description("Subject points (evenly subsampled) in the subject-to-template term; 0 = all");
  m.AddBoolean("rigid", "Rigid start").LongFlag("rigid").Description("Rigid (6 dof) start instead of similarity (7)");
  m.AddStringEnumeration("start", "Start", { "search", "centroids", "identity" })
    .LongFlag("start")
    .Default(cf::RegistrationStartName(defaults->GetStart()))
    .Description("How the fit starts when fewer than three landmarks pair. search: finds the template's pose on the "
                 "subject from any position and orientation (a scanner's frame need not be the template's); "
                 "centroids: moves the template's centroid onto the subject's; identity: the meshes as they are");

  m.Group("Advanced", "Thresholds and threads", true);
  m.AddDouble("refinementDistance", "Refinement distance")
    .LongFlag("refinementDistance")
    .Default(defaults->GetRefinementDistance())
    .Constraints(0.0, 100.0, 0.05)
    .Description("Cubes holding points farther than this (mm) from the other surface are refined at the next level");
  m.AddDouble("minimumRejectionDistance", "Minimum rejection distance")
    .LongFlag("minimumRejectionDistance")
    .Default(defaults->GetMinimumRejectionDistance())
    .Constraints(0.01, 1000.0, 0.5)
    .Description("Template vertices farther than max(this, 3 x median distance) from the subject are left out and "
                 "flagged invalid");
  m.AddDouble("symmetricRejectionDistance", "Symmetric rejection distance")
    .LongFlag("symmetricRejectionDistance")
    .Default(defaults->GetSymmetricRejectionDistance())
    .Constraints(0.0, 1000.0, 0.5)
    .Description("Subject points farther than this (mm) from the deformed template are left out of the "
                 "subject-to-template term; 0 = 10 % of the template's diagonal for a closed template, 2 % for an "
                 "open one (a face patch on a whole-head skin)");
  m.AddDouble("maximumNormalAngle", "Maximum normal angle")
    .LongFlag("maximumNormalAngle")
    .Default(defaults->GetMaximumNormalAngle())
    .Constraints(1.0, 180.0, 5.0)
    .Description("Largest angle (degrees) between the template's and the subject's surface normals for a pair, so "
                 "that an outer-surface template is not pulled onto a CT's inner table; 180 turns the rule off");
  m.AddBoolean("keepSubjectBoundary", "Keep pairs on the subject's border")
    .LongFlag("keepSubjectBoundary")
    .Description("Also pair template vertices whose closest subject point is on the subject's open border (by "
                 "default they are flagged invalid: a partial scan's cut is not anatomy)");
  m.AddBoolean("keepOccludedSubjectPoints", "Keep occluded subject points")
    .LongFlag("keepOccludedSubjectPoints")
    .Description("Also pair subject points that lie behind another part of the subject as seen from the template "
                 "(by default they are left out of the subject-to-template term: a CT's inner table, skull base, "
                 "sinus walls and turbinates inside an outer-surface template)");
  m.AddDouble("minimumOverlap", "Minimum overlap")
    .LongFlag("minimumOverlap")
    .Default(defaults->GetMinimumOverlapFraction())
    .Constraints(0.0, 1.0, 0.05)
    .Description("Fail when fewer than this fraction of template vertices lie near the subject after the start");
  m.AddInteger("threads", "Threads")
    .LongFlag("threads")
    .Default(0)
    .Constraints(0, 256, 1)
    .Description("Threads to use; 0 = all (results do not depend on it)");

  m.AddReturnDouble("meanDistance", "Mean distance template to subject (mm, valid vertices)");
  m.AddReturnDouble("maxDistance", "Maximum distance template to subject (mm, valid vertices)");
  m.AddReturnDouble("p95Distance", "95th percentile distance template to subject (mm)");
  m.AddReturnDouble("p99Distance", "99th percentile distance template to subject (mm)");
  m.AddReturnDouble("reverseMeanDistance", "Mean distance subject to fitted template (mm)");
  m.AddReturnDouble("reverseMaxDistance", "Maximum distance subject to fitted template (mm)");
  m.AddReturnDouble("reverseP95Distance", "95th percentile distance subject to fitted template (mm)");
  m.AddReturnDouble("reverseP99Distance", "99th percentile distance subject to fitted template (mm)");
  m.AddReturnInteger("validVertexCount", "Template vertices with a counterpart on the subject");
  m.AddReturnInteger("iterations", "Accepted Levenberg-Marquardt iterations, all levels");
  m.AddReturnInteger("matchedLandmarks", "Landmarks paired by label");
  m.AddReturnDouble("landmarkRMS", "RMS landmark distance after the fit (mm)");
  m.AddReturnDouble("minimumJacobianDeterminant", "Smallest det of the deformation gradient at the template");
  m.AddReturnString("startedFrom", "What the fit started from (landmarks, pose search, centroids, identity)");
  m.AddReturnDouble("poseSearchScore",
                    "Pose search: fraction of the template's samples it put on the subject (0 when not searched)");
  m.AddReturnDouble("poseSearchRotation", "Pose search: the rotation it found (degrees from the template's frame)");
  m.AddReturnDouble("poseSearchSeconds", "Pose search: wall-clock seconds it took");
  return m;
}

std::string
Lower(std::string s)
{
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool
EndsWith(const std::string & s, const std::string & suffix)
{
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/** The extension of `path` among `allowed` (comma-separated), or a one-line error naming the option. */
std::string
CheckExtension(const std::string & path, const std::string & option, const std::string & allowed)
{
  const std::string lower = Lower(path);
  std::string       best;
  size_t            start = 0;
  while (start <= allowed.size())
  {
    const size_t      end = std::min(allowed.find(',', start), allowed.size());
    const std::string e = allowed.substr(start, end - start);
    if (EndsWith(lower, e) && e.size() > best.size())
    {
      best = e;
    }
    start = end + 1;
  }
  if (best.empty())
  {
    cfThrowMacro(path << ": --" << option << " must end in one of " << allowed);
  }
  return best;
}

/** Polygons with more than three points in a template file. cf::ReadMesh triangulates them, which would change the
 * template's triangles without saying so: the fitted mesh would no longer share triangles with other fits of the
 * same template (nor with a model built on them). STL holds triangles only. */
vtkIdType
CountNonTriangleCells(const std::string & path)
{
  const std::string            lower = Lower(path);
  vtkSmartPointer<vtkPolyData> poly;
  if (EndsWith(lower, ".vtk"))
  {
    auto r = vtkSmartPointer<vtkPolyDataReader>::New();
    r->SetFileName(path.c_str());
    r->Update();
    poly = r->GetOutput();
  }
  else if (EndsWith(lower, ".vtp"))
  {
    auto r = vtkSmartPointer<vtkXMLPolyDataReader>::New();
    r->SetFileName(path.c_str());
    r->Update();
    poly = r->GetOutput();
  }
  else if (EndsWith(lower, ".ply"))
  {
    auto r = vtkSmartPointer<vtkPLYReader>::New();
    r->SetFileName(path.c_str());
    r->Update();
    poly = r->GetOutput();
  }
  else if (EndsWith(lower, ".obj"))
  {
    auto r = vtkSmartPointer<vtkOBJReader>::New();
    r->SetFileName(path.c_str());
    r->Update();
    poly = r->GetOutput();
  }
  if (!poly)
  {
    return 0;
  }
  vtkIdType count = poly->GetNumberOfStrips();
  if (vtkCellArray * polys = poly->GetPolys())
  {
    for (vtkIdType c = 0; c < polys->GetNumberOfCells(); ++c)
    {
      count += polys->GetCellSize(c) != 3;
    }
  }
  return count;
}

cf::LandmarkList
ToLandmarkList(const cf::LandmarkSet & set)
{
  cf::LandmarkList list;
  for (const auto & l : set)
  {
    list.push_back({ l.Label, l.Position });
  }
  return list;
}

/** Writes the inverse field over the fitted template's subject-space box (margin max(10 mm, 10 %) per side). */
void
WriteDisplacementField(cf::cli::Context & ctx, const cf::OctreeTrilinearTransform & transform,
                       const cf::TriangleMesh & fitted, const std::string & extension, unsigned int threads)
{
  using FieldTransformType = cf::OctreeTrilinearTransform::DisplacementFieldTransformType;
  const double                                 spacing = ctx.GetDouble("displacementFieldSpacing");
  const auto                                   b = fitted.GetBounds();
  cf::OctreeTrilinearTransform::InputPointType origin;
  itk::Vector<double, 3>                       step;
  itk::Size<3>                                 size;
  double                                       voxels = 1;
  for (unsigned int a = 0; a < 3; ++a)
  {
    const double margin = std::max(10.0, 0.1 * (b[2 * a + 1] - b[2 * a]));
    origin[a] = b[2 * a] - margin;
    step[a] = spacing;
    size[a] = static_cast<itk::SizeValueType>(std::ceil((b[2 * a + 1] - b[2 * a] + 2 * margin) / spacing)) + 1;
    voxels *= static_cast<double>(size[a]);
  }
  if (voxels > 64e6)
  {
    cfThrowMacro("--displacementFieldSpacing " << spacing << ": the field would have " << voxels
                                               << " voxels (more than 64 million); give a larger spacing");
  }
  ctx.StartStage("Displacement field", "inverse of the fit sampled in subject space");
  std::int64_t unconverged = 0;
  const auto   field = transform.ComputeInverseDisplacementFieldTransform(origin, step, size, threads, &unconverged);
  if (unconverged > 0)
  {
    std::cerr << "TemplateMeshRegistration: warning: the inverse did not converge at " << unconverged << " of "
              << voxels << " grid points (far from the template); they hold the closest Newton iterate\n";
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
    auto writer = itk::ImageFileWriter<FieldTransformType::DisplacementFieldType>::New();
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
  if (ctx.IsSet("fittedMesh"))
  {
    CheckExtension(ctx.GetString("fittedMesh"), "fittedMesh", MeshExtensions);
  }
  if (ctx.IsSet("outputTransform"))
  {
    CheckExtension(ctx.GetString("outputTransform"), "outputTransform", TransformExtensions);
  }
  std::string fieldExtension;
  if (ctx.IsSet("displacementField"))
  {
    fieldExtension = CheckExtension(ctx.GetString("displacementField"), "displacementField", FieldExtensions);
  }

  const std::string templatePath = ctx.GetString("templateMesh");
  const std::string subjectPath = ctx.GetString("subjectMesh");
  ctx.StartStage("Reading", "template and subject meshes");
  const auto templ = cf::ReadMesh(templatePath); // throws "<file>: <problem>" on empty, non-finite, unreadable
  const auto nonTriangles = CountNonTriangleCells(templatePath);
  if (nonTriangles > 0)
  {
    cfThrowMacro(templatePath << ": " << nonTriangles
                              << " cells are not triangles; a template must be a triangle mesh (triangulate it once, "
                                 "e.g. with vtkTriangleFilter, and use that file for every subject)");
  }
  const auto        subject = cf::ReadMesh(subjectPath);
  cf::LandmarkList  movingLandmarks, fixedLandmarks;
  const std::string templateLandmarksPath = ctx.GetString("templateLandmarks");
  const std::string subjectLandmarksPath = ctx.GetString("subjectLandmarks");
  if (ctx.IsSet("templateLandmarks"))
  {
    movingLandmarks = ToLandmarkList(cf::ReadLandmarks(templateLandmarksPath));
    fixedLandmarks = ToLandmarkList(cf::ReadLandmarks(subjectLandmarksPath));
    if (movingLandmarks.empty())
    {
      cfThrowMacro(templateLandmarksPath << ": no landmarks");
    }
    if (fixedLandmarks.empty())
    {
      cfThrowMacro(subjectLandmarksPath << ": no landmarks");
    }
    // Landmarks without a partner are left out with one line of warning (the filter's own warning is ITK's
    // multi-line format); no pair at all is an error, raised by the filter with both file names.
    std::set<std::string> movingLabels, fixedLabels, unpaired;
    for (const auto & l : movingLandmarks)
      movingLabels.insert(l.Label);
    for (const auto & l : fixedLandmarks)
      fixedLabels.insert(l.Label);
    for (const auto & l : movingLabels)
      if (!fixedLabels.count(l))
        unpaired.insert(l);
    for (const auto & l : fixedLabels)
      if (!movingLabels.count(l))
        unpaired.insert(l);
    if (!unpaired.empty() && unpaired.size() < movingLabels.size() + fixedLabels.size())
    {
      std::string list;
      for (const auto & l : unpaired)
        list += (list.empty() ? "" : ", ") + l;
      std::cerr << "TemplateMeshRegistration: warning: landmarks without a partner, ignored: " << list << "\n";
      auto drop = [&unpaired](cf::LandmarkList & v) {
        v.erase(std::remove_if(v.begin(), v.end(), [&](const cf::LabeledPoint & p) { return unpaired.count(p.Label); }),
                v.end());
      };
      drop(movingLandmarks);
      drop(fixedLandmarks);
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
  filter->SetNumberOfLevels(static_cast<unsigned int>(ctx.GetInteger("levels")));
  filter->SetMaximumIterationsPerLevel(static_cast<unsigned int>(ctx.GetInteger("iterationsPerLevel")));
  filter->SetSimilarityIterations(static_cast<unsigned int>(ctx.GetInteger("similarityIterations")));
  filter->SetSymmetric(ctx.GetString("matching") == "symmetric");
  filter->SetSymmetricWeight(ctx.GetDouble("symmetricWeight"));
  filter->SetLandmarkWeight(ctx.GetDouble("landmarkWeight"));
  filter->SetLandmarkWeightDecay(ctx.GetDouble("landmarkWeightDecay"));
  filter->SetRegularizationWeight(ctx.GetDouble("regularization"));
  filter->SetLevelRegularizationFactor(ctx.GetDouble("levelRegularizationFactor"));
  filter->SetMaximumNumberOfSubjectPoints(static_cast<unsigned int>(ctx.GetInteger("subjectPoints")));
  filter->SetEstimateScale(!ctx.GetBoolean("rigid"));
  filter->SetStart(cf::RegistrationStartFromName(ctx.GetString("start")));
  filter->SetRefinementDistance(ctx.GetDouble("refinementDistance"));
  filter->SetMinimumRejectionDistance(ctx.GetDouble("minimumRejectionDistance"));
  filter->SetSymmetricRejectionDistance(ctx.GetDouble("symmetricRejectionDistance"));
  filter->SetMaximumNormalAngle(ctx.GetDouble("maximumNormalAngle"));
  filter->SetRejectSubjectBoundary(!ctx.GetBoolean("keepSubjectBoundary"));
  filter->SetRejectOccludedSubjectPoints(!ctx.GetBoolean("keepOccludedSubjectPoints"));
  filter->SetMinimumOverlapFraction(ctx.GetDouble("minimumOverlap"));
  filter->SetNumberOfThreads(threads);
  ctx.Observe(filter, "Template fitting", "similarity start and octree levels");
  filter->Update();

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

  const auto & s = filter->GetSummary();
  ctx.SetReturn("meanDistance", s.TemplateToSubjectMean);
  ctx.SetReturn("maxDistance", s.TemplateToSubjectMax);
  ctx.SetReturn("p95Distance", s.TemplateToSubjectP95);
  ctx.SetReturn("p99Distance", s.TemplateToSubjectP99);
  ctx.SetReturn("reverseMeanDistance", s.SubjectToTemplateMean);
  ctx.SetReturn("reverseMaxDistance", s.SubjectToTemplateMax);
  ctx.SetReturn("reverseP95Distance", s.SubjectToTemplateP95);
  ctx.SetReturn("reverseP99Distance", s.SubjectToTemplateP99);
  ctx.SetReturn("validVertexCount", s.ValidVertices);
  ctx.SetReturn("iterations", s.Iterations);
  ctx.SetReturn("matchedLandmarks", s.MatchedLandmarks);
  ctx.SetReturn("landmarkRMS", s.LandmarkRMS);
  ctx.SetReturn("minimumJacobianDeterminant", s.MinimumJacobianDeterminant);
  ctx.SetReturn("startedFrom", s.Start);
  ctx.SetReturn("poseSearchScore", s.PoseSearchScore);
  ctx.SetReturn("poseSearchRotation", s.PoseSearchRotation);
  ctx.SetReturn("poseSearchSeconds", s.PoseSearchSeconds);
  return 0;
}
} // namespace

int
main(int argc, char * argv[])
{
  const auto description = Describe();
  return cf::cli::Run(argc, argv, description, Fit);
}
