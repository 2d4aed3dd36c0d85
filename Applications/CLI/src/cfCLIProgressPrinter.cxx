#include "cfCLIProgressPrinter.h"

#include "cfCLIUtilities.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numeric>
#include <unistd.h>

namespace cf
{
namespace cli
{
namespace
{
/** Passes std::cout's or std::cerr's text to the printer, which clears its line first and draws it again after
 * the text's newline. Unbuffered, so that the order of the two streams is kept. */
class TerminalFilter : public std::streambuf
{
public:
  TerminalFilter(std::streambuf * target, ProgressPrinter & printer)
    : m_Target(target)
    , m_Printer(printer)
  {}

protected:
  int
  overflow(int c) override
  {
    if (c != traits_type::eof())
    {
      const char ch = static_cast<char>(c);
      m_Printer.WriteAround(m_Target, &ch, 1);
    }
    return traits_type::not_eof(c);
  }
  std::streamsize
  xsputn(const char * s, std::streamsize n) override
  {
    m_Printer.WriteAround(m_Target, s, n);
    return n;
  }
  int
  sync() override
  {
    return m_Target->pubsync();
  }

private:
  std::streambuf *  m_Target;
  ProgressPrinter & m_Printer;
};

std::string
FormatDuration(double seconds)
{
  const long long s = static_cast<long long>(std::max(0.0, seconds) + 0.5);
  char            buffer[32];
  if (s >= 3600)
  {
    std::snprintf(buffer, sizeof(buffer), "%lld:%02lld:%02lld", s / 3600, (s / 60) % 60, s % 60);
  }
  else
  {
    std::snprintf(buffer, sizeof(buffer), "%lld:%02lld", s / 60, s % 60);
  }
  return buffer;
}
} // namespace

ProgressPrinter::ProgressPrinter(std::ostream & out, ProgressStyle style, std::string title)
  : m_Out(out)
  , m_Style(style)
  , m_Title(std::move(title))
  , m_RunStart(std::chrono::steady_clock::now())
{
  if (m_Style == ProgressStyle::Terminal && &out == &std::cout)
  {
    std::cout.flush();
    m_OldCout = std::cout.rdbuf();
    m_Filters.push_back(std::make_unique<TerminalFilter>(m_OldCout, *this));
    std::cout.rdbuf(m_Filters.back().get());
    if (isatty(STDERR_FILENO))
    {
      std::cerr.flush();
      m_OldCerr = std::cerr.rdbuf();
      m_Filters.push_back(std::make_unique<TerminalFilter>(m_OldCerr, *this));
      std::cerr.rdbuf(m_Filters.back().get());
    }
  }
}

ProgressPrinter::~ProgressPrinter()
{
  Finish(false);
  if (m_OldCout)
  {
    std::cout.rdbuf(m_OldCout);
  }
  if (m_OldCerr)
  {
    std::cerr.rdbuf(m_OldCerr);
  }
}

void
ProgressPrinter::Plan(const std::vector<StageWeight> & stages)
{
  std::lock_guard<std::mutex> lock(m_Mutex);
  double                      total = 0;
  for (const StageWeight & s : stages)
  {
    total += std::max(0.0, s.Weight);
  }
  m_Plan.clear();
  double low = 0;
  for (const StageWeight & s : stages)
  {
    const double share = total > 0 ? std::max(0.0, s.Weight) / total : 0.0;
    m_Plan.push_back(PlannedStage{ s.Name, low, std::min(1.0, low + share) });
    low += share;
  }
}

void
ProgressPrinter::Start(const std::string & name, const std::string & comment)
{
  std::lock_guard<std::mutex> lock(m_Mutex);
  Stage                       stage{ name, std::chrono::steady_clock::now(), m_Done, m_Done };
  const auto                  planned =
    std::find_if(m_Plan.begin(), m_Plan.end(), [&](const PlannedStage & p) { return p.Name == name; });
  if (planned != m_Plan.end())
  {
    stage.Low = std::max(planned->Low, m_Done);
    stage.High = std::max(planned->High, stage.Low);
  }
  else if (!m_Stages.empty())
  {
    stage.Low = std::min(std::max(m_Done, m_Stages.back().Low), m_Stages.back().High);
    stage.High = m_Stages.back().High;
  }
  else if (m_Plan.empty())
  {
    stage.High = 1.0;
  }
  m_Stages.push_back(stage);
  m_LastStageName = name;
  if (m_Style == ProgressStyle::SlicerTags)
  {
    m_Out << "<filter-start><filter-name>" << XMLEscape(name) << "</filter-name><filter-comment>"
          << XMLEscape(comment.empty() ? name : comment) << "</filter-comment></filter-start>" << std::endl;
  }
  else if (m_Style == ProgressStyle::Terminal)
  {
    DrawLine(true);
  }
}

void
ProgressPrinter::Progress(double fraction)
{
  std::lock_guard<std::mutex> lock(m_Mutex);
  if (!std::isfinite(fraction) || m_Stages.empty())
  {
    return;
  }
  fraction = std::min(1.0, std::max(0.0, fraction));
  const Stage & s = m_Stages.back();
  Advance(s.Low + fraction * (s.High - s.Low));
}

void
ProgressPrinter::Advance(double runFraction)
{
  m_Done = std::max(m_Done, std::min(1.0, runFraction));
  if (m_Style == ProgressStyle::Terminal)
  {
    DrawLine(false);
    return;
  }
  // At most one line per percent of the run: Slicer's bar cannot show more.
  if (m_LastPrinted >= 0 && m_Done < m_LastPrinted + 0.01 && !(m_Done == 1.0 && m_LastPrinted < 1.0))
  {
    return;
  }
  m_LastPrinted = m_Done;
  ++m_ProgressLines;
  if (m_Style == ProgressStyle::SlicerTags)
  {
    char buffer[32];
    std::snprintf(buffer, sizeof(buffer), "%.4g", m_Done);
    m_Out << "<filter-progress>" << buffer << "</filter-progress>" << std::endl;
  }
}

void
ProgressPrinter::EndTop()
{
  const Stage stage = m_Stages.back();
  Advance(stage.High);
  m_Stages.pop_back();
  if (m_Style == ProgressStyle::SlicerTags)
  {
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - stage.Start).count();
    char         buffer[32];
    std::snprintf(buffer, sizeof(buffer), "%.3f", seconds);
    m_Out << "<filter-end><filter-name>" << XMLEscape(stage.Name) << "</filter-name><filter-time>" << buffer
          << "</filter-time></filter-end>" << std::endl;
  }
}

void
ProgressPrinter::End()
{
  std::lock_guard<std::mutex> lock(m_Mutex);
  if (!m_Stages.empty())
  {
    EndTop();
  }
}

void
ProgressPrinter::End(const std::string & name)
{
  std::lock_guard<std::mutex> lock(m_Mutex);
  const auto open = std::find_if(m_Stages.rbegin(), m_Stages.rend(), [&](const Stage & s) { return s.Name == name; });
  if (open == m_Stages.rend())
  {
    return;
  }
  // Close what was opened inside it too, so the tags stay properly nested.
  const std::size_t keep = static_cast<std::size_t>(m_Stages.rend() - open) - 1;
  while (m_Stages.size() > keep)
  {
    EndTop();
  }
}

void
ProgressPrinter::Finish(bool completed)
{
  std::lock_guard<std::mutex> lock(m_Mutex);
  if (m_Finished)
  {
    return;
  }
  while (!m_Stages.empty())
  {
    EndTop();
  }
  const bool anyStage = !m_LastStageName.empty();
  if (completed && anyStage)
  {
    Advance(1.0);
  }
  if (m_Style == ProgressStyle::Terminal && anyStage)
  {
    DrawLine(true);
    // Past the filter on std::cout, which would wait for the lock held here.
    std::streambuf * target = m_OldCout ? m_OldCout : m_Out.rdbuf();
    target->sputc('\n');
    target->pubsync();
    m_ShownLength = 0;
  }
  m_Finished = true;
}

double
ProgressPrinter::GetRunFraction() const
{
  std::lock_guard<std::mutex> lock(m_Mutex);
  return m_Done;
}

std::size_t
ProgressPrinter::GetNumberOfProgressLines() const
{
  std::lock_guard<std::mutex> lock(m_Mutex);
  return m_ProgressLines;
}

std::string
ProgressPrinter::LineText() const
{
  const auto   now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - m_RunStart).count();
  std::string  stage = m_LastStageName;
  // Room for the figures on an 80-column terminal.
  if (stage.size() > 36)
  {
    stage = stage.substr(0, 33) + "...";
  }
  char percent[16];
  std::snprintf(percent, sizeof(percent), "%3d%%", static_cast<int>(std::floor(m_Done * 100.0)));
  std::string text = (m_Title.empty() ? std::string() : m_Title + ": ") + stage + "  " + percent + "  elapsed " +
                     FormatDuration(elapsed);
  if (m_Done >= 1.0)
  {
    return text;
  }
  // The rate so far predicts the rest; too early (under 1 % or 2 s) it would be noise.
  if (m_Done >= 0.01 && elapsed >= 2.0)
  {
    text += "  ETA " + FormatDuration(elapsed * (1.0 - m_Done) / m_Done);
  }
  else
  {
    text += "  ETA --:--";
  }
  return text;
}

void
ProgressPrinter::DrawLine(bool force)
{
  if (m_Finished || m_TextLinePending)
  {
    return;
  }
  const auto now = std::chrono::steady_clock::now();
  const int  percent = static_cast<int>(std::floor(m_Done * 100.0));
  // A new percent or, for the clock, a second since the last draw.
  if (!force && percent == m_ShownPercent && now - m_LastDraw < std::chrono::seconds(1))
  {
    return;
  }
  const std::string text = LineText();
  std::streambuf *  target = m_OldCout ? m_OldCout : m_Out.rdbuf();
  std::string       line = "\r" + text;
  if (m_ShownLength > text.size())
  {
    line.append(m_ShownLength - text.size(), ' ');
  }
  target->sputn(line.data(), static_cast<std::streamsize>(line.size()));
  target->pubsync();
  m_ShownLength = text.size();
  m_ShownPercent = percent;
  m_LastDraw = now;
  ++m_ProgressLines;
}

void
ProgressPrinter::ClearLine()
{
  if (m_ShownLength == 0)
  {
    return;
  }
  std::streambuf *  target = m_OldCout ? m_OldCout : m_Out.rdbuf();
  const std::string blank = "\r" + std::string(m_ShownLength, ' ') + "\r";
  target->sputn(blank.data(), static_cast<std::streamsize>(blank.size()));
  target->pubsync();
  m_ShownLength = 0;
}

void
ProgressPrinter::WriteAround(std::streambuf * target, const char * text, std::streamsize n)
{
  std::lock_guard<std::mutex> lock(m_Mutex);
  if (n <= 0)
  {
    return;
  }
  if (!m_TextLinePending)
  {
    ClearLine();
  }
  target->sputn(text, n);
  m_TextLinePending = text[n - 1] != '\n';
  if (!m_TextLinePending)
  {
    target->pubsync();
    if (!m_LastStageName.empty())
    {
      DrawLine(true);
    }
  }
}
} // namespace cli
} // namespace cf
