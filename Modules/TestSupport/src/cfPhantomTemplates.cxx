#include "cfPhantomTemplates.h"
#include "cfHeadPhantomCohortWriter.h"

#include <filesystem>
#include <string>
#include <unistd.h>

namespace cf
{
namespace test
{
const CraniofacialTemplates &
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
