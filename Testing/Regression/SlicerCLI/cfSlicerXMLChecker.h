#ifndef cfSlicerXMLChecker_h
#define cfSlicerXMLChecker_h

#include <string>
#include <vector>

namespace cf
{
namespace slicer
{
/** One parameter of a module description as Slicer's parser sees it. */
struct ModuleParameter
{
  std::string              Tag; ///< "integer", "geometry", ...
  std::string              Name;
  std::string              Flag;
  std::string              LongFlag;
  std::string              Index;
  std::string              Channel;
  std::string              Default;
  std::string              Label;
  std::string              Description;
  std::string              Type;
  std::string              FileExtensions;
  std::string              Minimum, Maximum, Step; ///< constraints, empty when none
  std::vector<std::string> Elements;
  bool                     Multiple{ false };
  int                      Group{ -1 }; ///< index into ModuleXML::Groups
  int                      Line{ 0 };

  bool
  IsReturnParameter() const
  {
    return Channel == "output" && Flag.empty() && LongFlag.empty() && Index.empty();
  }
};

struct ModuleGroup
{
  std::string Label;
  std::string Description;
  bool        Advanced{ false };
};

struct ModuleXML
{
  std::string                  Title;
  std::string                  Category;
  std::string                  Description;
  std::vector<ModuleGroup>     Groups;
  std::vector<ModuleParameter> Parameters;
};

/** \brief Checks a 3D Slicer CLI module description against the rules of Slicer's ModuleDescriptionParser
 * (SlicerExecutionModel), made order-independent and stricter where Slicer would misbehave later instead of
 * failing at once.
 *
 * Returns one message per violation, "line N: <problem>", empty when the description is valid: malformed XML;
 * root not <executable>; <parameters> not directly in <executable>; a parameter element outside <parameters>;
 * unknown elements or attributes (per element, as Slicer's parser accepts them); missing title or category; a
 * group without label; a name or long flag that is not a C identifier; a flag longer than one character; index
 * together with flag/longflag; a channel other than input/output; an unknown image/geometry/transform/table
 * type; an enumeration without elements or with a default not among them; a numeric default that is not a
 * number or lies outside its constraints (or minimum > maximum); duplicate names, flags or long flags; indices
 * not 0..n-1; an input without flag or index; a file-like output without flag or index (return parameters are
 * outputs without flag and index, and must be values); an integer default, minimum, maximum or step that is not
 * written as an integer (Slicer's panel reads integer constraints with QString::toInt: "1e+05" gives 0); a
 * return parameter in an advanced group (collapsed in Slicer's panel, so the result is hidden).
 * When `module` is given it receives the parameters, for building a Slicer-style command line.
 * \ingroup CranioFaceTesting */
std::vector<std::string>
CheckModuleDescription(const std::string & xml, ModuleXML * module = nullptr);

/** Builds the arguments Slicer passes (without the program name) from `name=value` assignments: flagged
 * parameters as `--longflag value` (or `-f value`) in the order of the XML, booleans as the bare flag when
 * "true", `--returnparameterfile FILE` when `returnParameterFile` is not empty, then positional values in
 * index order. Throws std::runtime_error on an unknown name, a missing positional value, or an assignment to a
 * return parameter. */
std::vector<std::string>
SlicerCommandLine(const ModuleXML & module, const std::vector<std::string> & assignments,
                  const std::string & returnParameterFile);

/** Checks Slicer's progress tags in a CLI's stdout: every <filter-start> has a <filter-name> and is closed by a
 * <filter-end> of the same name, every <filter-progress>/<filter-stage-progress> is a number in [0, 1].
 * Returns one message per problem. `stages` receives the number of filter-start tags. */
std::vector<std::string>
CheckProgressTags(const std::string & output, int * stages = nullptr);

/** Checks a return parameter file: every line `name = value` with a declared return parameter; every declared
 * return parameter present. */
std::vector<std::string>
CheckReturnParameterFile(const ModuleXML & module, const std::string & content);
} // namespace slicer
} // namespace cf

#endif
