#ifndef cfCLIProgressPrinter_h
#define cfCLIProgressPrinter_h

#include "cfCLIContext.h"

#include <chrono>
#include <memory>
#include <mutex>
#include <ostream>
#include <streambuf>
#include <string>
#include <vector>

namespace cf
{
namespace cli
{
/** How progress reaches the user: nothing (--quiet), Slicer's tags (stdout is a pipe, as under Slicer), or one
 * line rewritten in place (stdout is a terminal). */
enum class ProgressStyle
{
  Quiet,
  SlicerTags,
  Terminal
};

/** \class ProgressPrinter
 * \brief One progress bar for the whole run, whatever the number of stages.
 *
 * Each stage gets a slice of the run's [0, 1]: a stage named in the plan (Plan(), relative weights in the
 * order the stages run) gets its share; a stage opened inside another gets what remains of its parent; an
 * unplanned top-level stage gets nothing when there is a plan (the bar waits) and the rest of the run when
 * there is none. A stage's own [0, 1] is mapped into its slice and the run's fraction never goes back.
 *
 * SlicerTags: `<filter-start>` / `<filter-end>` per stage, `<filter-progress>` with the run's fraction, one
 * per line, flushed, at most one per 1 % of the run. Terminal: one line `<title>: <stage>  42%  elapsed
 * 0:12  ETA 0:30`, rewritten in place with '\r' and ended by a newline in Finish(); when `out` is std::cout,
 * whatever else the program prints on std::cout or std::cerr first clears that line, which is drawn again
 * after the text's newline, so the line stays last.
 * Thread safe: ITK may report progress from a worker thread.
 * Private to CranioFaceCLI. \ingroup CranioFaceCLI */
class ProgressPrinter
{
public:
  ProgressPrinter(std::ostream & out, ProgressStyle style, std::string title = "");
  ~ProgressPrinter();
  ProgressPrinter(const ProgressPrinter &) = delete;
  ProgressPrinter &
  operator=(const ProgressPrinter &) = delete;

  void
  Plan(const std::vector<StageWeight> & stages);
  void
  Start(const std::string & name, const std::string & comment);
  /** Fraction of the innermost open stage. */
  void
  Progress(double fraction);
  void
  End();
  /** Ends the stage called `name` if it is open (used by EndEvent, which names its stage). */
  void
  End(const std::string & name);
  /** Closes the open stages; a completed run reaches 1. Terminal: the final newline. Later calls do nothing. */
  void
  Finish(bool completed);

  /** The run's fraction so far, in [0, 1], never decreasing. */
  double
  GetRunFraction() const;
  /** Number of <filter-progress> lines (or terminal redraws) written so far (for tests). */
  std::size_t
  GetNumberOfProgressLines() const;

  /** Text the program writes on std::cout or std::cerr while the terminal line is shown (Terminal style). */
  void
  WriteAround(std::streambuf * target, const char * text, std::streamsize n);

private:
  struct Stage
  {
    std::string                           Name;
    std::chrono::steady_clock::time_point Start;
    double                                Low{ 0 };
    double                                High{ 0 };
  };
  struct PlannedStage
  {
    std::string Name;
    double      Low{ 0 };
    double      High{ 0 };
  };
  void
  EndTop();
  void
  Advance(double runFraction);
  void
  DrawLine(bool force);
  void
  ClearLine();
  std::string
  LineText() const;

  std::ostream &                        m_Out;
  ProgressStyle                         m_Style;
  std::string                           m_Title;
  mutable std::mutex                    m_Mutex;
  std::vector<PlannedStage>             m_Plan;
  std::vector<Stage>                    m_Stages;
  std::chrono::steady_clock::time_point m_RunStart;
  double                                m_Done{ 0 };
  double                                m_LastPrinted{ -1 };
  std::size_t                           m_ProgressLines{ 0 };
  bool                                  m_Finished{ false };
  // Terminal style.
  std::string                                  m_LastStageName;
  std::size_t                                  m_ShownLength{ 0 };
  bool                                         m_TextLinePending{ false };
  int                                          m_ShownPercent{ -1 };
  std::chrono::steady_clock::time_point        m_LastDraw;
  std::vector<std::unique_ptr<std::streambuf>> m_Filters;
  std::streambuf *                             m_OldCout{ nullptr };
  std::streambuf *                             m_OldCerr{ nullptr };
};
} // namespace cli
} // namespace cf

#endif
