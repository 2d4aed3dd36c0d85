#ifndef cfFuzzData_h
#define cfFuzzData_h

// The small valid files the fuzz harnesses start from (cfFuzzSeeds) and the valid files a harness puts beside the
// fuzzed one (a templates folder's meshes, a DICOM series' other slices): one source for both, so that a seed always
// matches what its harness reads.

#include <string>
#include <vector>

namespace cf
{
namespace fuzz
{
/** The harnesses, by name: what each reads and how (cfFuzzHarness.cxx), and the folder of its seeds. */
const std::vector<std::string> &
HarnessNames();

/** Writes the seed corpus of `harness` into `folder` (created). Throws naming the harness when it is unknown. */
void
WriteSeeds(const std::string & harness, const std::string & folder);

/** A templates folder (three small meshes, landmarks.mrk.json, template.json) in `folder`, which must not exist. */
void
WriteTemplatesFolder(const std::string & folder);

/** A DICOM CT series of 3 small slices in `folder` (must not exist); returns the slice files in slice order. */
std::vector<std::string>
WriteDICOMFolder(const std::string & folder);

/** The files a cohort list names (relative to `folder`, created): a CT file and a HeadPhantom subject folder. */
void
WriteCohortFiles(const std::string & folder);
} // namespace fuzz
} // namespace cf

#endif
