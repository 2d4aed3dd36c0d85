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
//   cfSlicerXMLCheck --modules-folder DIR NAME...
//                                            DIR holds exactly the programs NAME... (the Slicer modules the
//                                            project declares: Slicer runs every program there with --xml), and
//                                            each prints a module description within 5 s
//   cfSlicerXMLCheck --terminal-progress EXE name=value...
//                                            the Slicer command line of --invoke, run under a pseudo-terminal:
//                                            progress as one line rewritten with '\r', no Slicer tags
//   cfSlicerXMLCheck --guide-tables DIR NAME...
//                                            the Markdown tables of modules NAME... of DIR (from their --xml)
//   cfSlicerXMLCheck --update-guide GUIDE DIR NAME...
//   cfSlicerXMLCheck --check-guide GUIDE DIR NAME...
//                                            write those tables into GUIDE between its marker comments, or check
//                                            that they are there as generated
//
// Prints one line per violation on stderr and exits 1 when there is any, 0 otherwise.
#include "cfSlicerXMLChecker.h"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <algorithm>
#include <filesystem>
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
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

/** In a forked child: replaces it with `program args...`, or exits 127 saying why not. */
[[noreturn]] void
Exec(const std::string & program, const std::vector<std::string> & args)
{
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
    Exec(program, args);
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

namespace fs = std::filesystem;

/** Slicer's command line for `exe` from name=value assignments (and the return parameter file, when the module
 * has return parameters); problems of its XML go to `problems`. */
std::vector<std::string>
SlicerInvocation(const std::string & exe, const std::vector<std::string> & assignments,
                 std::vector<std::string> & problems, cf::slicer::ModuleXML & module, std::string & returnFile)
{
  const std::string xml = ProbeXML(exe, problems);
  for (const std::string & v : cf::slicer::CheckModuleDescription(xml, &module))
  {
    problems.push_back(v);
  }
  bool hasReturn = false;
  for (const auto & p : module.Parameters)
  {
    hasReturn = hasReturn || p.IsReturnParameter();
  }
  returnFile = hasReturn ? "cfSlicerXMLCheck-" + std::to_string(getpid()) + "-returnparameters.txt" : "";
  return problems.empty() ? cf::slicer::SlicerCommandLine(module, assignments, returnFile) : std::vector<std::string>();
}

/** Runs `program args...` on a pseudo-terminal (stdout and stderr both on it), as a person at a terminal would. */
ProcessResult
RunOnTerminal(const std::string & program, const std::vector<std::string> & args, double timeout)
{
  int         master = -1;
  const auto  start = std::chrono::steady_clock::now();
  const pid_t pid = forkpty(&master, nullptr, nullptr, nullptr);
  if (pid < 0)
  {
    throw std::runtime_error(std::string("forkpty: ") + std::strerror(errno));
  }
  if (pid == 0)
  {
    Exec(program, args);
  }
  ProcessResult result;
  pollfd        fd{ master, POLLIN, 0 };
  for (;;)
  {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > timeout)
    {
      result.TimedOut = true;
      kill(pid, SIGKILL);
      break;
    }
    const int ready = poll(&fd, 1, 100);
    if (ready < 0 && errno != EINTR)
    {
      break;
    }
    if (ready > 0)
    {
      char          buffer[4096];
      const ssize_t n = read(master, buffer, sizeof(buffer));
      if (n <= 0)
      {
        break; // EIO once the program has exited and closed the terminal
      }
      result.Out.append(buffer, static_cast<std::size_t>(n));
    }
  }
  close(master);
  int status = 0;
  waitpid(pid, &status, 0);
  result.Seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.ExitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  return result;
}

/** A terminal run's progress: rewritten lines ('\r' not ending a line), no Slicer tags, percents that never go
 * back, a final newline. */
std::vector<std::string>
CheckTerminalProgress(const std::string & out)
{
  std::vector<std::string> problems;
  if (out.find("<filter-") != std::string::npos)
  {
    problems.push_back("Slicer's progress tags on a terminal");
  }
  std::size_t rewrites = 0;
  int         lastPercent = -1;
  for (std::size_t i = out.find('\r'); i != std::string::npos; i = out.find('\r', i + 1))
  {
    if (i + 1 < out.size() && out[i + 1] == '\n')
    {
      continue; // the terminal's own end of line
    }
    const std::string line = out.substr(i + 1, out.find_first_of("\r\n", i + 1) - i - 1);
    if (line.find("  elapsed ") == std::string::npos)
    {
      continue; // the program's own text, or the blanks that clear the line before it
    }
    ++rewrites;
    const std::size_t sign = line.find('%');
    if (sign != std::string::npos && sign >= 3)
    {
      const int percent = std::atoi(line.substr(sign - 3, 3).c_str());
      if (percent < lastPercent)
      {
        problems.push_back("the progress line goes back from " + std::to_string(lastPercent) + " % to " +
                           std::to_string(percent) + " %");
      }
      lastPercent = std::max(lastPercent, percent);
    }
  }
  if (rewrites < 2)
  {
    problems.push_back("no progress line rewritten in place ('\\r')");
  }
  if (lastPercent != 100)
  {
    problems.push_back("the progress line did not reach 100 %");
  }
  if (out.size() < 2 || out.compare(out.size() - 2, 2, "\r\n") != 0)
  {
    problems.push_back("the output does not end with a newline");
  }
  return problems;
}

/** Every program of `dir` is one of `names` and every name is a program there; each prints its module
 * description (root <executable>, Slicer's rules) within Slicer's 5 s. */
std::vector<std::string>
CheckModulesFolder(const std::string & dir, const std::vector<std::string> & names)
{
  std::vector<std::string> problems;
  std::vector<std::string> present;
  for (const auto & e : fs::directory_iterator(dir))
  {
    present.push_back(e.path().filename().string());
  }
  std::sort(present.begin(), present.end());
  for (const std::string & p : present)
  {
    if (std::find(names.begin(), names.end(), p) == names.end())
    {
      problems.push_back(p + ": not a Slicer module the project declares (cf_add_cli), yet in " + dir +
                         ", where Slicer runs every program with --xml (left by an older build? remove it)");
    }
  }
  for (const std::string & n : names)
  {
    if (std::find(present.begin(), present.end(), n) == present.end())
    {
      problems.push_back(n + ": declared Slicer module missing from " + dir);
      continue;
    }
    std::vector<std::string> own;
    const std::string        xml = ProbeXML(dir + "/" + n, own);
    for (const std::string & v : cf::slicer::CheckModuleDescription(xml))
    {
      own.push_back(v);
    }
    for (const std::string & v : own)
    {
      problems.push_back(n + " --xml: " + v);
    }
  }
  return problems;
}

/** Text for a Markdown table cell: one line, '|' escaped. */
std::string
Cell(const std::string & text)
{
  std::string out;
  bool        blank = false;
  for (const char c : text)
  {
    if (c == '\n' || c == '\r' || c == '\t' || c == ' ')
    {
      blank = !out.empty();
      continue;
    }
    if (blank)
    {
      out += ' ';
      blank = false;
    }
    if (c == '|')
    {
      out += '\\';
    }
    out += c;
  }
  return out;
}

std::string
KindOf(const cf::slicer::ModuleParameter & p)
{
  static const std::map<std::string, std::string> names{ { "image", "volume" },
                                                         { "geometry", "model" },
                                                         { "pointfile", "point list" },
                                                         { "directory", "folder" },
                                                         { "integer-vector", "integer vector" },
                                                         { "float-vector", "float vector" },
                                                         { "double-vector", "double vector" },
                                                         { "string-vector", "string vector" } };
  std::string                                     kind;
  if (p.Tag.find("-enumeration") != std::string::npos)
  {
    for (const std::string & e : p.Elements)
    {
      kind += (kind.empty() ? "" : " / ") + e;
    }
  }
  else
  {
    const auto n = names.find(p.Tag);
    kind = n != names.end() ? n->second : p.Tag;
  }
  if (p.Multiple)
  {
    kind += ", repeatable";
  }
  if (!p.Minimum.empty() || !p.Maximum.empty())
  {
    kind += " in [" + p.Minimum + ", " + p.Maximum + "]";
  }
  const bool fileLike = p.Tag == "image" || p.Tag == "geometry" || p.Tag == "transform" || p.Tag == "table" ||
                        p.Tag == "file" || p.Tag == "directory" || p.Tag == "pointfile";
  if (fileLike)
  {
    kind += p.Channel == "output" ? " (output)" : " (input)";
  }
  if (!p.FileExtensions.empty())
  {
    kind += " " + p.FileExtensions;
  }
  return Cell(kind);
}

/** The guide's section of one module: title, menu, full description, one table per parameter group. */
std::string
ModuleTables(const std::string & executable, const cf::slicer::ModuleXML & m)
{
  std::ostringstream md;
  md << "### " << m.Title << " (`" << executable << "`)\n\n";
  std::string menu = m.Category;
  for (std::size_t dot = menu.find('.'); dot != std::string::npos; dot = menu.find('.', dot))
  {
    menu.replace(dot, 1, " → ");
  }
  md << "Menu: **" << menu << " → " << m.Title << "**. " << Cell(m.Description) << "\n";
  for (std::size_t g = 0; g < m.Groups.size(); ++g)
  {
    const auto & group = m.Groups[g];
    md << "\n**" << Cell(group.Label) << "**" << (group.Advanced ? " (advanced: collapsed in Slicer)" : "")
       << (group.Description.empty() ? "" : ": " + Cell(group.Description)) << "\n\n";
    md << "| Parameter (Slicer label) | Command line | Kind | Default | What it is |\n|---|---|---|---|---|\n";
    for (const auto & p : m.Parameters)
    {
      if (p.Group != static_cast<int>(g))
      {
        continue;
      }
      std::string where;
      if (p.IsReturnParameter())
      {
        where = "returned: `" + p.Name + "`";
      }
      else if (!p.Index.empty())
      {
        where = "positional " + std::to_string(std::atoi(p.Index.c_str()) + 1);
      }
      else
      {
        where = "`" + (p.LongFlag.empty() ? "-" + p.Flag : "--" + p.LongFlag) + "`";
      }
      md << "| " << Cell(p.Label) << " | " << where << " | " << KindOf(p) << " | " << Cell(p.Default) << " | "
         << Cell(p.Description) << " |\n";
    }
  }
  return md.str();
}

const char * const GuideBegin = "<!-- BEGIN module tables: generated from each module's --xml by "
                                "`cmake --build build --target update-slicer-guide`; do not edit by hand -->";
const char * const GuideEnd = "<!-- END module tables -->";

/** The tables of every module of `names` found in `dir`, in that order; problems of a module's XML are added. */
std::string
GuideTables(const std::string & dir, const std::vector<std::string> & names, std::vector<std::string> & problems)
{
  std::string tables;
  for (const std::string & n : names)
  {
    const std::string exe = dir + "/" + n;
    if (!fs::exists(exe))
    {
      problems.push_back(n + ": not in " + dir + " (build it first)");
      continue;
    }
    std::vector<std::string> own;
    cf::slicer::ModuleXML    module;
    const std::string        xml = ProbeXML(exe, own);
    for (const std::string & v : cf::slicer::CheckModuleDescription(xml, &module))
    {
      own.push_back(v);
    }
    for (const std::string & v : own)
    {
      problems.push_back(n + " --xml: " + v);
    }
    tables += (tables.empty() ? "" : "\n") + ModuleTables(n, module);
  }
  return tables;
}

/** The guide's text and the positions just after its begin marker line and at its end marker; throws when the
 * markers are missing. */
std::string
ReadGuide(const std::string & guide, std::size_t & from, std::size_t & to)
{
  std::ifstream     in(guide);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.is_open() && text.empty())
  {
    throw std::runtime_error(guide + ": cannot open");
  }
  const std::size_t begin = text.find(GuideBegin);
  to = text.find(GuideEnd);
  if (begin == std::string::npos || to == std::string::npos || to < begin)
  {
    throw std::runtime_error(guide + ": no marker comments " + GuideBegin + " ... " + GuideEnd);
  }
  from = text.find('\n', begin) + 1;
  return text;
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
      const std::string              exe = args[1];
      std::vector<std::string>       problems;
      cf::slicer::ModuleXML          module;
      std::string                    returnFile;
      const std::vector<std::string> command =
        SlicerInvocation(exe, std::vector<std::string>(args.begin() + 2, args.end()), problems, module, returnFile);
      if (!problems.empty())
      {
        return Report(exe, problems);
      }
      const bool  hasReturn = !returnFile.empty();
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
    if (args.size() >= 2 && args[0] == "--modules-folder")
    {
      return Report(args[1], CheckModulesFolder(args[1], std::vector<std::string>(args.begin() + 2, args.end())));
    }
    if (args.size() >= 2 && args[0] == "--terminal-progress")
    {
      std::vector<std::string>       problems;
      cf::slicer::ModuleXML          module;
      std::string                    returnFile;
      const std::vector<std::string> command =
        SlicerInvocation(args[1], std::vector<std::string>(args.begin() + 2, args.end()), problems, module, returnFile);
      if (!problems.empty())
      {
        return Report(args[1], problems);
      }
      const ProcessResult r = RunOnTerminal(args[1], command, 600.0);
      std::cout << r.Out;
      if (r.ExitCode != 0 || r.TimedOut)
      {
        problems.push_back("exited with " + std::to_string(r.ExitCode));
      }
      for (const std::string & v : CheckTerminalProgress(r.Out))
      {
        problems.push_back(v);
      }
      if (!returnFile.empty())
      {
        std::remove(returnFile.c_str());
      }
      return Report(args[1] + " on a terminal", problems);
    }
    if (args.size() >= 2 && args[0] == "--guide-tables")
    {
      std::vector<std::string> problems;
      std::cout << GuideTables(args[1], std::vector<std::string>(args.begin() + 2, args.end()), problems);
      return problems.empty() ? 0 : Report(args[1], problems);
    }
    if (args.size() >= 3 && (args[0] == "--update-guide" || args[0] == "--check-guide"))
    {
      std::vector<std::string> problems;
      const std::string tables = GuideTables(args[2], std::vector<std::string>(args.begin() + 3, args.end()), problems);
      if (!problems.empty())
      {
        return Report(args[2], problems);
      }
      std::size_t       from = 0, to = 0;
      const std::string text = ReadGuide(args[1], from, to);
      const std::string wanted = text.substr(0, from) + "\n" + tables + "\n" + text.substr(to);
      if (args[0] == "--check-guide")
      {
        if (wanted != text)
        {
          problems.push_back("its module tables differ from the modules' --xml; regenerate them with "
                             "`cmake --build build --target update-slicer-guide`");
        }
        return Report(args[1], problems);
      }
      if (wanted != text)
      {
        std::ofstream(args[1], std::ios::binary) << wanted;
      }
      std::cout << args[1] << ": module tables " << (wanted != text ? "updated" : "already up to date") << "\n";
      return 0;
    }
    if (args.size() > 1 || (!args.empty() && args[0].rfind("--", 0) == 0))
    {
      std::cerr << "usage: cfSlicerXMLCheck [FILE | --run EXE | --help-of EXE | --invoke EXE name=value... | "
                   "--terminal-progress "
                   "EXE name=value... | --modules-folder DIR NAME... | --guide-tables DIR NAME... | --update-guide "
                   "GUIDE DIR NAME... | --check-guide GUIDE DIR NAME...]\n";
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
