#ifndef cfCLIOptionGroups_h
#define cfCLIOptionGroups_h

// cfTriangleMesh.h first: it includes the system Eigen before any ITK header (Documentation/Architecture.md).
#include "cfTriangleMesh.h"

#include "cfCLIContext.h"
#include "cfCLIModuleDescription.h"
#include "cfCraniofacialCohortReader.h"
#include "cfCraniofacialModelBuilder.h"
#include "cfFaceFromSkullReconstructor.h"
#include "cfMeshToMeshRegistrationFilter.h"

#include "itkPoint.h"
#include "itkVector.h"

#include <string>
#include <vector>

namespace cf
{
namespace cli
{
/** \file
 * Option groups that several CranioFace CLIs declare: each is declared once here, with the defaults and limits of the
 * library object it sets (one source of truth), and applied to that object by the matching Apply function.
 * \ingroup CranioFaceCLI */

/** The title and description of a CranioFace CLI, with what every one of them shares: the category "CranioFace",
 * the project's version, the contributor and the licence. */
void
DescribeCranioFaceModule(ModuleDescription & m, const std::string & title, const std::string & description);

/** File parameters by what they hold, with the extensions the IO module reads and writes; chain LongFlag, Index,
 * Description as for ModuleDescription::AddGeometry. A mesh (cf::MeshFileExtensions) read, or written (Output). */
ParameterDescription &
AddMeshFile(ModuleDescription & m, const std::string & name, const std::string & label);
ParameterDescription &
AddMeshOutput(ModuleDescription & m, const std::string & name, const std::string & label);
/** A landmark file read: Slicer markups (.mrk.json, .fcsv) or CranioFace's .json. */
ParameterDescription &
AddLandmarkFile(ModuleDescription & m, const std::string & name, const std::string & label);
/** A CSV table written, under --name. */
ParameterDescription &
AddTableOutput(ModuleDescription & m, const std::string & name, const std::string & label);

/** --boneThreshold and --skinThreshold (the CT iso-values, Hounsfield units) in the current group, with
 * cf::CraniofacialSurfacesFilter's defaults. */
void
AddCTThresholdOptions(ModuleDescription & m);
/** Sets the thresholds of a CraniofacialSurfacesFilter (any pixel type). */
template <typename TSurfacesFilter>
void
ApplyCTThresholdOptions(const Context & ctx, TSurfacesFilter & surfaces)
{
  surfaces.SetBoneThreshold(ctx.GetDouble("boneThreshold"));
  surfaces.SetSkinThreshold(ctx.GetDouble("skinThreshold"));
}

/** The template fit's options: the groups "Registration" (the deformation and the cost) and "Advanced" (thresholds
 * and threads), with cf::MeshToMeshRegistrationFilter's defaults and limits. */
void
AddRegistrationOptions(ModuleDescription & m);
/** Sets every option AddRegistrationOptions declared on the filter. */
void
ApplyRegistrationOptions(const Context & ctx, MeshToMeshRegistrationFilter & filter);

/** The figures of one fit (RegistrationSummary) as return parameters: distances both ways, valid vertices, iterations,
 * landmarks, the smallest Jacobian determinant, and what the fit started from. */
void
AddRegistrationReturnParameters(ModuleDescription & m);
void
SetRegistrationReturnParameters(Context & ctx, const RegistrationSummary & summary);

/** The skull-face model's options, group "Model" (alignment, retainedVariance, numberOfModes, missingData), with
 * CraniofacialModelOptions' defaults. The CLI declares calibrationFolds and noSkullWarp itself (what they calibrate
 * differs), with DefaultCalibrationFolds(). */
void
AddModelOptions(ModuleDescription & m);
long long
DefaultCalibrationFolds();
/** The options AddModelOptions declared, with calibrationFolds (0 or at least 2) and noSkullWarp. */
CraniofacialModelOptions
GetModelOptions(const Context & ctx);

/** --covariates in the current group: the cohort's covariate table (ReadCohortCovariates). */
void
AddCohortCovariatesOption(ModuleDescription & m);
/** --groundTruth (the phantom's ground-truth meshes instead of the fitted ones) and --covariates in the current group:
 * how ReadCohort reads a cohort folder. */
void
AddCohortReadingOptions(ModuleDescription & m);
/** A cohort folder's subjects and their covariates. */
struct CohortSamples
{
  ShapeSampleSet::Pointer Samples;
  CohortCovariates        Covariates;
};
/** The stage "Read cohort": the subjects of the folder --cohortDirectory (ReadCraniofacialCohort, with
 * AddCohortReadingOptions' options) and their covariates (ReadCohortCovariates). */
CohortSamples
ReadCohort(Context & ctx);
/** The covariates of the subjects (ReadCraniofacialCohortCovariates with --covariates, or the cohort's own); its
 * warnings printed on stderr. */
CohortCovariates
ReadCohortCovariates(const Context & ctx, const std::vector<std::string> & subjectFolders, bool findTable = true);

/** --seriesUID in the current group (after the CT parameter): the SeriesInstanceUID of the DICOM series to read
 * when the CT is a folder of several; without it the largest, when it is clearly the largest
 * (cf::DICOMLargestSeriesFactor), else the run fails listing the series. Read it with ctx.GetString("seriesUID"). */
void
AddDICOMSeriesOption(ModuleDescription & m);

/** --method: the face prediction method (posterior, leastSquares, pls), with the reconstructor's default. */
void
AddPredictionMethodOption(ModuleDescription & m);

/** --sex, --age, --bmi in the current group: what is known of the subject besides the skull (each optional). */
void
AddCovariateOptions(ModuleDescription & m);
/** The covariates given (ParseSex for --sex; ages and BMIs checked by ValidateFaceCovariate): one-line errors naming
 * the flag. */
FaceCovariateValues
GetCovariates(const Context & ctx);

/** --samples, --sampleSeed and the output folder --outputSamples: faces drawn from the posterior. */
void
AddPosteriorSampleOptions(ModuleDescription & m);
/** Sets the reconstructor's samples from the options; throws when --samples and --outputSamples do not come
 * together or the method is not the posterior. */
void
ApplyPosteriorSampleOptions(const Context & ctx, FaceFromSkullReconstructor & reconstructor);
/** Writes the reconstructor's samples into --outputSamples as face_000<extension>, face_001…, when asked. */
void
WritePosteriorSamples(Context & ctx, const FaceFromSkullReconstructor & reconstructor, const std::string & extension);

/** A point parameter as an ITK point (LPS mm). */
itk::Point<double, 3>
GetItkPoint(const Context & ctx, const std::string & name);
/** A multiple point parameter as ITK points (LPS mm). */
std::vector<itk::Point<double, 3>>
GetItkPoints(const Context & ctx, const std::string & name);
/** A double-vector parameter of three numbers as an ITK vector; throws naming the flag otherwise. */
itk::Vector<double, 3>
GetItkVector(const Context & ctx, const std::string & name);
/** An ITK vector as a double-vector parameter's default. */
std::vector<double>
AsDoubleVector(const itk::Vector<double, 3> & v);
} // namespace cli
} // namespace cf

#endif
