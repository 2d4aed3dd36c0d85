#ifndef cfCraniofacialCohortReader_h
#define cfCraniofacialCohortReader_h

#include "cfFaceCovariates.h"
#include "cfShapeSampleSet.h"

#include <functional>
#include <string>
#include <vector>

namespace cf
{
/** \brief Reads a cohort folder (one sub-folder per subject) into a ShapeSampleSet with segments cranium,
 * mandible and face.
 *
 * Each subject folder holds its fitted meshes `cranium.vtk`, `mandible.vtk`, `face.vtk` (dense correspondence with
 * the templates); with `groundTruth` the HeadPhantom ground truth `cranium_template.vtk`, `mandible_template.vtk`,
 * `face_template.vtk` is read instead. Hidden folders (interrupted writes) are skipped; subjects are sorted by
 * folder name so the result does not depend on the file system's order. The first subject's meshes are the
 * representer's references. Throws one line naming the folder or file: fewer than 3 subjects, a missing file,
 * meshes not in correspondence, NaNs. `progress` (may be empty) receives the fraction read.
 * \ingroup CranioFacePipeline
 */
ShapeSampleSet::Pointer
ReadCraniofacialCohort(const std::string & folder, bool groundTruth,
                       const std::function<void(double)> & progress = std::function<void(double)>());

/** The same from a list of subject folders (in this order; the first's meshes are the references), e.g. the
 * subjects of one FitCraniofacialCohort run. Throws as above. */
ShapeSampleSet::Pointer
ReadCraniofacialCohort(const std::vector<std::string> & subjectFolders, bool groundTruth,
                       const std::function<void(double)> & progress = std::function<void(double)>());

/** The subject folders of a cohort folder, as ReadCraniofacialCohort(folder) reads them (sorted, hidden ones
 * skipped). Throws when `folder` is not a folder. */
std::vector<std::string>
ListCraniofacialCohortSubjects(const std::string & folder);

/** The covariate table a cohort folder may hold (FitCraniofacialCohort writes it; subject, sex, age, bmi). */
constexpr const char * CohortCovariatesFileName = "covariates.csv";

/** A cohort's covariates (sex, age, BMI), one per subject folder in the given order, and where they came from. */
struct CohortCovariates
{
  std::vector<FaceCovariateValues> Values;   ///< empty when the cohort has none
  std::string                      Source;   ///< the table, or "subject.json", or empty
  std::vector<std::string>         Warnings; ///< e.g. table rows for subjects the cohort does not have
};
/** Reads the covariates of `subjectFolders` (named by their folder names): from the covariate table `table`
 * (ReadFaceCovariateTable) when given; else, by default (`findTable`), from the table CohortCovariatesFileName in the
 * folder that holds the subjects, else from every subject folder's subject.json (HeadPhantom's: sex "male" / "female",
 * age, bmi), else none. Throws one line naming the file: a subject without a row in the table, a subject.json missing
 * in some subjects or malformed, a value that is not plausible. A row for a subject the cohort does not have is a
 * warning (a laboratory's table usually covers more subjects than one model). \ingroup CranioFacePipeline */
CohortCovariates
ReadCraniofacialCohortCovariates(const std::vector<std::string> & subjectFolders, const std::string & table = "",
                                 bool findTable = true);

/** The file name of segment `segment` ("cranium", "mandible", "face") in a subject folder. */
std::string
CraniofacialSegmentFileName(const std::string & segment, bool groundTruth);
} // namespace cf

#endif
