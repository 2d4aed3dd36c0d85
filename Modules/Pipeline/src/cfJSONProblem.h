#ifndef cfJSONProblem_h
#define cfJSONProblem_h

// Private to the Pipeline module: the one wording of a JSON file's problem (templates folder, phantom subject.json).

#include "cfStringUtilities.h"

#include <nlohmann/json.hpp>

#include <string>

namespace cf
{
/** nlohmann's messages start with "[json.exception.type_error.302] " and its parse errors quote the input where
 * they stopped ("last read: '...'"): a user needs what is wrong and where, without the file's raw bytes. */
inline std::string
JSONProblem(const nlohmann::json::exception & e)
{
  if (const auto * parse = dynamic_cast<const nlohmann::json::parse_error *>(&e))
  {
    return "not valid JSON (syntax error at byte " + std::to_string(parse->byte) + ")";
  }
  std::string text = e.what();
  const auto  bracket = text.find("] ");
  if (text.rfind("[json.exception", 0) == 0 && bracket != std::string::npos)
  {
    text = text.substr(bracket + 2);
  }
  return "unexpected content (" + QuoteInputBytes(text, 160) + ")";
}
} // namespace cf

#endif
