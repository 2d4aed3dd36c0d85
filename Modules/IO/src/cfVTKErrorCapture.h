#ifndef cfVTKErrorCapture_h
#define cfVTKErrorCapture_h

// Private to CranioFaceIO: turns VTK's error reports into a message we can throw.

#include "cfStringUtilities.h"

#include <vtkAlgorithm.h>
#include <vtkCommand.h>
#include <vtkExecutive.h>
#include <vtkLogger.h>
#include <vtkOutputWindow.h>
#include <vtkSmartPointer.h>

#include <functional>
#include <mutex>
#include <string>

namespace cf
{
namespace detail
{
/** VTK readers and writers report failures through vtkErrorMacro and return normally. An observer of
 * ErrorEvent both receives the text and stops VTK from printing it to stderr (vtkErrorMacro only falls back
 * to vtkOutputWindow when the object has no such observer). The executive reports its own errors
 * ("Algorithm ... returned failure"), so it is observed as well. Warnings are kept apart: a warning alone does
 * not fail a read. Progress events are forwarded to `progress` when set. */
class VTKErrorCapture : public vtkCommand
{
public:
  static VTKErrorCapture *
  New()
  {
    return new VTKErrorCapture;
  }

  void
  Execute(vtkObject *, unsigned long event, void * callData) override
  {
    if (event == vtkCommand::ProgressEvent)
    {
      if (Progress && callData != nullptr)
      {
        Progress(*static_cast<double *>(callData));
      }
      return;
    }
    std::string text = callData != nullptr ? static_cast<const char *>(callData) : "unknown error";
    // VTK's messages look like "ERROR: In /path/file.cxx, line 123\nvtkClass (0x...): the message\n\n": keep
    // only the message so that one line reaches the user.
    const auto paren = text.find("): ");
    if (paren != std::string::npos)
    {
      text = text.substr(paren + 3);
    }
    // VTK quotes the input in some messages ("Expecting 'solid' found ...", "Line longer than ..."): damaged
    // bytes must not break the one line.
    text = OneLine(text);
    if (event == vtkCommand::ErrorEvent)
    {
      if (Errors.empty())
      {
        Errors = text;
      }
    }
    else if (Warnings.empty())
    {
      Warnings = text;
    }
  }

  /** Observes the algorithm and its executive. */
  void
  Watch(vtkAlgorithm * algorithm)
  {
    algorithm->AddObserver(vtkCommand::ErrorEvent, this);
    algorithm->AddObserver(vtkCommand::WarningEvent, this);
    algorithm->AddObserver(vtkCommand::ProgressEvent, this);
    if (vtkExecutive * executive = algorithm->GetExecutive())
    {
      executive->AddObserver(vtkCommand::ErrorEvent, this);
      executive->AddObserver(vtkCommand::WarningEvent, this);
    }
  }

  bool
  HasError() const
  {
    return !Errors.empty();
  }

  std::string                 Errors;
  std::string                 Warnings;
  std::function<void(double)> Progress;
};
/** VTK's internal objects (the XML reader's compressor and data arrays, the legacy reader's arrays) report
 * through vtkOutputWindow, which no observer of the reader sees: "Unable to allocate", zlib errors, "Error
 * reading ascii data". While one of these lives, VTK's output window is replaced by one that hands messages
 * from this thread to it (the first error is kept for the exception); messages from other threads go to the
 * previous window. VTK 9 also logs some of them through vtkLogger straight to stderr ("Error reading ascii
 * data"); its stderr output is off while any capture lives. Nestable, and safe with reads in several
 * threads. */
class VTKOutputCapture
{
public:
  VTKOutputCapture()
    : m_Outer(Current())
  {
    Shared &                    shared = State();
    std::lock_guard<std::mutex> lock(shared.Mutex);
    if (shared.Users++ == 0)
    {
      shared.Previous = vtkOutputWindow::GetInstance();
      vtkOutputWindow::SetInstance(Window::Instance());
      // VTK has no getter for the stderr level; the cutoff is it unless a log callback is more verbose.
      shared.LoggerVerbosity = vtkLogger::GetCurrentVerbosityCutoff();
      vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
    }
    Current() = this;
  }
  ~VTKOutputCapture()
  {
    Current() = m_Outer;
    Shared &                    shared = State();
    std::lock_guard<std::mutex> lock(shared.Mutex);
    if (--shared.Users == 0)
    {
      vtkOutputWindow::SetInstance(shared.Previous);
      shared.Previous = nullptr;
      vtkLogger::SetStderrVerbosity(shared.LoggerVerbosity);
    }
  }
  VTKOutputCapture(const VTKOutputCapture &) = delete;
  VTKOutputCapture &
  operator=(const VTKOutputCapture &) = delete;

  /** The first error VTK reported, one line without VTK's file and line prefix; "" when none. */
  std::string Errors;

private:
  class Window : public vtkOutputWindow
  {
  public:
    vtkTypeMacro(Window, vtkOutputWindow);
    static Window *
    Instance()
    {
      static vtkSmartPointer<Window> window = vtkSmartPointer<Window>::Take(new Window);
      return window;
    }
    /** VTK's other Display*Text methods set the message type and call this one. */
    void
    DisplayText(const char * text) override
    {
      this->Route(text, this->GetCurrentMessageType() == MESSAGE_TYPE_ERROR);
    }

  private:
    void
    Route(const char * text, bool error)
    {
      VTKOutputCapture * target = Current();
      if (target == nullptr)
      {
        Shared &                    shared = State();
        std::lock_guard<std::mutex> lock(shared.Mutex);
        if (shared.Previous != nullptr)
        {
          error ? shared.Previous->DisplayErrorText(text) : shared.Previous->DisplayText(text);
        }
        return;
      }
      if (error && target->Errors.empty())
      {
        auto capture = vtkSmartPointer<VTKErrorCapture>::New();
        capture->Execute(nullptr, vtkCommand::ErrorEvent, const_cast<char *>(text));
        target->Errors = capture->Errors;
      }
    }
  };

  static VTKOutputCapture *&
  Current()
  {
    thread_local VTKOutputCapture * current = nullptr;
    return current;
  }
  /** What the captures of all threads share: the window and logger setting to restore after the last. */
  struct Shared
  {
    std::mutex                       Mutex;
    int                              Users{ 0 };
    vtkSmartPointer<vtkOutputWindow> Previous;
    vtkLogger::Verbosity             LoggerVerbosity{ vtkLogger::VERBOSITY_WARNING };
  };
  static Shared &
  State()
  {
    static Shared shared;
    return shared;
  }

  VTKOutputCapture * m_Outer;
};
} // namespace detail
} // namespace cf

#endif
