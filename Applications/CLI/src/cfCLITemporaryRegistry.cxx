#include "cfCLITemporaryRegistry.h"

#include <atomic>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <sys/syscall.h>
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

// Removes everything inside the folder open as `folder` (closed on return), a few levels deep, with
// async-signal-safe calls only (openat, unlinkat, close; getdents64 is a bare system call). A writer killed
// mid-write leaves its own temporaries and companion files in our hidden folder, so rmdir alone would fail.
void
RemoveFolderContents(int folder, int depth)
{
  alignas(8) char buffer[4096];
  bool            removedSome = true;
  // Unlinking while reading the same directory may skip entries: re-read until a pass removes nothing.
  while (removedSome)
  {
    removedSome = false;
    ::lseek(folder, 0, SEEK_SET);
    for (;;)
    {
      const long n = ::syscall(SYS_getdents64, folder, buffer, sizeof(buffer));
      if (n <= 0)
      {
        break;
      }
      for (long offset = 0; offset < n;)
      {
        // struct linux_dirent64: ino (8), off (8), reclen (2), type (1), name
        unsigned short length = 0;
        std::memcpy(&length, buffer + offset + 16, sizeof(length));
        const char * name = buffer + offset + 19;
        offset += length;
        if (length == 0)
        {
          break;
        }
        if (name[0] == '.' && (name[1] == 0 || (name[1] == '.' && name[2] == 0)))
        {
          continue;
        }
        if (::unlinkat(folder, name, 0) == 0)
        {
          removedSome = true;
          continue;
        }
        if (depth > 0)
        {
          const int child = ::openat(folder, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
          if (child >= 0)
          {
            RemoveFolderContents(child, depth - 1);
          }
        }
        if (::unlinkat(folder, name, AT_REMOVEDIR) == 0)
        {
          removedSome = true;
        }
      }
    }
  }
  ::close(folder);
}

void
RemoveFolder(const char * path)
{
  const int folder = ::open(path, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (folder >= 0)
  {
    RemoveFolderContents(folder, 4);
  }
  ::rmdir(path);
}

extern "C" void
cfCLIRemoveTemporariesAndDie(int signalNumber)
{
  const int n = g_NumberOfTemporaries.load();
  for (int i = 0; i < n && i < MaximumTemporaries; ++i)
  {
    if (::unlink(g_Temporaries[i]) != 0)
    {
      RemoveFolder(g_Temporaries[i]); // a folder output
    }
    if (g_Folders[i][0])
    {
      RemoveFolder(g_Folders[i]);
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
