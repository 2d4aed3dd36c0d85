#ifndef cfMacro_h
#define cfMacro_h

#include "itkMacro.h"

#include <sstream>

/** Throws an itk::ExceptionObject whose description is exactly the streamed message, without ITK's
 * "itk::ERROR: Class(0x...)" prefix, so that a CLI can print it to a user as it is:
 *   cfThrowMacro("skin.vtk: empty mesh");
 * Messages name the input and the problem. \ingroup CranioFaceCore */
#define cfThrowMacro(x)                                                                                                \
  {                                                                                                                    \
    std::ostringstream cfThrowMessage;                                                                                 \
    cfThrowMessage << x;                                                                                               \
    throw itk::ExceptionObject(__FILE__, __LINE__, cfThrowMessage.str(), ITK_LOCATION);                                \
  }                                                                                                                    \
  ITK_MACROEND_NOOP_STATEMENT

#endif
