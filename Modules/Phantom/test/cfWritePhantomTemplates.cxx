// cfWritePhantomTemplates <folder>: writes the generic phantom templates into <folder> unless a complete set is
// there already (WriteTemplates writes the folder atomically, so template.json present means complete). The setup
// of the ctest fixture PhantomTemplates (Modules/Phantom/CMakeLists.txt); the same files as
// `HeadPhantom --templates <folder>`.
#include "cfHeadPhantomCohortWriter.h"

#include "itkMacro.h"

#include <exception>
#include <filesystem>
#include <iostream>

int
main(int argc, char * argv[])
{
  if (argc != 2)
  {
    std::cerr << "usage: cfWritePhantomTemplates <folder>\n";
    return 2;
  }
  const std::filesystem::path folder(argv[1]);
  if (std::filesystem::exists(folder / "template.json"))
  {
    std::cout << "templates present: " << folder.string() << '\n';
    return 0;
  }
  try
  {
    std::filesystem::create_directories(folder.parent_path());
    cf::HeadPhantomCohortWriter::WriteTemplates(folder.string());
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << e.GetDescription() << '\n';
    return 1;
  }
  catch (const std::exception & e)
  {
    std::cerr << folder.string() << ": " << e.what() << '\n';
    return 1;
  }
  std::cout << "templates written: " << folder.string() << '\n';
  return 0;
}
