#include "cfCLIParameterDescription.h"

#include "cfCLIUtilities.h"
#include "cfMacro.h"

#include <algorithm>
#include <cmath>

// Declaration mistakes name the parameter; ModuleDescription prefixes the executable.
#define cfParameterFailMacro(x) cfThrowMacro("parameter '" << m_Name << "': " << x)

namespace cf
{
namespace cli
{
const char *
ParameterKindToTag(ParameterKind kind)
{
  switch (kind)
  {
    case ParameterKind::Integer:
      return "integer";
    case ParameterKind::Float:
      return "float";
    case ParameterKind::Double:
      return "double";
    case ParameterKind::Boolean:
      return "boolean";
    case ParameterKind::String:
      return "string";
    case ParameterKind::IntegerVector:
      return "integer-vector";
    case ParameterKind::FloatVector:
      return "float-vector";
    case ParameterKind::DoubleVector:
      return "double-vector";
    case ParameterKind::StringVector:
      return "string-vector";
    case ParameterKind::IntegerEnumeration:
      return "integer-enumeration";
    case ParameterKind::FloatEnumeration:
      return "float-enumeration";
    case ParameterKind::DoubleEnumeration:
      return "double-enumeration";
    case ParameterKind::StringEnumeration:
      return "string-enumeration";
    case ParameterKind::Point:
      return "point";
    case ParameterKind::PointFile:
      return "pointfile";
    case ParameterKind::Region:
      return "region";
    case ParameterKind::File:
      return "file";
    case ParameterKind::Directory:
      return "directory";
    case ParameterKind::Image:
      return "image";
    case ParameterKind::Geometry:
      return "geometry";
    case ParameterKind::Transform:
      return "transform";
    case ParameterKind::Table:
      return "table";
  }
  return "unknown";
}

bool
IsCIdentifier(const std::string & s)
{
  if (s.empty())
  {
    return false;
  }
  auto alpha = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; };
  auto digit = [](char c) { return c >= '0' && c <= '9'; };
  if (!alpha(s[0]))
  {
    return false;
  }
  return std::all_of(s.begin(), s.end(), [&](char c) { return alpha(c) || digit(c); });
}

ParameterDescription::ParameterDescription(ParameterKind kind, std::string name, std::string label)
  : m_Kind(kind)
  , m_Name(std::move(name))
  , m_Label(std::move(label))
{
  if (!IsCIdentifier(m_Name))
  {
    cfParameterFailMacro("the name is not a C identifier (letters, digits, underscores; not starting with a digit)");
  }
  if (m_Kind == ParameterKind::Geometry)
  {
    m_Type = "model";
  }
  if (m_Kind == ParameterKind::Point || m_Kind == ParameterKind::PointFile || m_Kind == ParameterKind::Region)
  {
    // CranioFace works in LPS; saying so makes Slicer convert the points it passes (it assumes RAS otherwise).
    m_CoordinateSystem = "lps";
  }
}

ParameterDescription &
ParameterDescription::Flag(const std::string & flag)
{
  std::string f = flag;
  if (!f.empty() && f[0] == '-')
  {
    f.erase(0, 1);
  }
  if (f.size() != 1)
  {
    cfParameterFailMacro("flag '" << flag << "' must be one character");
  }
  const char c = f[0];
  if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9')))
  {
    cfParameterFailMacro("flag '" << flag << "' must be a letter or digit");
  }
  if (HasIndex())
  {
    cfParameterFailMacro("a flag cannot be combined with an index");
  }
  m_Flag = f;
  return *this;
}

ParameterDescription &
ParameterDescription::LongFlag(const std::string & longFlag)
{
  std::string f = longFlag;
  while (!f.empty() && f[0] == '-')
  {
    f.erase(0, 1);
  }
  if (!IsCIdentifier(f))
  {
    cfParameterFailMacro("long flag '" << longFlag << "' is not a C identifier");
  }
  if (HasIndex())
  {
    cfParameterFailMacro("a long flag cannot be combined with an index");
  }
  m_LongFlag = f;
  return *this;
}

ParameterDescription &
ParameterDescription::Index(int index)
{
  if (index < 0)
  {
    cfParameterFailMacro("index " << index << " is negative");
  }
  if (HasFlag())
  {
    cfParameterFailMacro("an index cannot be combined with a flag or long flag");
  }
  if (m_Kind == ParameterKind::Boolean)
  {
    cfParameterFailMacro("a boolean cannot be positional (Slicer passes it as a bare flag)");
  }
  m_Index = index;
  return *this;
}

ParameterDescription &
ParameterDescription::Description(const std::string & description)
{
  m_Description = description;
  return *this;
}

ParameterDescription &
ParameterDescription::Default(const std::string & value)
{
  if (m_Kind == ParameterKind::Boolean && value != "false" && value != "true")
  {
    cfParameterFailMacro("boolean default '" << value << "' is not true or false");
  }
  if (m_Kind == ParameterKind::Boolean && value == "true")
  {
    cfParameterFailMacro("a boolean's default must be false: Slicer passes only the bare flag, so true could never be "
                         "switched off");
  }
  m_Default = value;
  m_HasDefault = true;
  return *this;
}

ParameterDescription &
ParameterDescription::Default(const char * value)
{
  return Default(std::string(value));
}

ParameterDescription &
ParameterDescription::Default(double value)
{
  if (!IsNumeric())
  {
    cfParameterFailMacro("a numeric default for a " << GetTag());
  }
  if (m_Kind == ParameterKind::Integer || m_Kind == ParameterKind::IntegerVector ||
      m_Kind == ParameterKind::IntegerEnumeration)
  {
    if (value != static_cast<double>(static_cast<long long>(value)))
    {
      cfParameterFailMacro("default " << FormatNumber(value) << " is not an integer");
    }
  }
  return Default(FormatNumber(value));
}

ParameterDescription &
ParameterDescription::Default(int value)
{
  return Default(static_cast<long long>(value));
}

ParameterDescription &
ParameterDescription::Default(long long value)
{
  if (!IsNumeric())
  {
    cfParameterFailMacro("a numeric default for a " << GetTag());
  }
  return Default(std::to_string(value));
}

ParameterDescription &
ParameterDescription::Default(bool value)
{
  if (m_Kind != ParameterKind::Boolean)
  {
    cfParameterFailMacro("a boolean default for a " << GetTag());
  }
  return Default(std::string(value ? "true" : "false"));
}

ParameterDescription &
ParameterDescription::Default(const std::vector<double> & values)
{
  if (!IsVector() && m_Kind != ParameterKind::Point && m_Kind != ParameterKind::Region)
  {
    cfParameterFailMacro("a vector default for a " << GetTag());
  }
  std::string s;
  for (std::size_t i = 0; i < values.size(); ++i)
  {
    s += (i ? "," : "") + FormatNumber(values[i]);
  }
  return Default(s);
}

ParameterDescription &
ParameterDescription::Default(const std::vector<int> & values)
{
  return Default(std::vector<double>(values.begin(), values.end()));
}

ParameterDescription &
ParameterDescription::Constraints(double minimum, double maximum, double step)
{
  if (!IsNumeric() || IsEnumeration())
  {
    cfParameterFailMacro("constraints on a " << GetTag());
  }
  if (!(minimum <= maximum))
  {
    cfParameterFailMacro("constraints minimum " << FormatNumber(minimum) << " is above maximum "
                                                << FormatNumber(maximum));
  }
  if (!(step > 0))
  {
    cfParameterFailMacro("constraints step " << FormatNumber(step) << " is not positive");
  }
  if (m_Kind == ParameterKind::Integer || m_Kind == ParameterKind::IntegerVector)
  {
    // Slicer reads an integer's constraints with QString::toInt: a fraction would become 0.
    for (const double v : { minimum, maximum, step })
    {
      if (v != std::trunc(v))
      {
        cfParameterFailMacro("constraint " << FormatNumber(v) << " of an integer is not a whole number");
      }
    }
  }
  m_HasConstraints = true;
  m_Minimum = minimum;
  m_Maximum = maximum;
  m_Step = step;
  return *this;
}

ParameterDescription &
ParameterDescription::Input()
{
  m_Output = false;
  return *this;
}

ParameterDescription &
ParameterDescription::Output()
{
  m_Output = true;
  return *this;
}

ParameterDescription &
ParameterDescription::FileExtensions(const std::string & extensions)
{
  switch (m_Kind)
  {
    case ParameterKind::File:
    case ParameterKind::Image:
    case ParameterKind::Geometry:
    case ParameterKind::Transform:
    case ParameterKind::Table:
    case ParameterKind::PointFile:
      break;
    default:
      cfParameterFailMacro("fileExtensions on a " << GetTag()
                                                  << " (Slicer allows it on file, image, geometry, transform, table, "
                                                  << "pointfile)");
  }
  for (const std::string & e : Split(extensions, ','))
  {
    if (e.size() < 2 || e[0] != '.')
    {
      cfParameterFailMacro("file extension '" << e << "' in '" << extensions << "' does not start with '.'");
    }
  }
  m_FileExtensions = extensions;
  return *this;
}

ParameterDescription &
ParameterDescription::Type(const std::string & type)
{
  std::vector<std::string> allowed;
  switch (m_Kind)
  {
    case ParameterKind::Image:
      allowed = { "any", "scalar", "label", "tensor", "diffusion-weighted", "vector" };
      break;
    case ParameterKind::Geometry:
      allowed = { "model", "fiberbundle" };
      break;
    case ParameterKind::Transform:
      allowed = { "linear", "nonlinear", "bspline" };
      break;
    case ParameterKind::Table:
      allowed = { "color" };
      break;
    default:
      cfParameterFailMacro("type attribute on a " << GetTag());
  }
  if (std::find(allowed.begin(), allowed.end(), type) == allowed.end())
  {
    cfParameterFailMacro("type '" << type << "' is not one Slicer accepts for a " << GetTag() << " ("
                                  << Join(allowed, ", ") << ")");
  }
  m_Type = type;
  return *this;
}

ParameterDescription &
ParameterDescription::Reference(const std::string & parameterName)
{
  if (m_Kind != ParameterKind::Image && m_Kind != ParameterKind::Transform && m_Kind != ParameterKind::Table)
  {
    cfParameterFailMacro("reference attribute on a " << GetTag() << " (Slicer allows it on image, transform, table)");
  }
  if (!IsCIdentifier(parameterName))
  {
    cfParameterFailMacro("reference '" << parameterName << "' is not a parameter name");
  }
  m_Reference = parameterName;
  return *this;
}

ParameterDescription &
ParameterDescription::Multiple()
{
  if (m_Kind == ParameterKind::Boolean || IsEnumeration() || IsVector())
  {
    cfParameterFailMacro("multiple on a " << GetTag());
  }
  m_Multiple = true;
  return *this;
}

ParameterDescription &
ParameterDescription::Hidden()
{
  if (m_Kind != ParameterKind::Boolean && !IsEnumeration() && m_Kind != ParameterKind::Image &&
      m_Kind != ParameterKind::Table)
  {
    cfParameterFailMacro("hidden on a " << GetTag() << " (Slicer allows it on boolean, enumerations, image, table)");
  }
  m_Hidden = true;
  return *this;
}

ParameterDescription &
ParameterDescription::CoordinateSystem(const std::string & system)
{
  if (m_Kind != ParameterKind::Point && m_Kind != ParameterKind::PointFile && m_Kind != ParameterKind::Region)
  {
    cfParameterFailMacro("coordinateSystem on a " << GetTag());
  }
  if (system != "lps" && system != "ras" && system != "ijk")
  {
    cfParameterFailMacro("coordinate system '" << system << "' is not lps, ras or ijk");
  }
  m_CoordinateSystem = system;
  return *this;
}

void
ParameterDescription::SetElements(std::vector<std::string> elements)
{
  if (!IsEnumeration())
  {
    cfParameterFailMacro("elements on a " << GetTag());
  }
  if (elements.empty())
  {
    cfParameterFailMacro("an enumeration needs at least one element");
  }
  for (std::size_t i = 0; i < elements.size(); ++i)
  {
    if (elements[i].empty())
    {
      cfParameterFailMacro("enumeration element " << i << " is empty");
    }
    if (std::find(elements.begin(), elements.begin() + i, elements[i]) != elements.begin() + i)
    {
      cfParameterFailMacro("enumeration element '" << elements[i] << "' is listed twice");
    }
  }
  m_Elements = std::move(elements);
}

bool
ParameterDescription::IsPath() const
{
  switch (m_Kind)
  {
    case ParameterKind::PointFile:
    case ParameterKind::File:
    case ParameterKind::Directory:
    case ParameterKind::Image:
    case ParameterKind::Geometry:
    case ParameterKind::Transform:
    case ParameterKind::Table:
      return true;
    default:
      return false;
  }
}

bool
ParameterDescription::IsNumeric() const
{
  switch (m_Kind)
  {
    case ParameterKind::Integer:
    case ParameterKind::Float:
    case ParameterKind::Double:
    case ParameterKind::IntegerVector:
    case ParameterKind::FloatVector:
    case ParameterKind::DoubleVector:
    case ParameterKind::IntegerEnumeration:
    case ParameterKind::FloatEnumeration:
    case ParameterKind::DoubleEnumeration:
      return true;
    default:
      return false;
  }
}

bool
ParameterDescription::IsEnumeration() const
{
  return m_Kind == ParameterKind::IntegerEnumeration || m_Kind == ParameterKind::FloatEnumeration ||
         m_Kind == ParameterKind::DoubleEnumeration || m_Kind == ParameterKind::StringEnumeration;
}

bool
ParameterDescription::IsVector() const
{
  return m_Kind == ParameterKind::IntegerVector || m_Kind == ParameterKind::FloatVector ||
         m_Kind == ParameterKind::DoubleVector || m_Kind == ParameterKind::StringVector;
}

std::string
ParameterDescription::GetDisplayName() const
{
  if (!m_LongFlag.empty())
  {
    return "--" + m_LongFlag;
  }
  if (!m_Flag.empty())
  {
    return "-" + m_Flag;
  }
  return m_Name;
}
} // namespace cli
} // namespace cf
