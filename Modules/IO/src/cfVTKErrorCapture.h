#ifndef cfVTKErrorCapture_h
#define cfVTKErrorCapture_h

// Private to CranioFaceIO: turns VTK's error reports into a message we can throw.

#include <vtkAlgorithm.h>
#include <vtkCommand.h>
#include <vtkExecutive.h>
#include <vtkSmartPointer.h>

#include <functional>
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
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ' || text.back() == '\r'))
    {
      text.pop_back();
    }
    for (auto & c : text)
    {
      if (c == '\n' || c == '\r')
      {
        c = ' ';
      }
    }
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
} // namespace detail
} // namespace cf

#endif
