#ifndef cfCLIRun_h
#define cfCLIRun_h

#include "cfCLIContext.h"
#include "cfCLIModuleDescription.h"

#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace cf
{
namespace cli
{
/** The body of a CLI: reads ctx's values, runs library objects, writes outputs to ctx.OutputPath(),
 * sets return values; returns 0 on success. Throwing (itk::ExceptionObject, std::exception) or returning
 * non-zero marks the run failed. */
using ModuleBody = std::function<int(Context &)>;

/** \brief Runs a CLI the way 3D Slicer and a terminal user expect. Use as `return cf::cli::Run(argc, argv,
 * m, body);` in main().
 *
 * - `--xml` as the first argument: the module description on stdout, nothing on stderr, exit 0.
 * - `--help`/`-h`: TCLAP's usage on stdout, exit 0. `--version`: the module version.
 * - Slicer's flags: `--returnparameterfile FILE` (return parameters written there as `name = value`
 *   lines, only after a successful run), `--processinformationaddress ADDR` (accepted and ignored: it is
 *   the address of a struct in Slicer's own process, used only by modules loaded as shared libraries),
 *   `--echo` (print the parsed values, then run), `--quiet` (no progress tags; Context::IsQuiet()).
 * - `--longflag value`, `--longflag=value`, `-f value`, bare boolean flags, then positional arguments.
 * - Before the body runs: values converted and checked (numbers, enumerations, constraints), input paths
 *   checked to exist ("<path>: no such file"), output folders checked to exist and be writable, file paths
 *   checked to end in one of their parameter's FileExtensions, so a bad command line fails fast and writes
 *   nothing.
 * - After the body: temporary outputs renamed onto their final names; on any failure they are removed,
 *   the message goes to stderr as one line "<executable>: <message>", and the exit code is 1 (2 for a
 *   command-line error).
 * \ingroup CranioFaceCLI */
int
Run(int argc, char * argv[], const ModuleDescription & description, const ModuleBody & body);

/** The same with explicit arguments (without the program name) and streams, for tests. */
int
Run(const std::vector<std::string> & arguments, const ModuleDescription & description, const ModuleBody & body,
    std::ostream & out, std::ostream & err);
} // namespace cli
} // namespace cf

#endif
