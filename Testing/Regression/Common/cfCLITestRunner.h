#ifndef cfCLITestRunner_h
#define cfCLITestRunner_h

// Running a CLI from a regression test as a user would: through the shell, with stdout, stderr and the
// return-parameter file captured. Shared by the regression tests of every CLI (header-only, tests only).

#include "cfReturnParameters.h"

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

namespace cf
{
namespace regression
{
struct CLIRunResult
{
  int                                ExitCode{ -1 };
  std::vector<std::string>           StderrLines;
  std::string                        Stdout;
  std::map<std::string, std::string> Returns; ///< from --returnparameterfile, when asked for
};

/** A new, empty folder CRANIOFACE_TEST_OUTPUT_DIR/<area>/<name> (removed first if it exists). */
inline std::filesystem::path
FreshTestFolder(const std::string & area, const std::string & name)
{
  const std::filesystem::path dir = std::filesystem::path(CRANIOFACE_TEST_OUTPUT_DIR) / area / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/** Runs `"<executable>" <arguments>` with stdout and stderr written into `dir`; with `returnParameters`,
 * adds `--returnparameterfile dir/returns.txt` and reads it back. */
inline CLIRunResult
RunCLI(const std::string & executable, const std::string & arguments, const std::filesystem::path & dir,
       bool returnParameters = false)
{
  const std::filesystem::path err = dir / "stderr.txt";
  const std::filesystem::path out = dir / "stdout.txt";
  const std::filesystem::path ret = dir / "returns.txt";
  std::filesystem::remove(ret);
  std::string command = "\"" + executable + "\" " + arguments;
  if (returnParameters)
  {
    command += " --returnparameterfile \"" + ret.string() + "\"";
  }
  command += " > \"" + out.string() + "\" 2> \"" + err.string() + "\"";
  const int    status = std::system(command.c_str());
  CLIRunResult r;
  r.ExitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  std::ifstream e(err);
  for (std::string line; std::getline(e, line);)
  {
    r.StderrLines.push_back(line);
  }
  std::ifstream o(out);
  r.Stdout.assign(std::istreambuf_iterator<char>(o), std::istreambuf_iterator<char>());
  r.Returns = ReadReturnParameters(ret);
  return r;
}
} // namespace regression
} // namespace cf

#endif
