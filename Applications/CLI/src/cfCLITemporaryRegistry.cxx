#include "cfCLITemporaryRegistry.h"

#include <atomic>
#include <csignal>
#include <cstring>
#include <unistd.h>

namespace cf
{
namespace cli
{
namespace
{
constexpr int         MaximumTemporaries = 64;
constexpr std::size_t MaximumPathLength = 4096;
char                  g_Temporaries[MaximumTemporaries][MaximumPathLength];
char                  g_Folders[MaximumTemporaries][MaximumPathLength];
std::atomic<int>      g_NumberOfTemporaries{ 0 };
bool                  g_Installed = false;
struct sigaction      g_Previous[3];
const int             g_Signals[3] = { SIGINT, SIGTERM, SIGHUP };

extern "C" void
cfCLIRemoveTemporariesAndDie(int signalNumber)
{
  const int n = g_NumberOfTemporaries.load();
  for (int i = 0; i < n && i < MaximumTemporaries; ++i)
  {
    // unlink for files, rmdir for a temporary folder still empty; both are async-signal-safe.
    if (::unlink(g_Temporaries[i]) != 0)
    {
      ::rmdir(g_Temporaries[i]);
    }
    if (g_Folders[i][0])
    {
      ::rmdir(g_Folders[i]);
    }
  }
  std::signal(signalNumber, SIG_DFL);
  std::raise(signalNumber);
}
} // namespace

void
RegisterTemporary(const std::string & path, const std::string & folder)
{
  const int i = g_NumberOfTemporaries.load();
  if (i >= MaximumTemporaries || path.size() >= MaximumPathLength || folder.size() >= MaximumPathLength)
  {
    return; // still removed on normal failure; only the signal path misses it
  }
  std::memcpy(g_Temporaries[i], path.c_str(), path.size() + 1);
  std::memcpy(g_Folders[i], folder.c_str(), folder.size() + 1);
  g_NumberOfTemporaries.store(i + 1);
}

void
ClearTemporaries()
{
  g_NumberOfTemporaries.store(0);
}

bool
InstallTemporaryCleanupHandlers()
{
  if (g_Installed)
  {
    return false;
  }
  struct sigaction action;
  std::memset(&action, 0, sizeof(action));
  action.sa_handler = cfCLIRemoveTemporariesAndDie;
  sigemptyset(&action.sa_mask);
  for (int i = 0; i < 3; ++i)
  {
    sigaction(g_Signals[i], &action, &g_Previous[i]);
  }
  g_Installed = true;
  return true;
}

void
RestoreSignalHandlers()
{
  if (!g_Installed)
  {
    return;
  }
  for (int i = 0; i < 3; ++i)
  {
    sigaction(g_Signals[i], &g_Previous[i], nullptr);
  }
  g_Installed = false;
}
} // namespace cli
} // namespace cf
