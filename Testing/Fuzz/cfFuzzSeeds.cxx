// cfFuzzSeeds <folder> [harness...]: writes the seed corpus of each harness (all by default) into
// <folder>/<harness>/, with the project's own writers (Documentation/Fuzzing.md).
#include "cfFuzzData.h"

#include "itkMacro.h"

#include <iostream>

int
main(int argc, char * argv[])
{
  if (argc < 2)
  {
    std::cerr << "usage: cfFuzzSeeds <folder> [harness...]" << std::endl;
    return 2;
  }
  std::vector<std::string> harnesses(argv + 2, argv + argc);
  if (harnesses.empty())
  {
    harnesses = cf::fuzz::HarnessNames();
  }
  try
  {
    for (const auto & h : harnesses)
    {
      cf::fuzz::WriteSeeds(h, std::string(argv[1]) + "/" + h);
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << "cfFuzzSeeds: " << e.GetDescription() << std::endl;
    return 1;
  }
  catch (const std::exception & e)
  {
    std::cerr << "cfFuzzSeeds: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
