#include "cfSlicerXMLChecker.h"

#include <expat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

namespace cf
{
namespace slicer
{
namespace
{
const std::set<std::string> &
ParameterTags()
{
  static const std::set<std::string> tags{ "integer",
                                           "float",
                                           "double",
                                           "boolean",
                                           "string",
                                           "integer-vector",
                                           "float-vector",
                                           "double-vector",
                                           "string-vector",
                                           "integer-enumeration",
                                           "float-enumeration",
                                           "double-enumeration",
                                           "string-enumeration",
                                           "point",
                                           "pointfile",
                                           "region",
                                           "file",
                                           "directory",
                                           "image",
                                           "geometry",
                                           "transform",
                                           "table",
                                           "measurement" };
  return tags;
}

// The attributes Slicer's parser accepts on each parameter element (others are errors or silently ignored).
const std::map<std::string, std::set<std::string>> &
AllowedAttributes()
{
  static const std::map<std::string, std::set<std::string>> allowed{
    { "integer", { "multiple" } },
    { "float", { "multiple" } },
    { "double", { "multiple" } },
    { "string", { "multiple" } },
    { "directory", { "multiple" } },
    { "boolean", { "hidden" } },
    { "integer-enumeration", { "hidden" } },
    { "float-enumeration", { "hidden" } },
    { "double-enumeration", { "hidden" } },
    { "string-enumeration", { "hidden" } },
    { "integer-vector", {} },
    { "float-vector", {} },
    { "double-vector", {} },
    { "string-vector", {} },
    { "point", { "multiple", "coordinateSystem" } },
    { "region", { "multiple", "coordinateSystem" } },
    { "pointfile", { "multiple", "fileExtensions", "coordinateSystem" } },
    { "file", { "multiple", "fileExtensions" } },
    { "transform", { "multiple", "type", "fileExtensions", "reference" } },
    { "image", { "multiple", "type", "fileExtensions", "hidden", "reference" } },
    { "geometry", { "multiple", "aggregate", "type", "fileExtensions" } },
    { "table", { "multiple", "reference", "hidden", "type", "fileExtensions" } },
    { "measurement", { "multiple", "reference", "hidden", "type", "fileExtensions" } }
  };
  return allowed;
}

const std::map<std::string, std::set<std::string>> &
AllowedTypes()
{
  static const std::map<std::string, std::set<std::string>> types{
    { "image", { "any", "scalar", "label", "tensor", "diffusion-weighted", "vector" } },
    { "geometry", { "fiberbundle", "model" } },
    { "transform", { "linear", "nonlinear", "bspline" } },
    { "table", { "color" } }
  };
  return types;
}

bool
IsCIdentifier(const std::string & s)
{
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_'))
  {
    return false;
  }
  return std::all_of(
    s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

std::string
Trim(const std::string & s)
{
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos)
  {
    return "";
  }
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

std::string
StripDashes(std::string s)
{
  s = Trim(s);
  while (!s.empty() && s[0] == '-')
  {
    s.erase(0, 1);
  }
  return s;
}

std::vector<std::string>
SplitComma(const std::string & s)
{
  std::vector<std::string> pieces;
  std::stringstream        in(s);
  std::string              piece;
  while (std::getline(in, piece, ','))
  {
    pieces.push_back(Trim(piece));
  }
  return pieces;
}

bool
ParseNumber(const std::string & text, bool integral, double & value)
{
  const std::string t = Trim(text);
  if (t.empty())
  {
    return false;
  }
  char * end = nullptr;
  errno = 0;
  if (integral)
  {
    const long long v = std::strtoll(t.c_str(), &end, 10);
    value = static_cast<double>(v);
  }
  else
  {
    value = std::strtod(t.c_str(), &end);
  }
  return errno == 0 && end && *end == '\0' && std::isfinite(value);
}

struct Parameter
{
  ModuleParameter          P;
  std::vector<std::string> Elements;
  bool                     HasConstraints{ false };
  std::string              Minimum, Maximum, Step;
  std::string              Type;
};

struct State
{
  XML_Parser               Parser{ nullptr };
  std::vector<std::string> Open;
  std::vector<std::string> Text; // character data per open element
  std::vector<std::string> Violations;
  bool                     InParameter{ false };
  Parameter                Current;
  int                      Groups{ 0 };
  bool                     GroupHasLabel{ false };
  int                      GroupLine{ 0 };
  std::vector<Parameter>   Parameters;
  bool                     HasTitle{ false };
  bool                     HasCategory{ false };
  ModuleXML                Module;

  int
  Line() const
  {
    return static_cast<int>(XML_GetCurrentLineNumber(Parser));
  }
  void
  Violation(int line, const std::string & message)
  {
    Violations.push_back("line " + std::to_string(line) + ": " + message);
  }
  void
  Violation(const std::string & message)
  {
    Violation(Line(), message);
  }
};

void XMLCALL
StartElement(void * data, const XML_Char * element, const XML_Char ** attributes)
{
  State &                            s = *static_cast<State *>(data);
  const std::string                  name(element);
  const std::string                  parent = s.Open.empty() ? std::string() : s.Open.back();
  std::map<std::string, std::string> attrs;
  for (int i = 0; attributes[i]; i += 2)
  {
    attrs[attributes[i]] = attributes[i + 1];
  }

  if (s.Open.empty())
  {
    if (name != "executable")
    {
      s.Violation("the root element is <" + name + ">, not <executable>");
    }
  }
  else if (name == "executable")
  {
    s.Violation("<executable> inside <" + parent + ">");
  }
  else if (name == "parameters")
  {
    if (parent != "executable")
    {
      s.Violation("<parameters> inside <" + parent + ">, not directly inside <executable>");
    }
    ++s.Groups;
    s.Module.Groups.push_back(ModuleGroup{ "", "", attrs.count("advanced") && attrs["advanced"] == "true" });
    s.GroupHasLabel = false;
    s.GroupLine = s.Line();
    for (const auto & a : attrs)
    {
      if (a.first != "advanced")
      {
        s.Violation("attribute '" + a.first + "' on <parameters> (only 'advanced' is read)");
      }
      else if (a.second != "true" && a.second != "false")
      {
        s.Violation("advanced=\"" + a.second + "\" is not true or false");
      }
    }
  }
  else if (ParameterTags().count(name))
  {
    if (parent != "parameters")
    {
      s.Violation("<" + name + "> inside <" + parent + ">, not inside <parameters>");
    }
    s.InParameter = true;
    s.Current = Parameter();
    s.Current.P.Tag = name;
    s.Current.P.Line = s.Line();
    s.Current.P.Group = s.Groups - 1;
    const auto & allowed = AllowedAttributes().at(name);
    for (const auto & a : attrs)
    {
      if (!allowed.count(a.first))
      {
        s.Violation("attribute '" + a.first + "' is not accepted on <" + name + ">");
        continue;
      }
      if ((a.first == "multiple" || a.first == "hidden" || a.first == "aggregate") && a.second != "true" &&
          a.second != "false")
      {
        s.Violation(a.first + "=\"" + a.second + "\" on <" + name + "> is not true or false");
      }
      if (a.first == "multiple")
      {
        s.Current.P.Multiple = a.second == "true";
      }
      if (a.first == "coordinateSystem" && a.second != "lps" && a.second != "ras" && a.second != "ijk")
      {
        s.Violation("coordinateSystem=\"" + a.second + "\" is not lps, ras or ijk");
      }
      if (a.first == "type")
      {
        s.Current.Type = a.second;
        s.Current.P.Type = a.second;
        const auto types = AllowedTypes().find(name);
        if (types != AllowedTypes().end() && !types->second.count(a.second))
        {
          s.Violation("type=\"" + a.second + "\" is not a known <" + name + "> type");
        }
      }
      if (a.first == "fileExtensions")
      {
        s.Current.P.FileExtensions = a.second;
        for (const std::string & e : SplitComma(a.second))
        {
          if (e.size() < 2 || e[0] != '.')
          {
            s.Violation("file extension '" + e + "' does not start with '.'");
          }
        }
      }
    }
  }
  else
  {
    static const std::set<std::string> executableChildren{
      "category", "title", "description", "version", "documentation-url", "license", "contributor", "acknowledgements"
    };
    static const std::set<std::string> parameterChildren{ "name",        "flag",    "longflag", "label",
                                                          "description", "default", "channel",  "index",
                                                          "constraints", "element" };
    static const std::set<std::string> constraintChildren{ "minimum", "maximum", "step" };
    bool                               known = false;
    if (parent == "executable")
    {
      known = executableChildren.count(name) > 0;
    }
    else if (parent == "parameters")
    {
      known = name == "label" || name == "description";
    }
    else if (ParameterTags().count(parent))
    {
      known = parameterChildren.count(name) > 0;
      if (name == "element" && s.Current.P.Tag.find("-enumeration") == std::string::npos)
      {
        s.Violation("<element> in <" + parent + ">, which is not an enumeration");
      }
    }
    else if (parent == "constraints")
    {
      known = constraintChildren.count(name) > 0;
    }
    if (!known)
    {
      s.Violation("unknown element <" + name + "> inside <" + parent + ">");
    }
    if ((name == "flag" || name == "longflag"))
    {
      for (const auto & a : attrs)
      {
        if (a.first != "alias" && a.first != "deprecatedalias")
        {
          s.Violation("attribute '" + a.first + "' on <" + name + ">");
        }
      }
    }
    else if (!attrs.empty() && !s.Open.empty())
    {
      s.Violation("attribute '" + attrs.begin()->first + "' on <" + name + ">");
    }
  }
  s.Open.push_back(name);
  s.Text.emplace_back();
}

void XMLCALL
CharacterData(void * data, const XML_Char * text, int length)
{
  State & s = *static_cast<State *>(data);
  if (!s.Text.empty())
  {
    s.Text.back().append(text, static_cast<std::size_t>(length));
  }
}

void
CheckParameter(State & s, const Parameter & c)
{
  const ModuleParameter & p = c.P;
  const int               line = p.Line;
  const std::string       who = "<" + p.Tag + "> '" + (p.Name.empty() ? p.LongFlag : p.Name) + "'";
  if (p.Name.empty() && p.LongFlag.empty())
  {
    s.Violation(line, "<" + p.Tag + "> without <name> or <longflag>");
  }
  if (!p.Name.empty() && !IsCIdentifier(p.Name))
  {
    s.Violation(line, who + ": name is not a C identifier");
  }
  if (!p.LongFlag.empty() && !IsCIdentifier(p.LongFlag))
  {
    s.Violation(line, who + ": longflag '" + p.LongFlag + "' is not a C identifier");
  }
  if (p.Flag.size() > 1)
  {
    s.Violation(line, who + ": flag '" + p.Flag + "' has more than one character");
  }
  if (!p.Index.empty() && (!p.Flag.empty() || !p.LongFlag.empty()))
  {
    s.Violation(line, who + ": index together with flag/longflag");
  }
  if (!p.Index.empty())
  {
    double v = 0;
    if (!ParseNumber(p.Index, true, v) || v < 0)
    {
      s.Violation(line, who + ": index '" + p.Index + "' is not a non-negative integer");
    }
  }
  if (!p.Channel.empty() && p.Channel != "input" && p.Channel != "output")
  {
    s.Violation(line, who + ": channel '" + p.Channel + "' is not input or output");
  }
  const bool fileLike = p.Tag == "image" || p.Tag == "geometry" || p.Tag == "transform" || p.Tag == "table" ||
                        p.Tag == "file" || p.Tag == "directory" || p.Tag == "pointfile" || p.Tag == "measurement";
  if (p.Flag.empty() && p.LongFlag.empty() && p.Index.empty())
  {
    if (p.Channel != "output")
    {
      s.Violation(line, who + ": an input without flag, longflag or index cannot be given on a command line");
    }
    else if (fileLike || p.Tag == "point" || p.Tag == "region")
    {
      s.Violation(line, who + ": a " + p.Tag + " output without flag or index (return parameters must be values)");
    }
  }
  if (fileLike && p.Channel.empty())
  {
    s.Violation(line, who + ": no <channel> (input or output)");
  }
  const bool enumeration = p.Tag.find("-enumeration") != std::string::npos;
  if (enumeration && c.Elements.empty())
  {
    s.Violation(line, who + ": enumeration without <element>");
  }
  if (enumeration && !p.Default.empty() &&
      std::find(c.Elements.begin(), c.Elements.end(), p.Default) == c.Elements.end())
  {
    s.Violation(line, who + ": default '" + p.Default + "' is not one of its elements");
  }
  if (p.Tag == "boolean" && !p.Default.empty() && p.Default != "true" && p.Default != "false")
  {
    s.Violation(line, who + ": default '" + p.Default + "' is not true or false");
  }
  const bool integral = p.Tag.rfind("integer", 0) == 0;
  const bool numeric =
    integral || p.Tag.rfind("float", 0) == 0 || p.Tag.rfind("double", 0) == 0 || p.Tag == "point" || p.Tag == "region";
  std::vector<double> defaults;
  if (numeric && !p.Default.empty())
  {
    const bool vector = p.Tag.find("-vector") != std::string::npos || p.Tag == "point" || p.Tag == "region";
    for (const std::string & piece : vector ? SplitComma(p.Default) : std::vector<std::string>{ p.Default })
    {
      double v = 0;
      if (!ParseNumber(piece, integral, v))
      {
        s.Violation(line, who + ": default '" + p.Default + "' is not " + (integral ? "an integer" : "a number"));
        break;
      }
      defaults.push_back(v);
    }
  }
  if (c.HasConstraints)
  {
    if (!numeric || enumeration)
    {
      s.Violation(line, who + ": <constraints> on a non-numeric parameter");
    }
    double     lo = 0, hi = 0, step = 0;
    const bool hasLo = !c.Minimum.empty(), hasHi = !c.Maximum.empty();
    for (const std::string * bound : { &c.Minimum, &c.Maximum, &c.Step })
    {
      double ignored = 0;
      if (integral && !bound->empty() && !ParseNumber(*bound, true, ignored))
      {
        s.Violation(line, who + ": constraint '" + *bound + "' of an integer is not written as an integer");
      }
    }
    if (hasLo && !ParseNumber(c.Minimum, false, lo))
    {
      s.Violation(line, who + ": minimum '" + c.Minimum + "' is not a number");
    }
    if (hasHi && !ParseNumber(c.Maximum, false, hi))
    {
      s.Violation(line, who + ": maximum '" + c.Maximum + "' is not a number");
    }
    if (!c.Step.empty() && (!ParseNumber(c.Step, false, step) || step <= 0))
    {
      s.Violation(line, who + ": step '" + c.Step + "' is not a positive number");
    }
    if (hasLo && hasHi && lo > hi)
    {
      s.Violation(line, who + ": minimum " + c.Minimum + " is above maximum " + c.Maximum);
    }
    for (const double v : defaults)
    {
      if ((hasLo && v < lo) || (hasHi && v > hi))
      {
        s.Violation(
          line, who + ": default " + p.Default + " is outside the constraints [" + c.Minimum + ", " + c.Maximum + "]");
        break;
      }
    }
  }
}

void XMLCALL
EndElement(void * data, const XML_Char * element)
{
  State &           s = *static_cast<State *>(data);
  const std::string name(element);
  const std::string text = Trim(s.Text.back());
  s.Open.pop_back();
  s.Text.pop_back();
  const std::string parent = s.Open.empty() ? std::string() : s.Open.back();

  if (ParameterTags().count(name))
  {
    CheckParameter(s, s.Current);
    s.Current.P.Minimum = s.Current.Minimum;
    s.Current.P.Maximum = s.Current.Maximum;
    s.Current.P.Step = s.Current.Step;
    s.Current.P.Elements = s.Current.Elements;
    if (s.Current.P.IsReturnParameter() && s.Current.P.Group >= 0 && s.Module.Groups[s.Current.P.Group].Advanced)
    {
      s.Violation(s.Current.P.Line,
                  "'" + s.Current.P.Name + "': a return parameter in an advanced group (collapsed in Slicer's panel)");
    }
    if (s.Current.P.Name.empty())
    {
      s.Current.P.Name = s.Current.P.LongFlag; // what Slicer does
    }
    s.Parameters.push_back(s.Current);
    s.InParameter = false;
    return;
  }
  if (name == "parameters")
  {
    if (!s.GroupHasLabel)
    {
      s.Violation(s.GroupLine, "<parameters> without <label>");
    }
    return;
  }
  if (parent == "executable")
  {
    if (name == "title")
    {
      s.HasTitle = !text.empty();
      s.Module.Title = text;
    }
    if (name == "category")
    {
      s.HasCategory = !text.empty();
      s.Module.Category = text;
    }
    if (name == "description")
    {
      s.Module.Description = text;
    }
    return;
  }
  if (parent == "parameters" && name == "label")
  {
    s.GroupHasLabel = !text.empty();
    s.Module.Groups.back().Label = text;
    return;
  }
  if (parent == "parameters" && name == "description")
  {
    s.Module.Groups.back().Description = text;
    return;
  }
  if (!s.InParameter)
  {
    return;
  }
  ModuleParameter & p = s.Current.P;
  if (name == "name")
  {
    p.Name = text;
  }
  else if (name == "flag")
  {
    p.Flag = StripDashes(text);
  }
  else if (name == "longflag")
  {
    p.LongFlag = StripDashes(text);
  }
  else if (name == "index")
  {
    p.Index = text;
  }
  else if (name == "channel")
  {
    p.Channel = text;
  }
  else if (name == "default")
  {
    p.Default = text;
  }
  else if (name == "label")
  {
    p.Label = text;
  }
  else if (name == "description")
  {
    p.Description = text;
  }
  else if (name == "element")
  {
    s.Current.Elements.push_back(text);
  }
  else if (name == "constraints")
  {
    s.Current.HasConstraints = true;
  }
  else if (name == "minimum")
  {
    s.Current.Minimum = text;
  }
  else if (name == "maximum")
  {
    s.Current.Maximum = text;
  }
  else if (name == "step")
  {
    s.Current.Step = text;
  }
}
} // namespace

std::vector<std::string>
CheckModuleDescription(const std::string & xml, ModuleXML * module)
{
  State      s;
  XML_Parser parser = XML_ParserCreate(nullptr);
  s.Parser = parser;
  XML_SetUserData(parser, &s);
  XML_SetElementHandler(parser, StartElement, EndElement);
  XML_SetCharacterDataHandler(parser, CharacterData);
  if (XML_Parse(parser, xml.data(), static_cast<int>(xml.size()), XML_TRUE) == XML_STATUS_ERROR)
  {
    s.Violation(static_cast<int>(XML_GetCurrentLineNumber(parser)),
                std::string("not well-formed XML: ") + XML_ErrorString(XML_GetErrorCode(parser)));
    XML_ParserFree(parser);
    return s.Violations;
  }
  XML_ParserFree(parser);
  s.Parser = nullptr;
  if (xml.find_first_not_of(" \t\r\n") == std::string::npos)
  {
    s.Violations.push_back("line 1: empty module description");
    return s.Violations;
  }
  if (!s.HasTitle)
  {
    s.Violations.push_back("line 1: <executable> without <title>");
  }
  if (!s.HasCategory)
  {
    s.Violations.push_back("line 1: <executable> without <category>");
  }

  std::map<std::string, int> names, flags, longFlags;
  std::map<long, int>        indices;
  for (const Parameter & c : s.Parameters)
  {
    const ModuleParameter & p = c.P;
    auto unique = [&](std::map<std::string, int> & seen, const std::string & value, const char * what) {
      if (value.empty())
      {
        return;
      }
      if (seen.count(value))
      {
        s.Violations.push_back("line " + std::to_string(p.Line) + ": " + what + " '" + value +
                               "' is also used on line " + std::to_string(seen[value]));
      }
      else
      {
        seen[value] = p.Line;
      }
    };
    unique(names, p.Name, "name");
    unique(flags, p.Flag, "flag");
    unique(longFlags, p.LongFlag, "longflag");
    double index = 0;
    if (!p.Index.empty() && ParseNumber(p.Index, true, index) && index >= 0)
    {
      const long i = static_cast<long>(index);
      if (indices.count(i))
      {
        s.Violations.push_back("line " + std::to_string(p.Line) + ": index " + p.Index + " is also used on line " +
                               std::to_string(indices[i]));
      }
      indices[i] = p.Line;
    }
  }
  long expected = 0;
  for (const auto & i : indices)
  {
    if (i.first != expected)
    {
      s.Violations.push_back("line " + std::to_string(i.second) + ": index " + std::to_string(i.first) +
                             " leaves index " + std::to_string(expected) + " unused");
      break;
    }
    ++expected;
  }
  if (module)
  {
    *module = s.Module;
    for (const Parameter & c : s.Parameters)
    {
      module->Parameters.push_back(c.P);
    }
  }
  return s.Violations;
}

std::vector<std::string>
SlicerCommandLine(const ModuleXML & module, const std::vector<std::string> & assignments,
                  const std::string & returnParameterFile)
{
  std::map<std::string, std::vector<std::string>> values;
  for (const std::string & a : assignments)
  {
    const auto eq = a.find('=');
    if (eq == std::string::npos)
    {
      throw std::runtime_error("assignment '" + a + "' is not name=value");
    }
    const std::string name = a.substr(0, eq);
    const auto        found = std::find_if(
      module.Parameters.begin(), module.Parameters.end(), [&](const ModuleParameter & p) { return p.Name == name; });
    if (found == module.Parameters.end())
    {
      throw std::runtime_error("'" + name + "' is not a parameter of the module");
    }
    if (found->IsReturnParameter())
    {
      throw std::runtime_error("'" + name + "' is a return parameter");
    }
    values[name].push_back(a.substr(eq + 1));
  }
  std::vector<std::string> args;
  for (const ModuleParameter & p : module.Parameters)
  {
    if (!p.Index.empty() || !values.count(p.Name))
    {
      continue;
    }
    const std::string option = p.LongFlag.empty() ? "-" + p.Flag : "--" + p.LongFlag;
    for (const std::string & v : values[p.Name])
    {
      if (p.Tag == "boolean")
      {
        if (v == "true")
        {
          args.push_back(option);
        }
        continue;
      }
      args.push_back(option);
      args.push_back(v);
    }
  }
  if (!returnParameterFile.empty())
  {
    args.push_back("--returnparameterfile");
    args.push_back(returnParameterFile);
  }
  std::vector<const ModuleParameter *> positional;
  for (const ModuleParameter & p : module.Parameters)
  {
    if (!p.Index.empty())
    {
      positional.push_back(&p);
    }
  }
  std::sort(positional.begin(), positional.end(), [](const ModuleParameter * a, const ModuleParameter * b) {
    return std::atol(a->Index.c_str()) < std::atol(b->Index.c_str());
  });
  for (const ModuleParameter * p : positional)
  {
    if (!values.count(p->Name))
    {
      throw std::runtime_error("no value for the positional parameter '" + p->Name + "'");
    }
    args.push_back(values[p->Name].front());
  }
  return args;
}

std::vector<std::string>
CheckProgressTags(const std::string & output, int * stages)
{
  std::vector<std::string> problems;
  std::vector<std::string> open;
  int                      starts = 0;
  const std::regex         tag("<filter-start>([\\s\\S]*?)</filter-start>|<filter-end>([\\s\\S]*?)</filter-end>|"
                               "<filter-progress>([\\s\\S]*?)</filter-progress>|"
                               "<filter-stage-progress>([\\s\\S]*?)</filter-stage-progress>");
  const std::regex         nameTag("<filter-name>([\\s\\S]*?)</filter-name>");
  double                   lastRunFraction = -1;
  const std::regex         timeTag("<filter-time>([\\s\\S]*?)</filter-time>");
  std::size_t              matched = 0;
  for (auto it = std::sregex_iterator(output.begin(), output.end(), tag); it != std::sregex_iterator(); ++it)
  {
    const std::smatch & m = *it;
    ++matched;
    std::smatch inner;
    if (m[1].matched)
    {
      ++starts;
      const std::string body = m[1].str();
      if (!std::regex_search(body, inner, nameTag) || Trim(inner[1].str()).empty())
      {
        problems.push_back("<filter-start> without <filter-name>");
        open.push_back("");
      }
      else
      {
        open.push_back(Trim(inner[1].str()));
      }
    }
    else if (m[2].matched)
    {
      const std::string body = m[2].str();
      const std::string name = std::regex_search(body, inner, nameTag) ? Trim(inner[1].str()) : std::string();
      if (open.empty() || open.back() != name)
      {
        problems.push_back("<filter-end> of '" + name + "' without a matching open <filter-start>");
      }
      else
      {
        open.pop_back();
      }
      double seconds = 0;
      if (!std::regex_search(body, inner, timeTag) || !ParseNumber(inner[1].str(), false, seconds) || seconds < 0)
      {
        problems.push_back("<filter-end> of '" + name + "' without a valid <filter-time>");
      }
    }
    else
    {
      const std::string text = m[3].matched ? m[3].str() : m[4].str();
      double            v = 0;
      if (!ParseNumber(text, false, v) || v < 0 || v > 1)
      {
        problems.push_back("progress '" + text + "' is not a fraction in [0, 1]");
      }
      else if (m[3].matched)
      {
        if (v < lastRunFraction)
        {
          problems.push_back("<filter-progress> goes back from " + std::to_string(lastRunFraction) + " to " + text);
        }
        lastRunFraction = std::max(lastRunFraction, v);
      }
    }
  }
  // Every opening tag must have been part of a complete match.
  std::size_t openings = 0;
  for (const char * t : { "<filter-start>", "<filter-end>", "<filter-progress>", "<filter-stage-progress>" })
  {
    for (auto i = output.find(t); i != std::string::npos; i = output.find(t, i + 1))
    {
      ++openings;
    }
  }
  if (openings != matched)
  {
    problems.push_back(std::to_string(openings - matched) + " progress tag(s) not closed");
  }
  for (const std::string & name : open)
  {
    problems.push_back("<filter-start> of '" + name + "' never ended");
  }
  if (stages)
  {
    *stages = starts;
  }
  return problems;
}

std::vector<std::string>
CheckReturnParameterFile(const ModuleXML & module, const std::string & content)
{
  std::vector<std::string> problems;
  std::set<std::string>    declared, seen;
  for (const ModuleParameter & p : module.Parameters)
  {
    if (p.IsReturnParameter())
    {
      declared.insert(p.Name);
    }
  }
  std::stringstream in(content);
  std::string       line;
  int               number = 0;
  while (std::getline(in, line))
  {
    ++number;
    if (Trim(line).empty())
    {
      continue;
    }
    const auto eq = line.find(" = ");
    if (eq == std::string::npos)
    {
      problems.push_back("return parameter line " + std::to_string(number) + " is not 'name = value': " + line);
      continue;
    }
    const std::string name = Trim(line.substr(0, eq));
    if (!declared.count(name))
    {
      problems.push_back("return parameter '" + name + "' is not declared as one");
    }
    seen.insert(name);
  }
  for (const std::string & name : declared)
  {
    if (!seen.count(name))
    {
      problems.push_back("return parameter '" + name + "' is missing");
    }
  }
  return problems;
}
} // namespace slicer
} // namespace cf
