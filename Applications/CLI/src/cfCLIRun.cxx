#include "cfCLIRun.h"

#include "cfCLIOutputWindow.h"
#include "cfCLITemporaryRegistry.h"
#include "cfCLIUtilities.h"
#include "cfMacro.h"

#include "itkMacro.h"

#include <tclap/CmdLine.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <utility>
#include <unistd.h>

namespace fs = std::filesystem;

namespace cf
{
namespace cli
{
namespace
{
/** A command-line mistake: reported like any failure, but with exit code 2. */
struct UsageError
{
  std::string Message;
};

std::string
HelpText(const ParameterDescription & p)
{
  auto sentence = [](std::string t) {
    t = Trim(t);
    if (!t.empty() && t.back() != '.' && t.back() != '!' && t.back() != '?')
    {
      t += '.';
    }
    return t;
  };
  std::string text = sentence(p.GetLabel());
  if (!p.GetDescription().empty() && p.GetDescription() != p.GetLabel())
  {
    text += " " + sentence(p.GetDescription());
  }
  if (p.IsEnumeration())
  {
    text += " One of: " + Join(p.GetElements(), ", ") + ".";
  }
  if (p.HasConstraints())
  {
    text += " Range [" + FormatNumber(p.GetMinimum()) + ", " + FormatNumber(p.GetMaximum()) + "].";
  }
  if (p.HasDefault() && !p.GetDefault().empty() && p.GetKind() != ParameterKind::Boolean)
  {
    text += " Default: " + p.GetDefault() + ".";
  }
  if (p.IsOutput())
  {
    text += " (output)";
  }
  return text;
}

std::string
TypeText(const ParameterDescription & p)
{
  switch (p.GetKind())
  {
    case ParameterKind::Point:
      return "x,y,z";
    case ParameterKind::Region:
      return "x,y,z,rx,ry,rz";
    case ParameterKind::IntegerVector:
    case ParameterKind::FloatVector:
    case ParameterKind::DoubleVector:
    case ParameterKind::StringVector:
      return std::string(p.GetTag()) + " a,b,...";
    default:
      return p.GetTag();
  }
}

/** Throws UsageError when `text` is not a valid value of `p` (type, count, enumeration, constraints). */
void
CheckValue(const ParameterDescription & p, const std::string & text)
{
  const std::string              who = p.GetDisplayName();
  const std::vector<std::string> pieces = NumericPieces(p.GetKind(), text);
  const bool                     integral = IsIntegerKind(p.GetKind());
  std::vector<double>            numbers;
  if (!ParseNumbers(p.GetKind(), pieces, numbers))
  {
    throw UsageError{ who + ": '" + text + "' is not " + (integral ? "an integer" : "a number") +
                      (pieces.size() > 1 ? " list" : "") };
  }
  if (p.GetKind() == ParameterKind::Point && numbers.size() != 3)
  {
    throw UsageError{ who + ": '" + text + "' is not a point x,y,z" };
  }
  if (p.GetKind() == ParameterKind::Region && numbers.size() != 6)
  {
    throw UsageError{ who + ": '" + text + "' is not a region x,y,z,rx,ry,rz" };
  }
  if (p.IsEnumeration())
  {
    const auto & e = p.GetElements();
    bool         found = std::find(e.begin(), e.end(), Trim(text)) != e.end();
    if (!found && !numbers.empty())
    {
      // "1.0" names the element "1" of a double enumeration.
      found = std::any_of(e.begin(), e.end(), [&](const std::string & element) {
        double v = 0;
        return ParseDouble(element, v) && v == numbers.front();
      });
    }
    if (!found)
    {
      throw UsageError{ who + ": '" + text + "' is not one of " + Join(e, ", ") };
    }
  }
  if (p.HasConstraints())
  {
    for (const double v : numbers)
    {
      if (v < p.GetMinimum() || v > p.GetMaximum())
      {
        throw UsageError{ who + ": " + FormatNumber(v) + " is outside [" + FormatNumber(p.GetMinimum()) + ", " +
                          FormatNumber(p.GetMaximum()) + "]" };
      }
    }
  }
}

/** Folder that will receive `path`, which must exist and be writable. */
void
CheckWritableFolder(const std::string & path)
{
  const fs::path  final(path);
  const fs::path  folder = final.has_parent_path() ? final.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
  {
    cfThrowMacro(path << ": folder " << folder.string() << " does not exist");
  }
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
  {
    cfThrowMacro(path << ": folder " << folder.string() << " is not writable");
  }
}

class CoutRedirect
{
public:
  explicit CoutRedirect(std::ostream & out)
    : m_Old(&out == &std::cout ? nullptr : std::cout.rdbuf(out.rdbuf()))
  {}
  ~CoutRedirect()
  {
    if (m_Old)
    {
      std::cout.rdbuf(m_Old);
    }
  }
  CoutRedirect(const CoutRedirect &) = delete;
  CoutRedirect &
  operator=(const CoutRedirect &) = delete;

private:
  std::streambuf * m_Old;
};

/** Prints a failure as one line "<executable>: <message>" on the error stream and gives the exit code back. */
class FailureReport
{
public:
  FailureReport(std::string executable, std::ostream & err)
    : m_Executable(std::move(executable))
    , m_Err(err)
  {}
  int
  operator()(const std::string & message, int code) const
  {
    m_Err << m_Executable << ": " << OneLine(message) << std::endl;
    return code;
  }

private:
  std::string    m_Executable;
  std::ostream & m_Err;
};

/** TCLAP reads either "--flag value" or "--flag=value" (one delimiter for all): "--flag=value" of a flag that takes a
 * value becomes two arguments, and the program's name comes first. */
std::vector<std::string>
SplitFlagValues(const std::vector<std::string> & arguments, const ModuleDescription & description)
{
  std::set<std::string> valueLongFlags{ "returnparameterfile", "processinformationaddress" };
  for (const ParameterDescription & p : description.GetParameters())
  {
    if (p.GetKind() != ParameterKind::Boolean && p.HasFlag())
    {
      valueLongFlags.insert(p.GetLongFlag().empty() ? p.GetName() : p.GetLongFlag());
    }
  }
  std::vector<std::string> args{ description.GetExecutable() };
  for (const std::string & a : arguments)
  {
    const std::string::size_type eq = a.find('=');
    if (a.compare(0, 2, "--") == 0 && eq != std::string::npos && valueLongFlags.count(a.substr(2, eq - 2)))
    {
      args.push_back(a.substr(0, eq));
      args.push_back(a.substr(eq + 1));
    }
    else
    {
      args.push_back(a);
    }
  }
  return args;
}

/** The TCLAP parser of a module: one argument per declared parameter, and the flags every CLI takes (--xml, --echo,
 * --quiet, Slicer's --returnparameterfile and --processinformationaddress). */
class CommandLine
{
public:
  explicit CommandLine(const ModuleDescription & description)
    : m_Command(Message(description), ' ', description.GetVersion().empty() ? "unknown" : description.GetVersion(),
                true)
    , m_XML("", "xml", "Print the 3D Slicer module description and exit (must come first).", false)
    , m_Echo("", "echo", "Print the parsed arguments before running.", false)
    , m_Quiet("", "quiet", "Do not print progress.", false)
    , m_ReturnParameterFile("", "returnparameterfile", "Write the return parameters (name = value lines) to this file.",
                            false, "", "file")
    , m_ProcessInformationAddress(
        "", "processinformationaddress",
        "Accepted for 3D Slicer and ignored (used only by modules loaded as shared libraries).", false, "", "address")
  {
    m_Command.setExceptionHandling(false);
    // TCLAP lists flagged options in reverse order of adding; add backwards so --help follows the declaration.
    m_Command.add(m_ProcessInformationAddress);
    m_Command.add(m_ReturnParameterFile);
    m_Command.add(m_Quiet);
    m_Command.add(m_Echo);
    m_Command.add(m_XML);
    this->AddParameters(description);
  }

  /** Parses `args` (the program's name first). Returns the exit code when the run ends here: --help and --version
   * (printed on `out`), or a command-line mistake (reported, 2). */
  std::optional<int>
  Parse(std::vector<std::string> & args, std::ostream & out, const FailureReport & report)
  {
    try
    {
      CoutRedirect redirect(out); // TCLAP prints --help and --version to std::cout
      m_Command.parse(args);
    }
    catch (const TCLAP::ExitException & e)
    {
      return e.getExitStatus();
    }
    catch (const TCLAP::ArgException & e)
    {
      std::string where = e.argId();
      if (where.compare(0, 10, "Argument: ") == 0)
      {
        where.erase(0, 10);
      }
      where = Trim(where);
      return report((where.empty() ? std::string() : where + ": ") + e.error() + " (see --help)", 2);
    }
    return std::nullopt;
  }

  /** The parsed text of parameter `p` (its default when not given), one string per occurrence. */
  Context::Value
  ValueOf(const ParameterDescription & p) const
  {
    Context::Value value;
    TCLAP::Arg *   arg = m_ByName.at(p.GetName());
    value.Given = arg->isSet();
    if (auto * s = dynamic_cast<TCLAP::SwitchArg *>(arg))
    {
      value.Values = { s->getValue() ? "true" : "false" };
    }
    else if (auto * m = dynamic_cast<TCLAP::MultiArg<std::string> *>(arg))
    {
      value.Values = m->getValue();
      if (!value.Given && p.HasDefault() && !p.GetDefault().empty())
      {
        value.Values = { p.GetDefault() };
      }
    }
    else if (auto * v = dynamic_cast<TCLAP::ValueArg<std::string> *>(arg))
    {
      value.Values = { v->getValue() };
    }
    return value;
  }

  bool
  IsXML()
  {
    return m_XML.getValue();
  }
  bool
  IsEcho()
  {
    return m_Echo.getValue();
  }
  bool
  IsQuiet()
  {
    return m_Quiet.getValue();
  }
  std::string
  GetReturnParameterFile()
  {
    return m_ReturnParameterFile.getValue();
  }

private:
  static std::string
  Message(const ModuleDescription & description)
  {
    std::string message = description.GetTitle();
    if (!description.GetDescription().empty())
    {
      message += ": " + description.GetDescription();
    }
    return message;
  }

  /** Flagged parameters backwards (see above), then the positional ones by index. */
  void
  AddParameters(const ModuleDescription & description)
  {
    const auto &                              parameters = description.GetParameters();
    std::vector<const ParameterDescription *> positional;
    for (auto it = parameters.rbegin(); it != parameters.rend(); ++it)
    {
      const ParameterDescription & p = *it;
      if (p.IsReturnParameter())
      {
        continue;
      }
      if (p.HasIndex())
      {
        positional.push_back(&p);
        continue;
      }
      const std::string longName = p.GetLongFlag().empty() ? p.GetName() : p.GetLongFlag();
      if (p.GetKind() == ParameterKind::Boolean)
      {
        m_Owned.push_back(std::make_unique<TCLAP::SwitchArg>(p.GetFlag(), longName, HelpText(p), false));
      }
      else if (p.IsMultiple())
      {
        m_Owned.push_back(
          std::make_unique<TCLAP::MultiArg<std::string>>(p.GetFlag(), longName, HelpText(p), false, TypeText(p)));
      }
      else
      {
        m_Owned.push_back(std::make_unique<TCLAP::ValueArg<std::string>>(
          p.GetFlag(), longName, HelpText(p), false, p.GetDefault(), TypeText(p)));
      }
      this->Add(p);
    }
    std::sort(positional.begin(), positional.end(), [](const ParameterDescription * a, const ParameterDescription * b) {
      return a->GetIndex() < b->GetIndex();
    });
    for (const ParameterDescription * p : positional)
    {
      m_Owned.push_back(
        std::make_unique<TCLAP::UnlabeledValueArg<std::string>>(p->GetName(), HelpText(*p), true, "", p->GetName()));
      this->Add(*p);
    }
  }

  void
  Add(const ParameterDescription & p)
  {
    m_ByName[p.GetName()] = m_Owned.back().get();
    m_Command.add(m_Owned.back().get());
  }

  TCLAP::CmdLine                           m_Command;
  TCLAP::SwitchArg                         m_XML, m_Echo, m_Quiet;
  TCLAP::ValueArg<std::string>             m_ReturnParameterFile, m_ProcessInformationAddress;
  std::vector<std::unique_ptr<TCLAP::Arg>> m_Owned;
  std::map<std::string, TCLAP::Arg *>      m_ByName;
};

/** Every parameter's value into the context, each checked (CheckValue; throws UsageError). */
void
SetCheckedValues(const ModuleDescription & description, const CommandLine & commandLine, Context & ctx)
{
  for (const ParameterDescription & p : description.GetParameters())
  {
    if (p.IsReturnParameter())
    {
      continue;
    }
    const Context::Value value = commandLine.ValueOf(p);
    for (const std::string & text : value.Values)
    {
      if (!text.empty() || value.Given)
      {
        CheckValue(p, text);
      }
    }
    ctx.SetValue(p.GetName(), value);
  }
}

std::string
Lower(std::string s)
{
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

/** A file path must end in one of its parameter's declared extensions (case aside; ".nii.gz" and ".mrk.json" are
 * compared whole, so Slicer's temporary names, which take the first extension, pass). */
void
CheckFileExtension(const ParameterDescription & p, const std::string & path)
{
  const std::vector<std::string> extensions = Split(p.GetFileExtensions(), ',');
  if (extensions.empty())
  {
    return;
  }
  const std::string lower = Lower(path);
  for (const std::string & e : extensions)
  {
    const std::string extension = Lower(e);
    if (lower.size() >= extension.size() &&
        lower.compare(lower.size() - extension.size(), extension.size(), extension) == 0)
    {
      return;
    }
  }
  cfThrowMacro(path << ": " << p.GetDisplayName() << " must end in one of " << Join(extensions, ","));
}

void
CheckInputPath(const ParameterDescription & p, const std::string & path)
{
  std::error_code ec;
  if (!fs::exists(path, ec))
  {
    cfThrowMacro(path << ": no such " << (p.GetKind() == ParameterKind::Directory ? "folder" : "file"));
  }
  if (p.GetKind() == ParameterKind::Directory && !fs::is_directory(path, ec))
  {
    cfThrowMacro(path << ": not a folder");
  }
  // An image may be a DICOM series folder; every other input is one file.
  const bool folder = fs::is_directory(path, ec);
  if (p.GetKind() != ParameterKind::Directory && p.GetKind() != ParameterKind::Image && folder)
  {
    cfThrowMacro(path << ": is a folder, not a file");
  }
  if (!folder)
  {
    CheckFileExtension(p, path);
  }
}

void
CheckOutputPath(const ParameterDescription & p, const std::string & path)
{
  std::error_code ec;
  CheckWritableFolder(path);
  if (p.GetKind() != ParameterKind::Directory && fs::is_directory(path, ec))
  {
    cfThrowMacro(path << ": is a folder, not a file");
  }
  // The same rule as TemporaryOutputPath::Commit(), checked now rather than after the work.
  if (p.GetKind() == ParameterKind::Directory && fs::is_directory(path, ec) && !fs::is_empty(path, ec))
  {
    cfThrowMacro(path << ": folder exists and is not empty; will not overwrite it");
  }
  if (p.GetKind() == ParameterKind::Directory && fs::exists(path, ec) && !fs::is_directory(path, ec))
  {
    cfThrowMacro(path << ": is a file, not a folder");
  }
  CheckFileExtension(p, path);
}

/** Inputs exist, output folders exist and are writable, no path is given for two outputs, and file paths end in a
 * declared extension: checked before any work, so that a mistake costs nothing and writes nothing. */
void
CheckPaths(const ModuleDescription & description, const Context & ctx)
{
  std::map<std::string, std::string> outputs; // path -> parameter
  for (const ParameterDescription & p : description.GetParameters())
  {
    if (!p.IsPath() || !ctx.IsSet(p.GetName()))
    {
      continue;
    }
    for (const std::string & path : ctx.GetStrings(p.GetName()))
    {
      if (!p.IsOutput())
      {
        CheckInputPath(p, path);
        continue;
      }
      CheckOutputPath(p, path);
      std::error_code   ec;
      const std::string key = fs::weakly_canonical(fs::absolute(path), ec).string();
      if (outputs.count(key))
      {
        cfThrowMacro(path << ": given for both " << description.FindParameter(outputs[key])->GetDisplayName() << " and "
                          << p.GetDisplayName());
      }
      outputs[key] = p.GetName();
    }
  }
}

/** --echo: the parsed values. */
void
EchoValues(const ModuleDescription & description, const Context & ctx, const std::string & returnFile,
           std::ostream & out)
{
  out << description.GetExecutable() << " arguments:" << std::endl;
  for (const ParameterDescription & p : description.GetParameters())
  {
    if (!p.IsReturnParameter())
    {
      out << "  " << p.GetName() << " = " << Join(ctx.GetStrings(p.GetName()), " ; ") << std::endl;
    }
  }
  if (!returnFile.empty())
  {
    out << "  returnparameterfile = " << returnFile << std::endl;
  }
}

/** Runs the body; a throw or a non-zero return is a failure, described in `failure`. Returns the exit code. */
int
RunBody(const ModuleBody & body, Context & ctx, std::string & failure)
{
  try
  {
    const int code = body(ctx);
    if (code != 0)
    {
      failure = "failed (exit code " + std::to_string(code) + ")";
    }
    return code;
  }
  catch (const itk::ExceptionObject & e)
  {
    failure = e.GetDescription();
  }
  catch (const std::exception & e)
  {
    failure = e.what();
  }
  catch (...)
  {
    failure = "unknown error";
  }
  return 1;
}

/** Every output given on the command line must have been asked for by the body. */
void
CheckEveryOutputWasWritten(const ModuleDescription & description, const Context & ctx)
{
  for (const ParameterDescription & p : description.GetParameters())
  {
    if (p.IsOutput() && p.IsPath() && ctx.IsSet(p.GetName()) && !ctx.GetRequestedOutputs().count(p.GetName()))
    {
      cfThrowMacro(p.GetDisplayName() << ": output " << ctx.GetString(p.GetName())
                                      << " was not written (the module never asked for its path)");
    }
  }
}

/** --returnparameterfile: the return values are written to a temporary beside the file first and moved onto it
 * after the outputs, so that a failed run leaves no return parameters. Does nothing without a file. */
class ReturnParameterFile
{
public:
  explicit ReturnParameterFile(std::string path)
    : m_Path(std::move(path))
  {}

  void
  WriteTemporary(const ModuleDescription & description, const Context & ctx)
  {
    if (m_Path.empty())
    {
      return;
    }
    const fs::path folder = fs::path(m_Path).has_parent_path() ? fs::path(m_Path).parent_path() : ".";
    m_Temporary = (folder / (".returnparameterfile.tmp-" + std::to_string(::getpid()))).string();
    RegisterTemporary(m_Temporary);
    std::ofstream file(m_Temporary);
    for (const ParameterDescription & p : description.GetParameters())
    {
      const auto found = ctx.GetReturnValues().find(p.GetName());
      if (p.IsReturnParameter() && found != ctx.GetReturnValues().end())
      {
        file << p.GetName() << " = " << found->second << "\n";
      }
    }
    file.close();
    if (!file)
    {
      std::error_code ec;
      fs::remove(m_Temporary, ec);
      cfThrowMacro(m_Path << ": cannot write the return parameters");
    }
  }

  void
  MoveIntoPlace()
  {
    if (m_Temporary.empty())
    {
      return;
    }
    std::error_code ec;
    fs::rename(m_Temporary, m_Path, ec);
    if (ec)
    {
      cfThrowMacro(m_Path << ": cannot write the return parameters (" << ec.message() << ")");
    }
  }

  void
  Discard()
  {
    if (!m_Temporary.empty())
    {
      std::error_code ec;
      fs::remove(m_Temporary, ec);
    }
  }

private:
  std::string m_Path;
  std::string m_Temporary;
};

/** After a successful body: every output written, then all moved into place with the return parameters. Returns 0,
 * or 1 with `failure` set. */
int
CommitResults(const ModuleDescription & description, Context & ctx, ReturnParameterFile & returnFile,
              std::string & failure)
{
  try
  {
    CheckEveryOutputWasWritten(description, ctx);
    returnFile.WriteTemporary(description, ctx);
    ctx.CommitOutputs();
    returnFile.MoveIntoPlace();
    return 0;
  }
  catch (const itk::ExceptionObject & e)
  {
    failure = e.GetDescription();
    return 1;
  }
}
} // namespace

int
Run(const std::vector<std::string> & arguments, const ModuleDescription & description, const ModuleBody & body,
    std::ostream & out, std::ostream & err)
{
  const FailureReport report(description.GetExecutable(), err);
  try
  {
    description.Validate();
  }
  catch (const itk::ExceptionObject & e)
  {
    return report(std::string("invalid module description: ") + e.GetDescription(), 1);
  }

  // Slicer's probe: answered before anything else so that nothing can reach stderr.
  if (!arguments.empty() && arguments[0] == "--xml")
  {
    out << description.ToXML() << std::flush;
    return 0;
  }

  // ITK's warnings (from any filter the body runs) as one line each on the error stream.
  const ScopedOneLineOutputWindow outputWindow(description.GetExecutable(), err);
  CommandLine                     commandLine(description);
  std::vector<std::string>        args = SplitFlagValues(arguments, description);
  if (const std::optional<int> exitCode = commandLine.Parse(args, out, report))
  {
    return *exitCode;
  }
  if (commandLine.IsXML())
  {
    out << description.ToXML() << std::flush;
    return 0;
  }

  // Values and paths, checked before any work.
  // A person at a terminal gets a readable progress line; Slicer (a pipe) gets its tags.
  Context ctx(description, out, commandLine.IsQuiet(), &out == &std::cout && isatty(STDOUT_FILENO));
  try
  {
    SetCheckedValues(description, commandLine, ctx);
  }
  catch (const UsageError & e)
  {
    return report(e.Message, 2);
  }
  const std::string returnFileName = commandLine.GetReturnParameterFile();
  try
  {
    CheckPaths(description, ctx);
    if (!returnFileName.empty())
    {
      CheckWritableFolder(returnFileName);
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    return report(e.GetDescription(), 1);
  }
  if (commandLine.IsEcho())
  {
    EchoValues(description, ctx, returnFileName, out);
  }

  // The work, then all-or-nothing outputs.
  std::string         failure;
  ReturnParameterFile returnFile(returnFileName);
  int                 code = RunBody(body, ctx, failure);
  if (code == 0)
  {
    code = CommitResults(description, ctx, returnFile, failure);
  }
  ctx.FinishProgress(code == 0);
  if (code != 0)
  {
    ctx.DiscardOutputs();
    returnFile.Discard();
    ClearTemporaries();
    return report(failure, code);
  }
  ClearTemporaries();
  return 0;
}

int
Run(int argc, char * argv[], const ModuleDescription & description, const ModuleBody & body)
{
  std::vector<std::string> arguments(argv + std::min(argc, 1), argv + argc);
  const bool               installed = InstallTemporaryCleanupHandlers();
  const int                code = Run(arguments, description, body, std::cout, std::cerr);
  if (installed)
  {
    RestoreSignalHandlers();
  }
  return code;
}
} // namespace cli
} // namespace cf
