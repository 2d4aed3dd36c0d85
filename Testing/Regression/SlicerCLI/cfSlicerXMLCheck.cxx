// cfSlicerXMLCheck: checks 3D Slicer CLI modules the way Slicer will meet them.
//
//   cfSlicerXMLCheck [FILE]                  check a module description (stdin when FILE is absent or "-")
//   cfSlicerXMLCheck --run EXE               run `EXE --xml` as Slicer does (first argument, 5 s limit,
//                                            stderr must stay empty, exit 0) and check what it prints
//   cfSlicerXMLCheck --help-of EXE           `EXE --help` exits 0, prints a usage, nothing on stderr
//   cfSlicerXMLCheck --invoke EXE name=value...
//                                            run EXE with the command line Slicer would build from those
//                                            values (and --returnparameterfile when the module has return
//                                            parameters); check exit 0, progress tags, return parameters
//
// Prints one line per violation on stderr and exits 1 when there is any, 0 otherwise.
#include "cfSlicerXMLChecker.h"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

namespace
{
struct ProcessResult
{
  int         ExitCode{ -1 };
  bool        TimedOut{ false };
  std::string Out;
  std::string Err;
  double      Seconds{ 0 };
};

/** Runs `program args...` with stdout and stderr captured separately; kills it after `timeout` seconds. */
ProcessResult
RunProcess(const std::string & program, const std::vector<std::string> & args, double timeout)
{
  int outPipe[2], errPipe[2];
  if (pipe(outPipe) != 0 || pipe(errPipe) != 0)
  {
    throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  }
  const auto  start = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid < 0)
  {
    throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  }
  if (pid == 0)
  {
    dup2(outPipe[1], 1);
    dup2(errPipe[1], 2);
    close(outPipe[0]);
    close(errPipe[0]);
    close(outPipe[1]);
    close(errPipe[1]);
    std::vector<char *> argv;
    argv.push_back(const_cast<char *>(program.c_str()));
    for (const std::string & a : args)
    {
      argv.push_back(const_cast<char *>(a.c_str()));
    }
    argv.push_back(nullptr);
    execv(program.c_str(), argv.data());
    std::fprintf(stderr, "cannot run %s: %s\n", program.c_str(), std::strerror(errno));
    _exit(127);
  }
  close(outPipe[1]);
  close(errPipe[1]);
  ProcessResult result;
  pollfd        fds[2] = { { outPipe[0], POLLIN, 0 }, { errPipe[0], POLLIN, 0 } };
  int           openCount = 2;
  while (openCount > 0)
  {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (elapsed > timeout)
    {
      result.TimedOut = true;
      kill(pid, SIGKILL);
      break;
    }
    const int ready = poll(fds, 2, 100);
    if (ready < 0 && errno != EINTR)
    {
      break;
    }
    for (int i = 0; i < 2; ++i)
    {
      if (fds[i].fd >= 0 && (fds[i].revents & (POLLIN | POLLHUP | POLLERR)))
      {
        char          buffer[4096];
        const ssize_t n = read(fds[i].fd, buffer, sizeof(buffer));
        if (n > 0)
        {
          (i == 0 ? result.Out : result.Err).append(buffer, static_cast<std::size_t>(n));
        }
        else
        {
          close(fds[i].fd);
          fds[i].fd = -1;
          --openCount;
        }
      }
    }
  }
  for (auto & fd : fds)
  {
    if (fd.fd >= 0)
    {
      close(fd.fd);
    }
  }
  int status = 0;
  waitpid(pid, &status, 0);
  result.Seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.ExitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  return result;
}

int
Report(const std::string & what, const std::vector<std::string> & problems)
{
  for (const std::string & p : problems)
  {
    std::cerr << what << ": " << p << "\n";
  }
  if (problems.empty())
  {
    std::cout << what << ": OK\n";
  }
  return problems.empty() ? 0 : 1;
}

/** `EXE --xml` as Slicer runs it; returns the XML, adds problems for stderr output, exit code, time. */
std::string
ProbeXML(const std::string & exe, std::vector<std::string> & problems)
{
  const ProcessResult r = RunProcess(exe, { "--xml" }, 5.0);
  if (r.TimedOut)
  {
    problems.push_back("--xml took more than 5 s (Slicer gives up)");
  }
  if (r.ExitCode != 0)
  {
    problems.push_back("--xml exited with " + std::to_string(r.ExitCode));
  }
  if (!r.Err.empty())
  {
    problems.push_back("--xml wrote to stderr (Slicer rejects the module): " + r.Err.substr(0, 200));
  }
  return r.Out;
}
} // namespace

int
main(int argc, char * argv[])
{
  const std::vector<std::string> args(argv + 1, argv + argc);
  try
  {
    if (args.size() >= 2 && args[0] == "--run")
    {
      std::vector<std::string> problems;
      const std::string        xml = ProbeXML(args[1], problems);
      for (const std::string & v : cf::slicer::CheckModuleDescription(xml))
      {
        problems.push_back(v);
      }
      return Report(args[1] + " --xml", problems);
    }
    if (args.size() >= 2 && args[0] == "--help-of")
    {
      std::vector<std::string> problems;
      const ProcessResult      r = RunProcess(args[1], { "--help" }, 30.0);
      if (r.ExitCode != 0)
      {
        problems.push_back("--help exited with " + std::to_string(r.ExitCode));
      }
      if (r.Out.find("USAGE") == std::string::npos && r.Out.find("Usage") == std::string::npos)
      {
        problems.push_back("--help printed no usage");
      }
      if (!r.Err.empty())
      {
        problems.push_back("--help wrote to stderr: " + r.Err.substr(0, 200));
      }
      return Report(args[1] + " --help", problems);
    }
    if (args.size() >= 2 && args[0] == "--invoke")
    {
      const std::string        exe = args[1];
      std::vector<std::string> problems;
      const std::string        xml = ProbeXML(exe, problems);
      cf::slicer::ModuleXML    module;
      for (const std::string & v : cf::slicer::CheckModuleDescription(xml, &module))
      {
        problems.push_back(v);
      }
      if (!problems.empty())
      {
        return Report(exe, problems);
      }
      bool hasReturn = false;
      for (const auto & p : module.Parameters)
      {
        hasReturn = hasReturn || p.IsReturnParameter();
      }
      const std::string returnFile =
        hasReturn ? "cfSlicerXMLCheck-" + std::to_string(getpid()) + "-returnparameters.txt" : "";
      const std::vector<std::string> command =
        cf::slicer::SlicerCommandLine(module, std::vector<std::string>(args.begin() + 2, args.end()), returnFile);
      std::string line = exe;
      for (const std::string & c : command)
      {
        line += " " + c;
      }
      std::cout << "running: " << line << "\n";
      const ProcessResult r = RunProcess(exe, command, 600.0);
      std::cout << r.Out;
      if (r.ExitCode != 0)
      {
        problems.push_back("exited with " + std::to_string(r.ExitCode) + ": " + r.Err);
      }
      int stages = 0;
      for (const std::string & v : cf::slicer::CheckProgressTags(r.Out, &stages))
      {
        problems.push_back(v);
      }
      if (hasReturn)
      {
        std::ifstream     in(returnFile);
        const std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        if (!in.is_open())
        {
          problems.push_back("no return parameter file written");
        }
        for (const std::string & v : cf::slicer::CheckReturnParameterFile(module, content))
        {
          problems.push_back(v);
        }
        std::cout << "return parameters:\n" << content;
        std::remove(returnFile.c_str());
      }
      std::cout << stages << " progress stage(s), " << r.Seconds << " s\n";
      return Report(exe, problems);
    }
    if (args.size() > 1 || (!args.empty() && args[0].rfind("--", 0) == 0))
    {
      std::cerr << "usage: cfSlicerXMLCheck [FILE | --run EXE | --help-of EXE | --invoke EXE name=value...]\n";
      return 2;
    }
    std::string xml;
    std::string what = "stdin";
    if (args.empty() || args[0] == "-")
    {
      xml.assign(std::istreambuf_iterator<char>(std::cin), std::istreambuf_iterator<char>());
    }
    else
    {
      std::ifstream in(args[0]);
      if (!in)
      {
        std::cerr << args[0] << ": cannot open\n";
        return 1;
      }
      xml.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      what = args[0];
    }
    return Report(what, cf::slicer::CheckModuleDescription(xml));
  }
  catch (const std::exception & e)
  {
    std::cerr << "cfSlicerXMLCheck: " << e.what() << "\n";
    return 1;
  }
}
