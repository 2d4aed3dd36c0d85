#ifndef cfPipelineCLITestHelpers_h
#define cfPipelineCLITestHelpers_h
// What the Pipeline CLI regression tests share (header-only, tests only): the data of MakePipelineCohort.cmake,
// timed CLI runs, mesh comparisons.
#include "cfImageIO.h"
#include "cfMeshIO.h"

#include "itkRegionOfInterestImageFilter.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <map>
#include <fstream>
#include <string>
#include <vector>

#include "../Common/cfCLITestRunner.h"
#include "cfNotAHeadImages.h"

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

/** Writes into `dir` scans that are not a head CT, made from the cohort's first subject: empty.nrrd (air only),
 * chest.nrrd (a chest CT), vault.nrrd (the top 70 mm of the head) and mr.nrrd (the head as an MR image shows it).
 * Returns for each name the part of the one-line reason the pipeline must give. */
inline std::map<std::string, std::string>
WriteScansThatAreNotAHeadCT(const fs::path & dir)
{
  using ImageType = itk::Image<short, 3>;
  const auto head = cf::ReadImage<ImageType>((Data / "cohort" / "subject_00000" / "ct.nrrd").string());
  auto       empty = ImageType::New();
  empty->CopyInformation(head);
  empty->SetRegions(head->GetLargestPossibleRegion());
  empty->Allocate();
  empty->FillBuffer(-1000);
  auto       region = head->GetLargestPossibleRegion();
  const auto keep = static_cast<itk::SizeValueType>(70.0 / head->GetSpacing()[2]);
  region.SetIndex(2, region.GetIndex(2) + static_cast<itk::IndexValueType>(region.GetSize(2) - keep));
  region.SetSize(2, keep);
  auto vault = itk::RegionOfInterestImageFilter<ImageType, ImageType>::New();
  vault->SetInput(head);
  vault->SetRegionOfInterest(region);
  vault->Update();
  cf::WriteImage(empty.GetPointer(), (dir / "empty.nrrd").string());
  cf::WriteImage(cf::test::MakeChestCT().GetPointer(), (dir / "chest.nrrd").string());
  cf::WriteImage(vault->GetOutput(), (dir / "vault.nrrd").string());
  cf::WriteImage(cf::test::HeadCTAsMR(head.GetPointer()).GetPointer(), (dir / "mr.nrrd").string());
  return { { "empty", "empty.nrrd: no bone surface" },
           { "chest", "chest.nrrd: no skull in the scan" },
           { "vault", "vault.nrrd: the jaw is not in the scan" },
           { "mr", "mr.nrrd: not a head CT" } };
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
