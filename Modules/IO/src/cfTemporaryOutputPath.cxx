#include "cfTemporaryOutputPath.h"

#include "cfMacro.h"

#include <atomic>
#include <filesystem>
#include <system_error>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;

namespace cf
{
namespace
{
std::atomic<unsigned long> temporaryCounter{ 0 };
}

TemporaryOutputPath::TemporaryOutputPath(const std::string & finalPath)
  : m_FinalPath(finalPath)
{
  if (finalPath.empty())
  {
    cfThrowMacro("output path is empty");
  }
  const fs::path  target(finalPath);
  const fs::path  name = target.filename();
  fs::path        parent = target.parent_path();
  std::error_code ec;
  if (name.empty() || name == "." || name == "..")
  {
    cfThrowMacro(finalPath << ": not a valid output file name");
  }
  if (parent.empty())
  {
    parent = ".";
  }
  if (!fs::is_directory(parent, ec))
  {
    cfThrowMacro(finalPath << ": output folder " << parent.string() << " does not exist");
  }
  // The pid and a counter keep concurrent writers (processes of a batch, threads of one) apart.
  const fs::path folder = parent / ("." + name.string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                                    std::to_string(temporaryCounter.fetch_add(1)));
  if (!fs::create_directory(folder, ec) || ec)
  {
    cfThrowMacro(finalPath << ": cannot create a temporary folder in " << parent.string() << " ("
                           << (ec ? ec.message() : std::string("it exists already")) << ")");
  }
  m_Folder = folder.string();
  m_Path = (folder / name).string();
}

TemporaryOutputPath::~TemporaryOutputPath()
{
  if (!m_Folder.empty())
  {
    std::error_code ec;
    fs::remove_all(m_Folder, ec); // never throw from a destructor; a leftover hidden folder is harmless
  }
}

void
TemporaryOutputPath::Commit()
{
  if (m_Committed)
  {
    return;
  }
  std::error_code ec;
  if (!fs::exists(m_Path, ec))
  {
    cfThrowMacro(m_FinalPath << ": the writer produced no output");
  }
  const fs::path        parent = fs::path(m_Folder).parent_path();
  const fs::path        mainName = fs::path(m_Path).filename();
  std::vector<fs::path> entries;
  for (const auto & entry : fs::directory_iterator(m_Folder, ec))
  {
    if (entry.path().filename() != mainName)
    {
      entries.push_back(entry.path());
    }
  }
  entries.push_back(m_Path);
  for (const auto & from : entries)
  {
    const fs::path to = parent / from.filename();
    if (fs::is_directory(to, ec))
    {
      if (!fs::is_directory(from, ec))
      {
        cfThrowMacro(to.string() << ": is a folder; cannot replace it with a file");
      }
      if (!fs::is_empty(to, ec))
      {
        cfThrowMacro(to.string() << ": folder exists and is not empty; will not overwrite it");
      }
      fs::remove(to, ec);
    }
    fs::rename(from, to, ec);
    if (ec)
    {
      cfThrowMacro(to.string() << ": cannot move the written output into place (" << ec.message() << ")");
    }
  }
  m_Committed = true;
  fs::remove_all(m_Folder, ec);
  m_Folder.clear();
}
} // namespace cf
