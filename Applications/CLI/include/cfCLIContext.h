#ifndef cfCLIContext_h
#define cfCLIContext_h

#include "cfCLIModuleDescription.h"

#include <array>
#include <map>
#include <memory>
#include <ostream>
#include <initializer_list>
#include <string>
#include <type_traits>
#include <vector>

namespace itk
{
class Object;
}

namespace cf
{
class TemporaryOutputPath;

namespace cli
{
class ProgressPrinter;

/** A stage of a run and its share of the run's time, for Context::PlanStages(). */
struct StageWeight
{
  std::string Name;
  double      Weight{ 1.0 };
};

/** \class Context
 * \brief What a CLI's body sees: the parsed, checked parameter values, temporary output paths, progress
 * reporting and return parameters.
 *
 * Made by Run() after parsing; every Get* throws itk::ExceptionObject naming the option when the value
 * cannot be converted or the name was not declared (a programming error caught by the CLI's first test).
 *
 * Outputs: OutputPath(name) gives the path to write: the final file name inside a hidden folder beside it
 * (cf::TemporaryOutputPath of CranioFaceIO: `dir/.skull.vtk.tmp-<pid>-<n>/skull.vtk`), so writers that
 * add companion files (.nhdr + .raw.gz) name them right; for a directory output that path is an empty
 * folder, created. Run() moves every output into place after the body returned 0, and removes them all
 * otherwise, so a failed run leaves no partial output.
 *
 * Progress: one bar for the whole run. PlanStages() names the run's stages and their relative weights; each
 * stage's own [0, 1] is mapped into its share, a stage opened inside another shares its parent's, and the
 * run's fraction never goes back. Observe(filter, "Bone surface") reports a filter's StartEvent,
 * ProgressEvent and EndEvent; StartStage/Progress/EndStage do the same for work that is not an ITK process
 * object. Under a pipe (Slicer) that is Slicer's tags on stdout (`<filter-progress>` is the run's fraction);
 * on a terminal one line rewritten in place (stage, percent, elapsed time, ETA); with --quiet nothing, and
 * IsQuiet() says so to the body.
 * \ingroup CranioFaceCLI
 */
class Context
{
public:
  /** `terminal`: progress as one line rewritten in place instead of Slicer's tags (Run() sets it when stdout is
   * a terminal). */
  Context(const ModuleDescription & description, std::ostream & out, bool quiet, bool terminal = false);
  ~Context();
  Context(const Context &) = delete;
  Context &
  operator=(const Context &) = delete;

  const ModuleDescription &
  GetModuleDescription() const
  {
    return m_Description;
  }

  /** True with --quiet: no progress tags, and a body that prints progress lines of its own leaves them out too. */
  bool
  IsQuiet() const
  {
    return m_Quiet;
  }

  /** True when the value is not empty: given on the command line or declared with a default. */
  bool
  IsSet(const std::string & name) const;
  /** True when any of them IsSet (e.g. whether any output was asked for). */
  bool
  IsAnySet(std::initializer_list<const char *> names) const;
  /** Throws `message` (one line, e.g. "--a needs --b (why)") when the value is not set. */
  void
  RequireSet(const std::string & name, const std::string & message) const;
  /** True when the option appeared on the command line. */
  bool
  WasGiven(const std::string & name) const;

  /** The value as typed (or the default); for paths, enumerations, strings. Empty when unset. */
  std::string
  GetString(const std::string & name) const;
  long long
  GetInteger(const std::string & name) const;
  double
  GetDouble(const std::string & name) const;
  bool
  GetBoolean(const std::string & name) const;
  std::vector<long long>
  GetIntegerVector(const std::string & name) const;
  std::vector<double>
  GetDoubleVector(const std::string & name) const;
  std::vector<std::string>
  GetStringVector(const std::string & name) const;
  /** A point parameter (x,y,z in its CoordinateSystem, LPS by default). */
  std::array<double, 3>
  GetPoint(const std::string & name) const;
  /** Every occurrence of a Multiple() point parameter (or the one value of a single point). */
  std::vector<std::array<double, 3>>
  GetPoints(const std::string & name) const;
  /** Every occurrence of a Multiple() parameter, as typed. */
  std::vector<std::string>
  GetStrings(const std::string & name) const;

  /** The temporary path to write output `name` to (created folder for directory outputs). Throws when the
   * output was not given on the command line (check IsSet first for optional outputs). */
  std::string
  OutputPath(const std::string & name);

  /** Report the progress of an ITK process object (or any itk::Object invoking Start/Progress/EndEvent)
   * as Slicer progress tags. The observer keeps no pointer to this Context beyond its life. */
  void
  Observe(itk::Object * object, const std::string & stageName, const std::string & comment = "");

  /** The stages of this run in the order they run, each with its relative weight (its rough share of the run's
   * time), matched by name with the stages Observe() and StartStage() open, nested ones included. A planned stage
   * that does not run is skipped over; a stage not in the plan moves the bar only inside a planned parent. */
  void
  PlanStages(const std::vector<StageWeight> & stages);

  /** Progress of work that is not an ITK process object. */
  void
  StartStage(const std::string & stageName, const std::string & comment = "");
  void
  Progress(double fraction);
  void
  EndStage();
  /** The run's progress so far, in [0, 1]. */
  double
  GetRunProgress() const;

  /** Used by Run(): closes the open stages; on success the bar reaches 1; on a terminal, ends the line. */
  void
  FinishProgress(bool completed);

  /** Return parameter values, written as `name = value` lines to --returnparameterfile. Integers of any
   * width (e.g. TriangleMesh::IndexType), floating-point values, booleans, strings, double vectors. */
  template <typename T, std::enable_if_t<std::is_integral<T>::value && !std::is_same<T, bool>::value, int> = 0>
  void
  SetReturn(const std::string & name, T value)
  {
    SetReturnInteger(name, static_cast<long long>(value));
  }
  template <typename T, std::enable_if_t<std::is_floating_point<T>::value, int> = 0>
  void
  SetReturn(const std::string & name, T value)
  {
    SetReturnDouble(name, static_cast<double>(value));
  }
  void
  SetReturn(const std::string & name, bool value);
  void
  SetReturn(const std::string & name, const std::string & value);
  void
  SetReturn(const std::string & name, const char * value)
  {
    SetReturn(name, std::string(value));
  }
  void
  SetReturn(const std::string & name, const std::vector<double> & values);
  void
  SetReturnInteger(const std::string & name, long long value);
  void
  SetReturnDouble(const std::string & name, double value);

  // Used by Run().
  struct Value
  {
    std::vector<std::string> Values; ///< one per occurrence; empty when unset
    bool                     Given{ false };
  };
  void
  SetValue(const std::string & name, Value value);
  const std::map<std::string, std::string> &
  GetReturnValues() const
  {
    return m_ReturnValues;
  }
  /** Moves every output written into place; throws naming the first one that was not written. */
  void
  CommitOutputs();
  /** Removes every temporary output. */
  void
  DiscardOutputs();
  /** Final path -> temporary path of every OutputPath() handed out. */
  const std::map<std::string, std::string> &
  GetTemporaryOutputs() const
  {
    return m_TemporaryOutputs;
  }
  /** Parameter name -> final path of every OutputPath() handed out. */
  const std::map<std::string, std::string> &
  GetRequestedOutputs() const
  {
    return m_RequestedOutputs;
  }

private:
  const ParameterDescription &
  Lookup(const std::string & name) const;
  const Value &
  LookupValue(const std::string & name) const;
  void
  SetReturnText(const std::string & name, const std::string & text);

  const ModuleDescription &                         m_Description;
  bool                                              m_Quiet;
  std::map<std::string, Value>                      m_Values;
  std::map<std::string, std::string>                m_ReturnValues;
  std::map<std::string, std::string>                m_TemporaryOutputs;
  std::map<std::string, std::string>                m_RequestedOutputs;
  std::vector<std::unique_ptr<TemporaryOutputPath>> m_Temporaries;
  std::shared_ptr<ProgressPrinter>                  m_Progress;
};
} // namespace cli
} // namespace cf

#endif
