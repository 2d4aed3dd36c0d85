#ifndef cfPipelineCLITestHelpers_h
#define cfPipelineCLITestHelpers_h
// What the Pipeline CLI regression tests share (header-only, tests only): the data of MakePipelineCohort.cmake,
// timed CLI runs, mesh comparisons.
#include "cfMeshIO.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "../Common/cfCLITestRunner.h"

namespace cfPipelineTest
{
namespace fs = std::filesystem;
using cf::regression::CLIRunResult;
using cf::regression::FreshTestFolder;
using cf::regression::RunCLI;

inline const fs::path Data(CF_PIPELINE_DATA);
inline const fs::path Templates(CF_TEMPLATES);

inline std::string
Q(const fs::path & p)
{
  return "\"" + p.string() + "\"";
}

inline std::string
Errors(const CLIRunResult & r)
{
  std::string s;
  for (const auto & l : r.StderrLines)
  {
    s += l + "\n";
  }
  return s;
}

inline std::vector<std::string>
Lines(const fs::path & file)
{
  std::vector<std::string> lines;
  std::ifstream            in(file);
  for (std::string l; std::getline(in, l);)
  {
    lines.push_back(l);
  }
  return lines;
}

inline nlohmann::json
ReadJSON(const fs::path & file)
{
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

/** Timed run with the return parameters. */
inline CLIRunResult
RunTimed(const std::string & cli, const std::string & args, const fs::path & dir, double * seconds = nullptr)
{
  const auto         start = std::chrono::steady_clock::now();
  const CLIRunResult r = RunCLI(cli, args, dir, true);
  if (seconds)
  {
    *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return r;
}

/** Mean distance between vertex i of a and vertex i of b. */
inline double
MeanVertexDistance(const cf::TriangleMesh & a, const cf::TriangleMesh & b)
{
  EXPECT_EQ(a.GetNumberOfPoints(), b.GetNumberOfPoints());
  if (a.GetNumberOfPoints() != b.GetNumberOfPoints() || a.GetNumberOfPoints() == 0)
  {
    return 1e9;
  }
  return (a.GetPoints() - b.GetPoints()).rowwise().norm().mean();
}

inline bool
HasHiddenEntries(const fs::path & folder)
{
  for (const auto & e : fs::directory_iterator(folder))
  {
    if (e.path().filename().string()[0] == '.')
    {
      return true;
    }
  }
  return false;
}

inline const char * const Parts[] = { "cranium", "mandible", "face" };
} // namespace cfPipelineTest

#endif
