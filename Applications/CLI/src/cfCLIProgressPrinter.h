#ifndef cfCLIProgressPrinter_h
#define cfCLIProgressPrinter_h

#include <chrono>
#include <mutex>
#include <ostream>
#include <string>
#include <vector>

namespace cf
{
namespace cli
{
/** \class ProgressPrinter
 * \brief Writes Slicer's progress tags, one per line and flushed, so that Slicer's progress bar moves and
 * a person at a terminal can read them too:
 *   <filter-start><filter-name>N</filter-name><filter-comment>C</filter-comment></filter-start>
 *   <filter-progress>0.42</filter-progress>
 *   <filter-end><filter-name>N</filter-name><filter-time>1.25</filter-time></filter-end>
 * Progress lines are throttled to changes of at least 0.01, so at most ~101 per stage whatever the filter
 * reports. Stages may nest (a manual stage around ITK filters). Thread safe: ITK may report progress from
 * a worker thread.
 * Private to CranioFaceCLI. \ingroup CranioFaceCLI */
class ProgressPrinter
{
public:
  ProgressPrinter(std::ostream & out, bool quiet)
    : m_Out(out)
    , m_Quiet(quiet)
  {}

  void
  Start(const std::string & name, const std::string & comment);
  void
  Progress(double fraction);
  void
  End();
  /** Ends the stage called `name` if it is open (used by EndEvent, which names its stage). */
  void
  End(const std::string & name);
  /** Number of <filter-progress> lines written so far (for tests). */
  std::size_t
  GetNumberOfProgressLines() const
  {
    return m_ProgressLines;
  }

private:
  struct Stage
  {
    std::string                           Name;
    std::chrono::steady_clock::time_point Start;
    double                                LastPrinted{ -1.0 };
  };
  void
  EndTop();

  std::ostream &     m_Out;
  bool               m_Quiet;
  std::mutex         m_Mutex;
  std::vector<Stage> m_Stages;
  std::size_t        m_ProgressLines{ 0 };
};
} // namespace cli
} // namespace cf

#endif
