#include "cfCLIOptionGroups.h"

#include "cfCraniofacialSurfacesFilter.h"
#include "cfImageIO.h"
#include "cfMacro.h"
#include "cfMeshIO.h"
#include "cfOctreeTrilinearTransform.h"

#include "itkImage.h"

#include <cmath>
#include <iostream>
#include <filesystem>
#include <iomanip>
#include <sstream>

namespace
{
/** "0, 0.1, 0.3, 1": numbers for an option's description. */
std::string
NumberList(const std::vector<double> & values)
{
  std::ostringstream os;
  for (size_t i = 0; i < values.size(); ++i)
  {
    os << (i > 0 ? ", " : "") << values[i];
  }
  return os.str();
}
} // namespace

namespace cf
{
namespace cli
{
void
DescribeCranioFaceModule(ModuleDescription & m, const std::string & title, const std::string & description)
{
  m.Title(title)
    .Category("CranioFace")
    .Version(CRANIOFACE_VERSION)
    .Description(description)
    .Contributor("CranioFace developers")
    .License("Apache-2.0");
}

ParameterDescription &
AddMeshFile(ModuleDescription & m, const std::string & name, const std::string & label)
{
  return m.AddGeometry(name, label).FileExtensions(MeshFileExtensions);
}

ParameterDescription &
AddMeshOutput(ModuleDescription & m, const std::string & name, const std::string & label)
{
  return AddMeshFile(m, name, label).Output();
}

ParameterDescription &
AddLandmarkFile(ModuleDescription & m, const std::string & name, const std::string & label)
{
  return m.AddPointFile(name, label).FileExtensions(".mrk.json,.fcsv,.json");
}

ParameterDescription &
AddTableOutput(ModuleDescription & m, const std::string & name, const std::string & label)
{
  return m.AddTable(name, label).LongFlag(name).Output().FileExtensions(".csv");
}

void
AddDICOMSeriesOption(ModuleDescription & m)
{
  m.AddString("seriesUID", "DICOM series UID")
    .LongFlag("seriesUID")
    .Description("When the CT is a DICOM folder holding several series: the SeriesInstanceUID of the one to read. "
                 "Without it the largest series is read when it has at least " +
                 std::to_string(static_cast<int>(cf::DICOMLargestSeriesFactor)) +
                 " times the files of the next; otherwise the run fails and lists the series (UID, files, "
                 "description)");
}

void
AddCTThresholdOptions(ModuleDescription & m)
{
  // The thresholds do not depend on the pixel type the CT is read with.
  const auto defaults = CraniofacialSurfacesFilter<itk::Image<short, 3>>::New();
  m.AddDouble("boneThreshold", "Bone threshold")
    .LongFlag("boneThreshold")
    .Default(defaults->GetBoneThreshold())
    .Description("Bone iso-value (HU)");
  m.AddDouble("skinThreshold", "Skin threshold")
    .LongFlag("skinThreshold")
    .Default(defaults->GetSkinThreshold())
    .Description("Skin iso-value (HU); -400 for HeadPhantom CTs");
}

void
AddRegistrationOptions(ModuleDescription & m)
{
  const auto defaults = MeshToMeshRegistrationFilter::New();
  m.Group("Registration", "The deformation and the cost");
  m.AddInteger("levels", "Octree levels")
    .LongFlag("levels")
    .Default(static_cast<int>(defaults->GetNumberOfLevels()))
    .Constraints(0, OctreeTrilinearTransform::MaximumNumberOfLevels, 1)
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
  m.AddBoolean("rigid", "Rigid start")
    .LongFlag("rigid")
    .Default(!defaults->GetEstimateScale())
    .Description("Rigid (6 dof) start instead of similarity (7)");
  m.AddStringEnumeration("start", "Start", { "search", "centroids", "identity" })
    .LongFlag("start")
    .Default(RegistrationStartName(defaults->GetStart()))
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
    .Default(!defaults->GetRejectSubjectBoundary())
    .Description("Also pair template vertices whose closest subject point is on the subject's open border (by "
                 "default they are flagged invalid: a partial scan's cut is not anatomy)");
  m.AddBoolean("keepOccludedSubjectPoints", "Keep occluded subject points")
    .LongFlag("keepOccludedSubjectPoints")
    .Default(!defaults->GetRejectOccludedSubjectPoints())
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
    .Default(static_cast<int>(defaults->GetNumberOfThreads()))
    .Constraints(0, 256, 1)
    .Description("Threads to use; 0 = all (results do not depend on it)");
}

void
ApplyRegistrationOptions(const Context & ctx, MeshToMeshRegistrationFilter & filter)
{
  filter.SetNumberOfLevels(static_cast<unsigned int>(ctx.GetInteger("levels")));
  filter.SetMaximumIterationsPerLevel(static_cast<unsigned int>(ctx.GetInteger("iterationsPerLevel")));
  filter.SetSimilarityIterations(static_cast<unsigned int>(ctx.GetInteger("similarityIterations")));
  filter.SetSymmetric(ctx.GetString("matching") == "symmetric");
  filter.SetSymmetricWeight(ctx.GetDouble("symmetricWeight"));
  filter.SetLandmarkWeight(ctx.GetDouble("landmarkWeight"));
  filter.SetLandmarkWeightDecay(ctx.GetDouble("landmarkWeightDecay"));
  filter.SetRegularizationWeight(ctx.GetDouble("regularization"));
  filter.SetLevelRegularizationFactor(ctx.GetDouble("levelRegularizationFactor"));
  filter.SetMaximumNumberOfSubjectPoints(static_cast<unsigned int>(ctx.GetInteger("subjectPoints")));
  filter.SetEstimateScale(!ctx.GetBoolean("rigid"));
  filter.SetStart(RegistrationStartFromName(ctx.GetString("start")));
  filter.SetRefinementDistance(ctx.GetDouble("refinementDistance"));
  filter.SetMinimumRejectionDistance(ctx.GetDouble("minimumRejectionDistance"));
  filter.SetSymmetricRejectionDistance(ctx.GetDouble("symmetricRejectionDistance"));
  filter.SetMaximumNormalAngle(ctx.GetDouble("maximumNormalAngle"));
  filter.SetRejectSubjectBoundary(!ctx.GetBoolean("keepSubjectBoundary"));
  filter.SetRejectOccludedSubjectPoints(!ctx.GetBoolean("keepOccludedSubjectPoints"));
  filter.SetMinimumOverlapFraction(ctx.GetDouble("minimumOverlap"));
  filter.SetNumberOfThreads(static_cast<unsigned int>(ctx.GetInteger("threads")));
}

void
AddRegistrationReturnParameters(ModuleDescription & m)
{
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
}

void
SetRegistrationReturnParameters(Context & ctx, const RegistrationSummary & s)
{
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
}

void
AddModelOptions(ModuleDescription & m)
{
  const CraniofacialModelOptions defaults;
  m.Group("Model", "Alignment and modes");
  m.AddStringEnumeration("alignment", "Alignment", { "similarity", "rigid", "none" })
    .LongFlag("alignment")
    .Default(defaults.Alignment)
    .Description(
      "Generalised Procrustes alignment on the skull (cranium and mandible): similarity (with scale), rigid, or none");
  m.AddDouble("retainedVariance", "Retained variance")
    .LongFlag("retainedVariance")
    .Default(defaults.RetainedVariance)
    .Constraints(0.01, 1.0, 0.01)
    .Description("Fraction of the variance the modes keep (ignored when --numberOfModes > 0)");
  m.AddInteger("numberOfModes", "Number of modes")
    .LongFlag("numberOfModes")
    .Default(static_cast<long long>(defaults.NumberOfModes))
    .Constraints(0, 10000, 1)
    .Description("Fixed number of modes; 0 = by retained variance");
  m.AddStringEnumeration("missingData", "Missing data", { "minimalFittingVolume", "ppca" })
    .LongFlag("missingData")
    .Default(defaults.PPCA ? "ppca" : "minimalFittingVolume")
    .Description("Partial subjects (Valid point array): keep the points valid in all (minimalFittingVolume) or "
                 "probabilistic PCA by EM (ppca)");
  m.AddDouble("covariateNoiseVariance", "Covariate noise variance")
    .LongFlag("covariateNoiseVariance")
    .Default(defaults.CovariateDesign.NoiseVariance)
    .Constraints(0.0, 100.0, 0.01)
    .Description("With covariates: how loosely a prediction conditions on the subject's sex, age and BMI (variance "
                 "in units of each covariate's standard deviation squared); 0 = exactly");
  m.AddStringEnumeration(
     "covariateNoiseVarianceSelection", "Covariate noise variance selection", { "fixed", "crossValidated" })
    .LongFlag("covariateNoiseVarianceSelection")
    .Default(defaults.CovariateDesign.ChooseNoiseVariance ? "crossValidated" : "fixed")
    .Description("With covariates: fixed = --covariateNoiseVariance; crossValidated = the calibration chooses it "
                 "among " +
                 NumberList(cf::FaceCovariateDesign::NoiseVarianceCandidates()) +
                 " by the cross-validated face error given all the covariates (without calibration: "
                 "--covariateNoiseVariance)");
  m.AddInteger("covariateDegree", "Covariate degree")
    .LongFlag("covariateDegree")
    .Default(static_cast<long long>(defaults.CovariateDesign.Degree))
    .Constraints(1, cf::FaceCovariateDesign::MaximumDegree, 1)
    .Description("With covariates: 1 = the face depends linearly on sex, age and BMI; 2 = also on the square of age "
                 "and of BMI (the soft tissue changes faster in old age and at high BMI)");
}

void
AddCohortCovariatesOption(ModuleDescription & m)
{
  m.AddFile("covariates", "Covariates table")
    .LongFlag("covariates")
    .FileExtensions(".csv")
    .Description("Each subject's sex, age and BMI: a CSV with columns subject (the subject folder's name), sex "
                 "(male / female), age, bmi; empty cells for unknown values. Without it the cohort's own "
                 "covariates.csv or its subjects' subject.json (HeadPhantom) are used when present");
}

void
AddCohortReadingOptions(ModuleDescription & m)
{
  m.AddBoolean("groundTruth", "Ground-truth meshes")
    .LongFlag("groundTruth")
    .Description("Read the HeadPhantom ground truth *_template.vtk instead of the fitted meshes");
  AddCohortCovariatesOption(m);
}

CohortSamples
ReadCohort(Context & ctx)
{
  ctx.StartStage("Read cohort", "Subject meshes");
  const std::string cohort = ctx.GetString("cohortDirectory");
  CohortSamples     c;
  c.Samples = ReadCraniofacialCohort(cohort, ctx.GetBoolean("groundTruth"), [&ctx](double f) { ctx.Progress(f); });
  c.Covariates = ReadCohortCovariates(ctx, ListCraniofacialCohortSubjects(cohort));
  ctx.EndStage();
  return c;
}

CohortCovariates
ReadCohortCovariates(const Context & ctx, const std::vector<std::string> & subjectFolders, bool findTable)
{
  CohortCovariates c = ReadCraniofacialCohortCovariates(subjectFolders, ctx.GetString("covariates"), findTable);
  for (const auto & warning : c.Warnings)
  {
    std::cerr << ctx.GetModuleDescription().GetExecutable() << ": warning: " << warning << std::endl;
  }
  return c;
}

long long
DefaultCalibrationFolds()
{
  return static_cast<long long>(CraniofacialModelOptions().CalibrationFolds);
}

CraniofacialModelOptions
GetModelOptions(const Context & ctx)
{
  CraniofacialModelOptions options;
  options.Alignment = ctx.GetString("alignment");
  options.RetainedVariance = ctx.GetDouble("retainedVariance");
  options.NumberOfModes = static_cast<unsigned>(ctx.GetInteger("numberOfModes"));
  options.PPCA = ctx.GetString("missingData") == "ppca";
  options.CovariateDesign.NoiseVariance = ctx.GetDouble("covariateNoiseVariance");
  options.CovariateDesign.ChooseNoiseVariance = ctx.GetString("covariateNoiseVarianceSelection") == "crossValidated";
  options.CovariateDesign.Degree = static_cast<unsigned>(ctx.GetInteger("covariateDegree"));
  const long long folds = ctx.GetInteger("calibrationFolds");
  if (folds == 1 || folds < 0)
  {
    cfThrowMacro("--calibrationFolds: " << folds << " (0 = none, or at least 2 folds)");
  }
  options.CalibrationFolds = static_cast<unsigned>(folds);
  options.SkullWarp.Enabled = !ctx.GetBoolean("noSkullWarp");
  return options;
}

void
AddPredictionMethodOption(ModuleDescription & m)
{
  m.AddStringEnumeration("method", "Method", { "posterior", "leastSquares", "pls" })
    .LongFlag("method")
    .Default(FacePredictionMethodName(FaceFromSkullReconstructor::New()->GetMethod()))
    .Description("posterior (Gaussian conditioning, with PredictedStd), leastSquares (the paper), or pls "
                 "(partial least squares)");
}

void
AddCovariateOptions(ModuleDescription & m)
{
  m.AddString("sex", "Sex")
    .LongFlag("sex")
    .Description("The subject's sex, if known: male (m, +1) or female (f, -1), or a number in between for an "
                 "uncertain estimate; the model must have been built with covariates");
  m.AddDouble("age", "Age (years)")
    .LongFlag("age")
    .Description("The subject's age in years, if known (e.g. the anthropologist's estimate)");
  m.AddDouble("bmi", "Body-mass index (kg/m²)")
    .LongFlag("bmi")
    .Description("The subject's body-mass index, if known; what is not given is marginalised");
}

FaceCovariateValues
GetCovariates(const Context & ctx)
{
  FaceCovariateValues v;
  if (ctx.IsSet("sex"))
  {
    const double sex = ParseSex(ctx.GetString("sex"), "--sex");
    if (std::isfinite(sex))
    {
      v.Set(FaceCovariate::Sex, sex, "--sex");
    }
  }
  if (ctx.IsSet("age"))
  {
    v.Set(FaceCovariate::Age, ctx.GetDouble("age"), "--age");
  }
  if (ctx.IsSet("bmi"))
  {
    v.Set(FaceCovariate::BodyMassIndex, ctx.GetDouble("bmi"), "--bmi");
  }
  return v;
}

void
AddPosteriorSampleOptions(ModuleDescription & m)
{
  const auto r = FaceFromSkullReconstructor::New();
  m.AddInteger("samples", "Number of sampled faces")
    .LongFlag("samples")
    .Default(static_cast<long long>(r->GetNumberOfSamples()))
    .Constraints(0, 10000, 1)
    .Description("posterior: draw this many plausible faces from the posterior into --outputSamples (their spread "
                 "along the normals is written on the predicted face as point data SampleStd)");
  m.AddInteger("sampleSeed", "Sampling seed")
    .LongFlag("sampleSeed")
    .Default(static_cast<long long>(r->GetSampleSeed()))
    .Constraints(0, 4294967295LL, 1)
    .Description("The same seed draws the same faces");
  m.AddDirectory("outputSamples", "Sampled faces folder")
    .LongFlag("outputSamples")
    .Output()
    .Description("With --samples: the drawn faces, face_000, face_001, ... in the predicted face's format");
}

void
ApplyPosteriorSampleOptions(const Context & ctx, FaceFromSkullReconstructor & reconstructor)
{
  const long long samples = ctx.GetInteger("samples");
  if ((samples > 0) != ctx.IsSet("outputSamples"))
  {
    cfThrowMacro((samples > 0 ? "--samples: needs --outputSamples, the folder to write the faces to"
                              : "--outputSamples: needs --samples, how many faces to draw"));
  }
  if (samples > 0 && reconstructor.GetMethod() != FaceFromSkullReconstructor::MethodType::Posterior)
  {
    cfThrowMacro("--samples: faces are drawn from the posterior (--method posterior)");
  }
  reconstructor.SetNumberOfSamples(static_cast<unsigned>(samples));
  reconstructor.SetSampleSeed(static_cast<unsigned>(ctx.GetInteger("sampleSeed")));
}

void
WritePosteriorSamples(Context & ctx, const FaceFromSkullReconstructor & reconstructor, const std::string & extension)
{
  if (!ctx.IsSet("outputSamples"))
  {
    return;
  }
  const std::filesystem::path folder = ctx.OutputPath("outputSamples");
  const auto &                samples = reconstructor.GetSamples();
  for (size_t i = 0; i < samples.size(); ++i)
  {
    std::ostringstream name;
    name << "face_" << std::setw(samples.size() > 1000 ? 4 : 3) << std::setfill('0') << i << extension;
    WriteMesh(samples[i], (folder / name.str()).string());
  }
}

itk::Point<double, 3>
GetItkPoint(const Context & ctx, const std::string & name)
{
  const auto            a = ctx.GetPoint(name);
  itk::Point<double, 3> p;
  for (unsigned int i = 0; i < 3; ++i)
  {
    p[i] = a[i];
  }
  return p;
}

std::vector<itk::Point<double, 3>>
GetItkPoints(const Context & ctx, const std::string & name)
{
  std::vector<itk::Point<double, 3>> points;
  for (const auto & a : ctx.GetPoints(name))
  {
    points.emplace_back(a.data());
  }
  return points;
}

itk::Vector<double, 3>
GetItkVector(const Context & ctx, const std::string & name)
{
  const std::vector<double> v = ctx.GetDoubleVector(name);
  if (v.size() != 3)
  {
    cfThrowMacro("--" << name << ": three numbers (x,y,z) expected, " << v.size() << " given");
  }
  itk::Vector<double, 3> r;
  for (unsigned int i = 0; i < 3; ++i)
  {
    r[i] = v[i];
  }
  return r;
}
std::vector<double>
AsDoubleVector(const itk::Vector<double, 3> & v)
{
  return { v[0], v[1], v[2] };
}
} // namespace cli
} // namespace cf
