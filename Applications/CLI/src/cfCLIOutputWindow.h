#ifndef cfCLIOutputWindow_h
#define cfCLIOutputWindow_h

#include "itkOutputWindow.h"

#include <ostream>
#include <string>

namespace cf
{
namespace cli
{
/** \class OneLineOutputWindow
 * \brief ITK's text output (itkWarningMacro, itkGenericOutputMacro, ...) as one line per message on the CLI's error
 * stream: "<program>: warning: <class>: <message>", without ITK's "In <source file>, line N" header and the object's
 * address, which mean nothing to a user and break the one-line rule Slicer's log and batch scripts rely on.
 * \ingroup CranioFaceCLI */
class OneLineOutputWindow : public itk::OutputWindow
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(OneLineOutputWindow);
  using Self = OneLineOutputWindow;
  using Superclass = itk::OutputWindow;
  using Pointer = itk::SmartPointer<Self>;
  itkTypeMacro(OneLineOutputWindow, OutputWindow);

  static Pointer
  New(const std::string & program, std::ostream & err);

  void
  DisplayText(const char * text) override;

  /** ITK's multi-line message as one line: its "WARNING: In file, line N" header dropped, "Class (0x…): " made
   * "Class: ", the severity first ("warning: Class: message"); whitespace runs collapsed. */
  static std::string
  FormatMessage(const std::string & text);

protected:
  OneLineOutputWindow(std::string program, std::ostream & err);
  ~OneLineOutputWindow() override = default;

private:
  std::string    m_Program;
  std::ostream & m_Err;
};

/** Makes OneLineOutputWindow ITK's output window while it lives, and restores the previous one after. */
class ScopedOneLineOutputWindow
{
public:
  ScopedOneLineOutputWindow(const std::string & program, std::ostream & err);
  ~ScopedOneLineOutputWindow();
  ScopedOneLineOutputWindow(const ScopedOneLineOutputWindow &) = delete;
  ScopedOneLineOutputWindow &
  operator=(const ScopedOneLineOutputWindow &) = delete;

private:
  itk::OutputWindow::Pointer m_Previous;
};
} // namespace cli
} // namespace cf

#endif
