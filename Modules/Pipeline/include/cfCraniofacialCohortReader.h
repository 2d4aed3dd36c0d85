#ifndef cfCraniofacialCohortReader_h
#define cfCraniofacialCohortReader_h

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

/** The file name of segment `segment` ("cranium", "mandible", "face") in a subject folder. */
std::string
CraniofacialSegmentFileName(const std::string & segment, bool groundTruth);
} // namespace cf

#endif
