#include "cfCLIContext.h"

#include "cfCLIProgressPrinter.h"
#include "cfCLITemporaryRegistry.h"
#include "cfCLIUtilities.h"
#include "cfMacro.h"
#include "cfTemporaryOutputPath.h"

#include "itkCommand.h"
#include "itkProcessObject.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <unistd.h>

namespace fs = std::filesystem;

namespace cf
{
namespace cli
{
// ---------------------------------------------------------------------------------------------------------
namespace
{
/** Forwards an ITK object's Start/Progress/EndEvent to the printer. Holds the printer by shared_ptr so that
 * a filter outliving the Context never reaches a dangling pointer. */
class ProgressCommand : public itk::Command
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(ProgressCommand);
  using Self = ProgressCommand;
  using Superclass = itk::Command;
  using Pointer = itk::SmartPointer<Self>;
  itkNewMacro(Self);
  itkTypeMacro(ProgressCommand, Command);

  std::shared_ptr<ProgressPrinter> Printer;
  std::string                      Name;
  std::string                      Comment;

  void
  Execute(itk::Object * caller, const itk::EventObject & event) override
  {
    Execute(static_cast<const itk::Object *>(caller), event);
  }
  void
  Execute(const itk::Object * caller, const itk::EventObject & event) override
  {
    if (itk::StartEvent().CheckEvent(&event))
    {
      Printer->Start(Name, Comment);
    }
    else if (itk::EndEvent().CheckEvent(&event))
    {
      Printer->End(Name);
    }
    else if (itk::ProgressEvent().CheckEvent(&event))
    {
      if (const auto * process = dynamic_cast<const itk::ProcessObject *>(caller))
      {
        Printer->Progress(process->GetProgress());
      }
    }
  }

protected:
  ProgressCommand() = default;
  ~ProgressCommand() override = default;
};
} // namespace

// ---------------------------------------------------------------------------------------------------------
Context::Context(const ModuleDescription & description, std::ostream & out, bool quiet, bool terminal)
  : m_Description(description)
  , m_Quiet(quiet)
  , m_Progress(std::make_shared<ProgressPrinter>(
      out, quiet ? ProgressStyle::Quiet : (terminal ? ProgressStyle::Terminal : ProgressStyle::SlicerTags),
      description.GetExecutable()))
{}

Context::~Context() = default;

const ParameterDescription &
Context::Lookup(const std::string & name) const
{
  const ParameterDescription * p = m_Description.FindParameter(name);
  if (!p)
  {
    cfThrowMacro("parameter '" << name << "' is not declared by " << m_Description.GetExecutable());
  }
  return *p;
}

const Context::Value &
Context::LookupValue(const std::string & name) const
{
  Lookup(name);
  static const Value none;
  const auto         found = m_Values.find(name);
  return found == m_Values.end() ? none : found->second;
}

void
Context::SetValue(const std::string & name, Value value)
{
  Lookup(name);
  m_Values[name] = std::move(value);
}

bool
Context::IsSet(const std::string & name) const
{
  const Value & v = LookupValue(name);
  return !v.Values.empty() && !(v.Values.size() == 1 && v.Values[0].empty());
}

bool
Context::IsAnySet(std::initializer_list<const char *> names) const
{
  return std::any_of(names.begin(), names.end(), [this](const char * name) { return this->IsSet(name); });
}

void
Context::RequireSet(const std::string & name, const std::string & message) const
{
  if (!this->IsSet(name))
  {
    cfThrowMacro(message);
  }
}

bool
Context::WasGiven(const std::string & name) const
{
  return LookupValue(name).Given;
}

std::string
Context::GetString(const std::string & name) const
{
  const Value & v = LookupValue(name);
  return v.Values.empty() ? std::string() : v.Values.front();
}

long long
Context::GetInteger(const std::string & name) const
{
  const ParameterDescription & p = Lookup(name);
  const std::string            text = GetString(name);
  long long                    value = 0;
  if (!ParseInteger(text, value))
  {
    cfThrowMacro(p.GetDisplayName() << ": '" << text << "' is not an integer");
  }
  return value;
}

double
Context::GetDouble(const std::string & name) const
{
  const ParameterDescription & p = Lookup(name);
  const std::string            text = GetString(name);
  double                       value = 0;
  if (!ParseDouble(text, value))
  {
    cfThrowMacro(p.GetDisplayName() << ": '" << text << "' is not a number");
  }
  return value;
}

bool
Context::GetBoolean(const std::string & name) const
{
  const ParameterDescription & p = Lookup(name);
  const std::string            text = GetString(name);
  if (text == "true")
  {
    return true;
  }
  if (text == "false" || text.empty())
  {
    return false;
  }
  cfThrowMacro(p.GetDisplayName() << ": '" << text << "' is not true or false");
}

std::vector<long long>
Context::GetIntegerVector(const std::string & name) const
{
  const ParameterDescription & p = Lookup(name);
  std::vector<long long>       values;
  for (const std::string & piece : Split(GetString(name), ','))
  {
    long long v = 0;
    if (!ParseInteger(piece, v))
    {
      cfThrowMacro(p.GetDisplayName() << ": '" << piece << "' is not an integer");
    }
    values.push_back(v);
  }
  return values;
}

std::vector<double>
Context::GetDoubleVector(const std::string & name) const
{
  const ParameterDescription & p = Lookup(name);
  std::vector<double>          values;
  for (const std::string & piece : Split(GetString(name), ','))
  {
    double v = 0;
    if (!ParseDouble(piece, v))
    {
      cfThrowMacro(p.GetDisplayName() << ": '" << piece << "' is not a number");
    }
    values.push_back(v);
  }
  return values;
}

std::vector<std::string>
Context::GetStringVector(const std::string & name) const
{
  Lookup(name);
  return Split(GetString(name), ',');
}

std::vector<std::array<double, 3>>
Context::GetPoints(const std::string & name) const
{
  const ParameterDescription &       p = Lookup(name);
  std::vector<std::array<double, 3>> points;
  for (const std::string & text : LookupValue(name).Values)
  {
    if (text.empty())
    {
      continue;
    }
    const std::vector<std::string> pieces = Split(text, ',');
    std::array<double, 3>          point{};
    if (pieces.size() != 3)
    {
      cfThrowMacro(p.GetDisplayName() << ": '" << text << "' is not a point x,y,z");
    }
    for (int i = 0; i < 3; ++i)
    {
      if (!ParseDouble(pieces[i], point[i]))
      {
        cfThrowMacro(p.GetDisplayName() << ": '" << text << "' is not a point x,y,z");
      }
    }
    points.push_back(point);
  }
  return points;
}

std::array<double, 3>
Context::GetPoint(const std::string & name) const
{
  const std::vector<std::array<double, 3>> points = GetPoints(name);
  if (points.empty())
  {
    cfThrowMacro(Lookup(name).GetDisplayName() << ": no point given");
  }
  return points.front();
}

std::vector<std::string>
Context::GetStrings(const std::string & name) const
{
  std::vector<std::string> values;
  for (const std::string & v : LookupValue(name).Values)
  {
    if (!v.empty())
    {
      values.push_back(v);
    }
  }
  return values;
}

std::string
Context::OutputPath(const std::string & name)
{
  const ParameterDescription & p = Lookup(name);
  if (!p.IsOutput() || !p.IsPath())
  {
    cfThrowMacro("parameter '" << name << "' is not a file or directory output");
  }
  const auto requested = m_RequestedOutputs.find(name);
  if (requested != m_RequestedOutputs.end())
  {
    return m_TemporaryOutputs.at(requested->second);
  }
  if (!IsSet(name))
  {
    cfThrowMacro(p.GetDisplayName() << ": no output path given");
  }
  const std::string final = GetString(name);
  auto              temporary = std::make_unique<TemporaryOutputPath>(final);
  const std::string path = temporary->GetPath();
  // Registered before anything is written, so a signal arriving from now on finds it.
  RegisterTemporary(path, fs::path(path).parent_path().string());
  if (p.GetKind() == ParameterKind::Directory)
  {
    std::error_code ec;
    if (!fs::create_directory(path, ec) || ec)
    {
      cfThrowMacro(final << ": cannot create the temporary folder " << path << " (" << ec.message() << ")");
    }
  }
  m_Temporaries.push_back(std::move(temporary));
  m_RequestedOutputs[name] = final;
  m_TemporaryOutputs[final] = path;
  return path;
}

void
Context::CommitOutputs()
{
  // Check all before moving any, so that one missing output does not leave the others half-committed.
  for (const auto & t : m_Temporaries)
  {
    std::error_code ec;
    if (!fs::exists(t->GetPath(), ec))
    {
      cfThrowMacro(t->GetFinalPath() << ": the module did not write this output");
    }
  }
  for (const auto & t : m_Temporaries)
  {
    t->Commit();
  }
  m_Temporaries.clear();
}

void
Context::DiscardOutputs()
{
  m_Temporaries.clear(); // each TemporaryOutputPath removes its folder
}

void
Context::Observe(itk::Object * object, const std::string & stageName, const std::string & comment)
{
  if (!object)
  {
    cfThrowMacro("Observe(\"" << stageName << "\"): null object");
  }
  auto command = ProgressCommand::New();
  command->Printer = m_Progress;
  command->Name = stageName;
  command->Comment = comment;
  object->AddObserver(itk::StartEvent(), command);
  object->AddObserver(itk::ProgressEvent(), command);
  object->AddObserver(itk::EndEvent(), command);
}

void
Context::StartStage(const std::string & stageName, const std::string & comment)
{
  m_Progress->Start(stageName, comment);
}

void
Context::Progress(double fraction)
{
  m_Progress->Progress(fraction);
}

void
Context::EndStage()
{
  m_Progress->End();
}

void
Context::PlanStages(const std::vector<StageWeight> & stages)
{
  m_Progress->Plan(stages);
}

double
Context::GetRunProgress() const
{
  return m_Progress->GetRunFraction();
}

void
Context::FinishProgress(bool completed)
{
  m_Progress->Finish(completed);
}

void
Context::SetReturnText(const std::string & name, const std::string & text)
{
  const ParameterDescription & p = Lookup(name);
  if (!p.IsReturnParameter())
  {
    cfThrowMacro("parameter '" << name << "' is not a return parameter (an output without flag or index)");
  }
  m_ReturnValues[name] = text;
}

void
Context::SetReturnInteger(const std::string & name, long long value)
{
  SetReturnText(name, std::to_string(value));
}

void
Context::SetReturnDouble(const std::string & name, double value)
{
  SetReturnText(name, FormatNumber(value));
}

void
Context::SetReturn(const std::string & name, bool value)
{
  SetReturnText(name, value ? "true" : "false");
}

void
Context::SetReturn(const std::string & name, const std::string & value)
{
  // One `name = value` line per parameter: a newline would start a bogus one.
  SetReturnText(name, OneLine(value));
}

void
Context::SetReturn(const std::string & name, const std::vector<double> & values)
{
  std::vector<std::string> pieces;
  for (const double v : values)
  {
    pieces.push_back(FormatNumber(v));
  }
  SetReturnText(name, Join(pieces, ","));
}
} // namespace cli
} // namespace cf
