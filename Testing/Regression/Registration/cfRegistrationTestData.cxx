// Writes the inputs of the TemplateMeshRegistration regression tests into a folder (see cfRegistrationTestData.h):
//   cfRegistrationTestData <folder>
#include "cfRegistrationTestData.h"

#include "itkMacro.h"

#include <iostream>

int
main(int argc, char * argv[])
{
  if (argc != 2)
  {
    std::cerr << "usage: " << argv[0] << " <output folder>\n";
    return 2;
  }
  try
  {
    cf::regtest::WriteRegistrationTestData(argv[1]);
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << argv[0] << ": " << e.GetDescription() << "\n";
    return 1;
  }
  return 0;
}
