#include "cfCLIRun.h"

#include "cfCLITemporaryRegistry.h"
#include "cfCLIUtilities.h"
#include "cfMacro.h"

#include "itkMacro.h"

#include <tclap/CmdLine.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>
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
  const std::string        who = p.GetDisplayName();
  std::vector<std::string> pieces;
  switch (p.GetKind())
  {
    case ParameterKind::IntegerVector:
    case ParameterKind::FloatVector:
    case ParameterKind::DoubleVector:
    case ParameterKind::Point:
    case ParameterKind::Region:
      pieces = Split(text, ',');
      break;
    case ParameterKind::Integer:
    case ParameterKind::Float:
    case ParameterKind::Double:
    case ParameterKind::IntegerEnumeration:
    case ParameterKind::FloatEnumeration:
    case ParameterKind::DoubleEnumeration:
      pieces = { text };
      break;
    default:
      break;
  }
  const bool integral = p.GetKind() == ParameterKind::Integer || p.GetKind() == ParameterKind::IntegerVector ||
                        p.GetKind() == ParameterKind::IntegerEnumeration;
  std::vector<double> numbers;
  for (const std::string & piece : pieces)
  {
    long long i = 0;
    double    d = 0;
    if (integral ? !ParseInteger(piece, i) : !ParseDouble(piece, d))
    {
      throw UsageError{ who + ": '" + text + "' is not " + (integral ? "an integer" : "a number") +
                        (pieces.size() > 1 ? " list" : "") };
    }
    numbers.push_back(integral ? static_cast<double>(i) : d);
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
} // namespace

int
Run(const std::vector<std::string> & arguments, const ModuleDescription & description, const ModuleBody & body,
    std::ostream & out, std::ostream & err)
{
  const std::string exe = description.GetExecutable();
  auto              report = [&](const std::string & message, int code) {
    err << exe << ": " << OneLine(message) << std::endl;
    return code;
  };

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

  // --- Command line -----------------------------------------------------------------------------------------
  std::set<std::string> valueLongFlags{ "returnparameterfile", "processinformationaddress" };
  for (const ParameterDescription & p : description.GetParameters())
  {
    if (p.GetKind() != ParameterKind::Boolean && p.HasFlag())
    {
      valueLongFlags.insert(p.GetLongFlag().empty() ? p.GetName() : p.GetLongFlag());
    }
  }
  std::vector<std::string> args{ exe };
  for (const std::string & a : arguments)
  {
    // TCLAP reads either "--flag value" or "--flag=value" (one delimiter for all); accept both.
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

  std::string message = description.GetTitle();
  if (!description.GetDescription().empty())
  {
    message += ": " + description.GetDescription();
  }
  TCLAP::CmdLine cmd(message, ' ', description.GetVersion().empty() ? "unknown" : description.GetVersion(), true);
  cmd.setExceptionHandling(false);

  std::vector<std::unique_ptr<TCLAP::Arg>>  owned;
  std::map<std::string, TCLAP::Arg *>       byName;
  std::vector<const ParameterDescription *> positional;
  const auto &                              parameters = description.GetParameters();
  // TCLAP lists flagged options in reverse order of adding; add backwards so --help follows the declaration.
  TCLAP::SwitchArg xmlArg("", "xml", "Print the 3D Slicer module description and exit (must come first).", false);
  TCLAP::SwitchArg echoArg("", "echo", "Print the parsed arguments before running.", false);
  TCLAP::SwitchArg quietArg("", "quiet", "Do not print progress.", false);
  TCLAP::ValueArg<std::string> returnFileArg(
    "", "returnparameterfile", "Write the return parameters (name = value lines) to this file.", false, "", "file");
  TCLAP::ValueArg<std::string> processInformationArg(
    "",
    "processinformationaddress",
    "Accepted for 3D Slicer and ignored (used only by modules loaded as shared libraries).",
    false,
    "",
    "address");
  cmd.add(processInformationArg);
  cmd.add(returnFileArg);
  cmd.add(quietArg);
  cmd.add(echoArg);
  cmd.add(xmlArg);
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
      owned.push_back(std::make_unique<TCLAP::SwitchArg>(p.GetFlag(), longName, HelpText(p), false));
    }
    else if (p.IsMultiple())
    {
      owned.push_back(
        std::make_unique<TCLAP::MultiArg<std::string>>(p.GetFlag(), longName, HelpText(p), false, TypeText(p)));
    }
    else
    {
      owned.push_back(std::make_unique<TCLAP::ValueArg<std::string>>(
        p.GetFlag(), longName, HelpText(p), false, p.GetDefault(), TypeText(p)));
    }
    byName[p.GetName()] = owned.back().get();
    cmd.add(owned.back().get());
  }
  std::sort(positional.begin(), positional.end(), [](const ParameterDescription * a, const ParameterDescription * b) {
    return a->GetIndex() < b->GetIndex();
  });
  for (const ParameterDescription * p : positional)
  {
    owned.push_back(
      std::make_unique<TCLAP::UnlabeledValueArg<std::string>>(p->GetName(), HelpText(*p), true, "", p->GetName()));
    byName[p->GetName()] = owned.back().get();
    cmd.add(owned.back().get());
  }

  try
  {
    CoutRedirect redirect(out); // TCLAP prints --help and --version to std::cout
    cmd.parse(args);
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
  if (xmlArg.getValue())
  {
    out << description.ToXML() << std::flush;
    return 0;
  }

  // --- Values, checked before any work ------------------------------------------------------------------------
  Context ctx(description, out, quietArg.getValue());
  try
  {
    for (const ParameterDescription & p : parameters)
    {
      if (p.IsReturnParameter())
      {
        continue;
      }
      Context::Value value;
      TCLAP::Arg *   arg = byName.at(p.GetName());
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
  catch (const UsageError & e)
  {
    return report(e.Message, 2);
  }

  const std::string returnFile = returnFileArg.getValue();
  try
  {
    std::map<std::string, std::string> outputs; // path -> parameter
    for (const ParameterDescription & p : parameters)
    {
      if (!p.IsPath() || !ctx.IsSet(p.GetName()))
      {
        continue;
      }
      for (const std::string & path : ctx.GetStrings(p.GetName()))
      {
        std::error_code ec;
        if (!p.IsOutput())
        {
          if (!fs::exists(path, ec))
          {
            cfThrowMacro(path << ": no such " << (p.GetKind() == ParameterKind::Directory ? "folder" : "file"));
          }
          if (p.GetKind() == ParameterKind::Directory && !fs::is_directory(path, ec))
          {
            cfThrowMacro(path << ": not a folder");
          }
          // An image may be a DICOM series folder; every other input is one file.
          if (p.GetKind() != ParameterKind::Directory && p.GetKind() != ParameterKind::Image &&
              fs::is_directory(path, ec))
          {
            cfThrowMacro(path << ": is a folder, not a file");
          }
          continue;
        }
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
        const std::string key = fs::weakly_canonical(fs::absolute(path), ec).string();
        if (outputs.count(key))
        {
          cfThrowMacro(path << ": given for both " << description.FindParameter(outputs[key])->GetDisplayName()
                            << " and " << p.GetDisplayName());
        }
        outputs[key] = p.GetName();
      }
    }
    if (!returnFile.empty())
    {
      CheckWritableFolder(returnFile);
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    return report(e.GetDescription(), 1);
  }

  if (echoArg.getValue())
  {
    out << exe << " arguments:" << std::endl;
    for (const ParameterDescription & p : parameters)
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

  // --- The work, then all-or-nothing outputs ------------------------------------------------------------------
  std::string failure;
  std::string returnTemporary;
  int         code = 0;
  try
  {
    code = body(ctx);
    if (code != 0)
    {
      failure = "failed (exit code " + std::to_string(code) + ")";
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    failure = e.GetDescription();
    code = 1;
  }
  catch (const std::exception & e)
  {
    failure = e.what();
    code = 1;
  }
  catch (...)
  {
    failure = "unknown error";
    code = 1;
  }

  if (code == 0)
  {
    try
    {
      for (const ParameterDescription & p : parameters)
      {
        if (p.IsOutput() && p.IsPath() && ctx.IsSet(p.GetName()) && !ctx.GetRequestedOutputs().count(p.GetName()))
        {
          cfThrowMacro(p.GetDisplayName() << ": output " << ctx.GetString(p.GetName())
                                          << " was not written (the module never asked for its path)");
        }
      }
      if (!returnFile.empty())
      {
        const fs::path folder = fs::path(returnFile).has_parent_path() ? fs::path(returnFile).parent_path() : ".";
        returnTemporary = (folder / (".returnparameterfile.tmp-" + std::to_string(::getpid()))).string();
        RegisterTemporary(returnTemporary);
        std::ofstream file(returnTemporary);
        for (const ParameterDescription & p : parameters)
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
          fs::remove(returnTemporary, ec);
          cfThrowMacro(returnFile << ": cannot write the return parameters");
        }
      }
      ctx.CommitOutputs();
      if (!returnTemporary.empty())
      {
        std::error_code ec;
        fs::rename(returnTemporary, returnFile, ec);
        if (ec)
        {
          cfThrowMacro(returnFile << ": cannot write the return parameters (" << ec.message() << ")");
        }
      }
    }
    catch (const itk::ExceptionObject & e)
    {
      failure = e.GetDescription();
      code = 1;
    }
  }

  if (code != 0)
  {
    ctx.DiscardOutputs();
    if (!returnTemporary.empty())
    {
      std::error_code ec;
      fs::remove(returnTemporary, ec);
    }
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
