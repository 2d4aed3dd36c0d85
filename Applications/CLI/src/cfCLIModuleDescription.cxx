#include "cfCLIModuleDescription.h"

#include "cfCLIUtilities.h"
#include "cfMacro.h"

#include <algorithm>
#include <map>
#include <set>
#include <sstream>

namespace cf
{
namespace cli
{
namespace
{
// Options that Run() itself defines (TCLAP adds -h/--help/--version and --ignore_rest).
const std::set<std::string> &
ReservedLongFlags()
{
  static const std::set<std::string> reserved{
    "help", "version", "xml", "echo", "quiet", "returnparameterfile", "processinformationaddress", "ignore_rest"
  };
  return reserved;
}

bool
ParseValueOfKind(const ParameterDescription & p, const std::string & text, std::vector<double> & numbers)
{
  if (!ParseNumbers(p.GetKind(), NumericPieces(p.GetKind(), text), numbers))
  {
    return false;
  }
  return !(p.GetKind() == ParameterKind::Point && numbers.size() != 3) &&
         !(p.GetKind() == ParameterKind::Region && numbers.size() != 6);
}
} // namespace

ModuleDescription::ModuleDescription(std::string executable)
  : m_Executable(std::move(executable))
{}

ModuleDescription &
ModuleDescription::Title(const std::string & title)
{
  m_Title = title;
  return *this;
}
ModuleDescription &
ModuleDescription::Category(const std::string & category)
{
  m_Category = category;
  return *this;
}
ModuleDescription &
ModuleDescription::Description(const std::string & description)
{
  m_Description = description;
  return *this;
}
ModuleDescription &
ModuleDescription::Version(const std::string & version)
{
  m_Version = version;
  return *this;
}
ModuleDescription &
ModuleDescription::DocumentationURL(const std::string & url)
{
  m_DocumentationURL = url;
  return *this;
}
ModuleDescription &
ModuleDescription::License(const std::string & license)
{
  m_License = license;
  return *this;
}
ModuleDescription &
ModuleDescription::Contributor(const std::string & contributor)
{
  m_Contributor = contributor;
  return *this;
}
ModuleDescription &
ModuleDescription::Acknowledgements(const std::string & acknowledgements)
{
  m_Acknowledgements = acknowledgements;
  return *this;
}

ModuleDescription &
ModuleDescription::Group(const std::string & label, const std::string & description, bool advanced)
{
  if (Trim(label).empty())
  {
    cfThrowMacro("parameter group " << m_Groups.size() << ": empty label");
  }
  m_Groups.push_back(GroupInfo{ label, description, advanced });
  m_OpenGroup = static_cast<int>(m_Groups.size()) - 1;
  return *this;
}

ParameterDescription &
ModuleDescription::Add(ParameterKind kind, const std::string & name, const std::string & label)
{
  if (FindParameter(name))
  {
    cfThrowMacro("parameter '" << name << "': declared twice");
  }
  if (m_OpenGroup < 0)
  {
    Group("Parameters");
  }
  m_Parameters.emplace_back(kind, name, label);
  m_Parameters.back().SetGroup(m_OpenGroup);
  return m_Parameters.back();
}

ParameterDescription &
ModuleDescription::AddReturn(ParameterKind kind, const std::string & name, const std::string & label)
{
  ParameterDescription & p = Add(kind, name, label).Output();
  if (m_ResultsGroup < 0)
  {
    m_Groups.push_back(GroupInfo{ "Results", "Values the run returns, shown here when it ends", false });
    m_ResultsGroup = static_cast<int>(m_Groups.size()) - 1;
  }
  p.SetGroup(m_ResultsGroup);
  return p;
}

ParameterDescription &
ModuleDescription::AddInteger(const std::string & name, const std::string & label)
{
  return Add(ParameterKind::Integer, name, label);
}
ParameterDescription &
ModuleDescription::AddFloat(const std::string & name, const std::string & label)
{
  return Add(ParameterKind::Float, name, label);
}
ParameterDescription &
ModuleDescription::AddDouble(const std::string & name, const std::string & label)
{
  return Add(ParameterKind::Double, name, label);
}
ParameterDescription &
ModuleDescription::AddBoolean(const std::string & name, const std::string & label)
{
  return Add(ParameterKind::Boolean, name, label).Default(false);
}
ParameterDescription &
ModuleDescription::AddString(const std::string & name, const std::string & label)
{
  return Add(ParameterKind::String, name, label);
}
ParameterDescription &
ModuleDescription::AddIntegerVector(const std::string & name, const std::string & label)
{
  return Add(ParameterKind::IntegerVector, name, label);
}
ParameterDescription &
ModuleDescription::AddFloatVector(const std::string & name, const std::string & label)
{
  return Add(ParameterKind::FloatVector, name, label);
}
ParameterDescription &
ModuleDescription::AddDoubleVector(const std::string & name, const std::string & label)
{
  return Add(ParameterKind::DoubleVector, name, label);
}
ParameterDescription &
ModuleDescription::AddStringVector(const std::string & name, const std::string & label)
{
  return Add(ParameterKind::StringVector, name, label);
}
ParameterDescription &
ModuleDescription::AddStringEnumeration(const std::string & name, const std::string & label,
                                        const std::vector<std::string> & elements)
{
  ParameterDescription & p = Add(ParameterKind::StringEnumeration, name, label);
  p.SetElements(elements);
  return p.Default(elements.front());
}
ParameterDescription &
ModuleDescription::AddIntegerEnumeration(const std::string & name, const std::string & label,
                                         const std::vector<int> & elements)
{
  ParameterDescription &   p = Add(ParameterKind::IntegerEnumeration, name, label);
  std::vector<std::string> e;
  for (const int v : elements)
  {
    e.push_back(std::to_string(v));
  }
  p.SetElements(e);
  return p.Default(e.front());
}
ParameterDescription &
ModuleDescription::AddDoubleEnumeration(const std::string & name, const std::string & label,
                                        const std::vector<double> & elements)
{
  ParameterDescription &   p = Add(ParameterKind::DoubleEnumeration, name, label);
  std::vector<std::string> e;
  for (const double v : elements)
  {
    e.push_back(FormatNumber(v));
  }
  p.SetElements(e);
  return p.Default(e.front());
}
ParameterDescription &
ModuleDescription::AddPoint(const std::string & name, const std::string & label)
{
  return Add(ParameterKind::Point, name, label);
}
ParameterDescription &
ModuleDescription::AddRegion(const std::string & name, const std::string & label)
{
  return Add(ParameterKind::Region, name, label);
}
ParameterDescription &
ModuleDescription::AddPointFile(const std::string & name, const std::string & label)
{
  return Add(ParameterKind::PointFile, name, label);
}
ParameterDescription &
ModuleDescription::AddFile(const std::string & name, const std::string & label)
{
  return Add(ParameterKind::File, name, label);
}
ParameterDescription &
ModuleDescription::AddDirectory(const std::string & name, const std::string & label)
{
  return Add(ParameterKind::Directory, name, label);
}
ParameterDescription &
ModuleDescription::AddImage(const std::string & name, const std::string & label)
{
  return Add(ParameterKind::Image, name, label);
}
ParameterDescription &
ModuleDescription::AddGeometry(const std::string & name, const std::string & label)
{
  return Add(ParameterKind::Geometry, name, label);
}
ParameterDescription &
ModuleDescription::AddTransform(const std::string & name, const std::string & label)
{
  return Add(ParameterKind::Transform, name, label);
}
ParameterDescription &
ModuleDescription::AddTable(const std::string & name, const std::string & label)
{
  return Add(ParameterKind::Table, name, label);
}

ParameterDescription &
ModuleDescription::AddReturnInteger(const std::string & name, const std::string & label)
{
  return AddReturn(ParameterKind::Integer, name, label);
}
ParameterDescription &
ModuleDescription::AddReturnDouble(const std::string & name, const std::string & label)
{
  return AddReturn(ParameterKind::Double, name, label);
}
ParameterDescription &
ModuleDescription::AddReturnBoolean(const std::string & name, const std::string & label)
{
  return AddReturn(ParameterKind::Boolean, name, label);
}
ParameterDescription &
ModuleDescription::AddReturnString(const std::string & name, const std::string & label)
{
  return AddReturn(ParameterKind::String, name, label);
}
ParameterDescription &
ModuleDescription::AddReturnDoubleVector(const std::string & name, const std::string & label)
{
  return AddReturn(ParameterKind::DoubleVector, name, label);
}

const ParameterDescription *
ModuleDescription::FindParameter(const std::string & name) const
{
  for (const ParameterDescription & p : m_Parameters)
  {
    if (p.GetName() == name)
    {
      return &p;
    }
  }
  return nullptr;
}

bool
ModuleDescription::HasReturnParameters() const
{
  return std::any_of(
    m_Parameters.begin(), m_Parameters.end(), [](const ParameterDescription & p) { return p.IsReturnParameter(); });
}

void
ModuleDescription::Validate() const
{
  if (m_Executable.empty() || m_Executable.find_first_of("./\\ \t") != std::string::npos)
  {
    // Slicer on Linux skips a module file whose name contains a dot.
    cfThrowMacro("executable name '" << m_Executable << "' must be non-empty without '.', '/' or blanks");
  }
  if (Trim(m_Title).empty())
  {
    cfThrowMacro("module title is empty (Slicer shows it in its module list)");
  }
  if (Trim(m_Category).empty())
  {
    cfThrowMacro("module category is empty (Slicer files the module under it)");
  }

  std::map<std::string, std::string> flags;     // "-f" / "--long" -> parameter
  std::map<int, std::string>         positions; // index -> parameter
  for (const ParameterDescription & p : m_Parameters)
  {
    const std::string & n = p.GetName();
    auto                claim = [&](const std::string & option) {
      const auto found = flags.find(option);
      if (found != flags.end() && found->second != n)
      {
        cfThrowMacro("parameter '" << n << "': option " << option << " is also used by '" << found->second << "'");
      }
      flags[option] = n;
    };
    if (!p.GetFlag().empty())
    {
      if (p.GetFlag() == "h")
      {
        cfThrowMacro("parameter '" << n << "': flag -h is reserved for --help");
      }
      claim("-" + p.GetFlag());
    }
    if (!p.GetLongFlag().empty())
    {
      if (ReservedLongFlags().count(p.GetLongFlag()))
      {
        cfThrowMacro("parameter '" << n << "': long flag --" << p.GetLongFlag() << " is reserved");
      }
      claim("--" + p.GetLongFlag());
    }
    else if (!p.GetFlag().empty())
    {
      // The parser also answers to --<name> for a parameter that has only a short flag.
      if (ReservedLongFlags().count(n))
      {
        cfThrowMacro("parameter '" << n << "': without a long flag its name is used as one, and --" << n
                                   << " is reserved");
      }
      claim("--" + n);
    }
    if (p.HasIndex())
    {
      if (positions.count(p.GetIndex()))
      {
        cfThrowMacro("parameter '" << n << "': index " << p.GetIndex() << " is also used by '"
                                   << positions[p.GetIndex()] << "'");
      }
      positions[p.GetIndex()] = n;
      if (p.IsMultiple())
      {
        cfThrowMacro("parameter '" << n << "': a positional parameter cannot be multiple");
      }
    }
    if (!p.HasFlag() && !p.HasIndex())
    {
      if (!p.IsOutput())
      {
        cfThrowMacro("parameter '" << n << "': an input needs a Flag(), LongFlag() or Index()");
      }
      if (p.IsPath() || p.GetKind() == ParameterKind::Point || p.GetKind() == ParameterKind::Region)
      {
        cfThrowMacro("parameter '" << n << "': a " << p.GetTag()
                                   << " output needs a flag or index (return parameters are values, not files)");
      }
    }
    if (p.IsReturnParameter() && m_Groups[p.GetGroup()].Advanced)
    {
      cfThrowMacro("parameter '" << n << "': a return value in an advanced group stays hidden in Slicer's panel");
    }
    if (p.IsOutput() && p.IsMultiple())
    {
      cfThrowMacro("parameter '" << n << "': an output cannot be multiple");
    }
    if (p.IsOutput() && p.GetKind() == ParameterKind::Boolean && p.HasFlag())
    {
      cfThrowMacro("parameter '" << n << "': a boolean output must be a return parameter (no flag)");
    }
    if (p.IsEnumeration() && p.GetElements().empty())
    {
      cfThrowMacro("parameter '" << n << "': an enumeration without elements");
    }
    if (!p.GetReference().empty() && !FindParameter(p.GetReference()))
    {
      cfThrowMacro("parameter '" << n << "': reference '" << p.GetReference() << "' is not a parameter");
    }
    if (p.HasDefault() && !p.GetDefault().empty())
    {
      std::vector<double> numbers;
      if (!ParseValueOfKind(p, p.GetDefault(), numbers))
      {
        cfThrowMacro("parameter '" << n << "': default '" << p.GetDefault() << "' is not a valid " << p.GetTag());
      }
      if (p.IsEnumeration())
      {
        const auto & e = p.GetElements();
        if (std::find(e.begin(), e.end(), p.GetDefault()) == e.end())
        {
          cfThrowMacro("parameter '" << n << "': default '" << p.GetDefault() << "' is not one of its elements");
        }
      }
      if (p.HasConstraints())
      {
        for (const double v : numbers)
        {
          if (v < p.GetMinimum() || v > p.GetMaximum())
          {
            cfThrowMacro("parameter '" << n << "': default " << FormatNumber(v) << " is outside its constraints ["
                                       << FormatNumber(p.GetMinimum()) << ", " << FormatNumber(p.GetMaximum()) << "]");
          }
        }
      }
    }
  }
  int expected = 0;
  for (const auto & position : positions)
  {
    if (position.first != expected)
    {
      cfThrowMacro("parameter '" << position.second << "': index " << position.first << " leaves index " << expected
                                 << " unused (indices must be 0, 1, 2, ...)");
    }
    ++expected;
  }
}

std::string
ModuleDescription::ToXML() const
{
  std::ostringstream x;
  auto               element = [&x](const char * indent, const char * tag, const std::string & text) {
    x << indent << '<' << tag << '>' << XMLEscape(text) << "</" << tag << ">\n";
  };
  x << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<executable>\n";
  element("  ", "category", m_Category);
  element("  ", "title", m_Title);
  element("  ", "description", m_Description);
  element("  ", "version", m_Version);
  if (!m_DocumentationURL.empty())
  {
    element("  ", "documentation-url", m_DocumentationURL);
  }
  if (!m_License.empty())
  {
    element("  ", "license", m_License);
  }
  if (!m_Contributor.empty())
  {
    element("  ", "contributor", m_Contributor);
  }
  if (!m_Acknowledgements.empty())
  {
    element("  ", "acknowledgements", m_Acknowledgements);
  }
  std::vector<std::size_t> order;
  for (std::size_t g = 0; g < m_Groups.size(); ++g)
  {
    const bool used = std::any_of(m_Parameters.begin(), m_Parameters.end(), [g](const ParameterDescription & p) {
      return p.GetGroup() == static_cast<int>(g);
    });
    if (used && static_cast<int>(g) != m_ResultsGroup)
    {
      order.push_back(g);
    }
  }
  if (m_ResultsGroup >= 0)
  {
    order.push_back(static_cast<std::size_t>(m_ResultsGroup));
  }
  for (const std::size_t g : order)
  {
    // Slicer reads `advanced` only when it is the group's sole attribute, so nothing else goes there.
    x << "  <parameters" << (m_Groups[g].Advanced ? " advanced=\"true\"" : "") << ">\n";
    element("    ", "label", m_Groups[g].Label);
    element("    ", "description", m_Groups[g].Description);
    for (const ParameterDescription & p : m_Parameters)
    {
      if (p.GetGroup() != static_cast<int>(g))
      {
        continue;
      }
      x << "    <" << p.GetTag();
      auto attribute = [&x](const char * name, const std::string & value) {
        if (!value.empty())
        {
          x << ' ' << name << "=\"" << XMLEscape(value) << '"';
        }
      };
      if (p.IsMultiple())
      {
        attribute("multiple", "true");
      }
      if (p.IsHidden())
      {
        attribute("hidden", "true");
      }
      attribute("type", p.GetType());
      attribute("reference", p.GetReference());
      attribute("fileExtensions", p.GetFileExtensions());
      attribute("coordinateSystem", p.GetCoordinateSystem());
      x << ">\n";
      element("      ", "name", p.GetName());
      if (!p.GetFlag().empty())
      {
        element("      ", "flag", p.GetFlag());
      }
      if (!p.GetLongFlag().empty())
      {
        element("      ", "longflag", p.GetLongFlag());
      }
      if (p.HasIndex())
      {
        element("      ", "index", std::to_string(p.GetIndex()));
      }
      element("      ", "label", p.GetLabel());
      element("      ", "description", p.GetDescription().empty() ? p.GetLabel() : p.GetDescription());
      if (p.IsOutput() || p.IsPath())
      {
        element("      ", "channel", p.IsOutput() ? "output" : "input");
      }
      if (p.HasDefault())
      {
        element("      ", "default", p.GetDefault());
      }
      for (const std::string & e : p.GetElements())
      {
        element("      ", "element", e);
      }
      if (p.HasConstraints())
      {
        x << "      <constraints>\n";
        element("        ", "minimum", FormatNumber(p.GetMinimum()));
        element("        ", "maximum", FormatNumber(p.GetMaximum()));
        element("        ", "step", FormatNumber(p.GetStep()));
        x << "      </constraints>\n";
      }
      x << "    </" << p.GetTag() << ">\n";
    }
    x << "  </parameters>\n";
  }
  x << "</executable>\n";
  return x.str();
}
} // namespace cli
} // namespace cf
