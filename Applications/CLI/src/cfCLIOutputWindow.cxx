#include "cfCLIOutputWindow.h"

#include "cfCLIUtilities.h"

#include <mutex>
#include <regex>

namespace cf
{
namespace cli
{
OneLineOutputWindow::Pointer
OneLineOutputWindow::New(const std::string & program, std::ostream & err)
{
  Pointer window = new Self(program, err);
  window->UnRegister();
  return window;
}

OneLineOutputWindow::OneLineOutputWindow(std::string program, std::ostream & err)
  : m_Program(std::move(program))
  , m_Err(err)
{
  this->PromptUserOff();
}

std::string
OneLineOutputWindow::FormatMessage(const std::string & text)
{
  // itkWarningMacro: "WARNING: In <file>, line <n>\n<Class> (0x…): <message>\n\n"; the generic macros lack the class.
  static const std::regex header(
    R"(^\s*(WARNING|ERROR|Debug|Generic Warning|Generic Error)?:?\s*In [^\n]*, line \d+\s*\n)");
  static const std::regex object(R"(^([A-Za-z_][A-Za-z0-9_:]*) \(0x[0-9a-fA-F]+\): )");
  std::smatch             m;
  std::string             severity, rest = text;
  if (std::regex_search(text, m, header))
  {
    severity = m[1].str();
    rest = m.suffix().str();
  }
  rest = std::regex_replace(rest, object, "$1: ");
  std::string prefix;
  if (severity.find("WARNING") != std::string::npos || severity.find("Warning") != std::string::npos)
  {
    prefix = "warning: ";
  }
  else if (severity.find("ERROR") != std::string::npos || severity.find("Error") != std::string::npos)
  {
    prefix = "error: ";
  }
  return prefix + OneLine(rest);
}

void
OneLineOutputWindow::DisplayText(const char * text)
{
  if (text == nullptr)
  {
    return;
  }
  const std::string line = FormatMessage(text);
  if (line.empty())
  {
    return;
  }
  // ITK filters may warn from worker threads.
  static std::mutex           lock;
  std::lock_guard<std::mutex> guard(lock);
  m_Err << m_Program << ": " << line << std::endl;
}

ScopedOneLineOutputWindow::ScopedOneLineOutputWindow(const std::string & program, std::ostream & err)
  : m_Previous(itk::OutputWindow::GetInstance())
{
  itk::OutputWindow::SetInstance(OneLineOutputWindow::New(program, err));
}

ScopedOneLineOutputWindow::~ScopedOneLineOutputWindow()
{
  itk::OutputWindow::SetInstance(m_Previous);
}
} // namespace cli
} // namespace cf
