#ifndef cfPhantomTemplates_h
#define cfPhantomTemplates_h

// The generic phantom templates (HeadPhantomCohortWriter::WriteTemplates) read back as CraniofacialTemplates, made
// once per process in a temporary folder that is removed again: for tests and benchmarks that fit templates.
#include "cfCraniofacialTemplates.h"
#include "cfHeadPhantomCohortWriter.h"

#include <filesystem>
#include <string>
#include <unistd.h>

namespace cf
{
namespace test
{
inline const CraniofacialTemplates &
PhantomTemplates()
{
  static const CraniofacialTemplates templates = [] {
    const std::filesystem::path folder =
      std::filesystem::temp_directory_path() / ("cfPhantomTemplates-" + std::to_string(::getpid()));
    std::filesystem::remove_all(folder);
    HeadPhantomCohortWriter::WriteTemplates(folder.string());
    auto t = CraniofacialTemplates::Read(folder.string());
    std::filesystem::remove_all(folder);
    return t;
  }();
  return templates;
}
} // namespace test
} // namespace cf

#endif
