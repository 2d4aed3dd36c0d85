#ifndef cfCLIParameterDescription_h
#define cfCLIParameterDescription_h

#include <string>
#include <vector>

namespace cf
{
namespace cli
{
/** The parameter elements of a Slicer module description; the XML tag is ParameterKindToTag(kind). */
enum class ParameterKind
{
  Integer,
  Float,
  Double,
  Boolean,
  String,
  IntegerVector,
  FloatVector,
  DoubleVector,
  StringVector,
  IntegerEnumeration,
  FloatEnumeration,
  DoubleEnumeration,
  StringEnumeration,
  Point,
  PointFile,
  Region,
  File,
  Directory,
  Image,
  Geometry,
  Transform,
  Table
};

/** The XML element name of a kind: "integer", "double-vector", "string-enumeration", "geometry", ... */
const char *
ParameterKindToTag(ParameterKind kind);

/** \class ParameterDescription
 * \brief One parameter of a CLI: the single declaration from which both the command-line parser and the
 * Slicer module XML are made.
 *
 * Created by ModuleDescription::AddXxx(); the setters return *this so that a declaration reads as one
 * statement:
 *   m.AddDouble("boneThreshold", "Bone threshold (HU)").LongFlag("boneThreshold")
 *     .Default(filter->GetBoneThreshold()).Constraints(-2000, 5000, 10);
 * Mistakes that Slicer's parser would reject (a flag of two letters, an index on a flagged parameter, ...)
 * throw itk::ExceptionObject at once, so a CLI with a broken declaration fails on its first run (and its
 * --xml test) rather than in Slicer. Checks that need the whole module (unique names and flags, defaults
 * within constraints) are in ModuleDescription::Validate().
 *
 * A plain value type, not an itk::Object: it is built once at startup and never part of a pipeline.
 * \ingroup CranioFaceCLI
 */
class ParameterDescription
{
public:
  ParameterDescription(ParameterKind kind, std::string name, std::string label);

  /** Short flag, one character without the dash ("t" for -t). */
  ParameterDescription &
  Flag(const std::string & flag);
  /** Long flag without the dashes ("boneThreshold" for --boneThreshold); letters, digits, underscores. */
  ParameterDescription &
  LongFlag(const std::string & longFlag);
  /** Position among the positional arguments (0, 1, ...); not together with a flag. Positional parameters
   * are required on the command line. */
  ParameterDescription &
  Index(int index);
  /** Longer help text (the label is the short one given to AddXxx). */
  ParameterDescription &
  Description(const std::string & description);

  /** Default value. Numbers are written in the shortest form that reads back exactly. */
  ParameterDescription &
  Default(const std::string & value);
  ParameterDescription &
  Default(const char * value);
  ParameterDescription &
  Default(double value);
  ParameterDescription &
  Default(int value);
  ParameterDescription &
  Default(long long value);
  ParameterDescription &
  Default(bool value);
  ParameterDescription &
  Default(const std::vector<double> & values);
  ParameterDescription &
  Default(const std::vector<int> & values);

  /** Slider range of a number. Also enforced when parsing: a value outside [minimum, maximum] is an error. */
  ParameterDescription &
  Constraints(double minimum, double maximum, double step);

  /** Channel of a file-like or return parameter; input is the default. */
  ParameterDescription &
  Input();
  ParameterDescription &
  Output();

  /** Accepted extensions, e.g. ".vtk,.vtp,.stl"; the first is what Slicer uses for its temporary files. Run() rejects
   * a file path (input or output) that ends in none of them, case aside, before the body runs. */
  ParameterDescription &
  FileExtensions(const std::string & extensions);
  /** The `type` attribute: image "scalar|label|tensor|diffusion-weighted|vector|any" (default scalar),
   * geometry "model|fiberbundle" (default model), transform "linear|nonlinear|bspline". */
  ParameterDescription &
  Type(const std::string & type);
  /** `reference` attribute of image/transform/table outputs: the input they derive from. */
  ParameterDescription &
  Reference(const std::string & parameterName);
  /** The flag may be repeated; each occurrence adds a value (e.g. several --seed x,y,z points). */
  ParameterDescription &
  Multiple();
  /** Not shown in Slicer's GUI (only where Slicer allows the attribute: boolean, enumerations, image,
   * table). */
  ParameterDescription &
  Hidden();
  /** Coordinate system of point/pointfile/region values: "lps" (the default, CranioFace's space), "ras",
   * "ijk". Slicer converts the points it passes into this system. */
  ParameterDescription &
  CoordinateSystem(const std::string & system);

  // Read access, used by the parser, the XML writer and tests.
  ParameterKind
  GetKind() const
  {
    return m_Kind;
  }
  const char *
  GetTag() const
  {
    return ParameterKindToTag(m_Kind);
  }
  const std::string &
  GetName() const
  {
    return m_Name;
  }
  const std::string &
  GetLabel() const
  {
    return m_Label;
  }
  const std::string &
  GetDescription() const
  {
    return m_Description;
  }
  const std::string &
  GetFlag() const
  {
    return m_Flag;
  }
  const std::string &
  GetLongFlag() const
  {
    return m_LongFlag;
  }
  int
  GetIndex() const
  {
    return m_Index;
  }
  bool
  HasIndex() const
  {
    return m_Index >= 0;
  }
  bool
  HasFlag() const
  {
    return !m_Flag.empty() || !m_LongFlag.empty();
  }
  const std::string &
  GetDefault() const
  {
    return m_Default;
  }
  bool
  HasDefault() const
  {
    return m_HasDefault;
  }
  bool
  HasConstraints() const
  {
    return m_HasConstraints;
  }
  double
  GetMinimum() const
  {
    return m_Minimum;
  }
  double
  GetMaximum() const
  {
    return m_Maximum;
  }
  double
  GetStep() const
  {
    return m_Step;
  }
  bool
  IsOutput() const
  {
    return m_Output;
  }
  const std::string &
  GetFileExtensions() const
  {
    return m_FileExtensions;
  }
  const std::string &
  GetType() const
  {
    return m_Type;
  }
  const std::string &
  GetReference() const
  {
    return m_Reference;
  }
  bool
  IsMultiple() const
  {
    return m_Multiple;
  }
  bool
  IsHidden() const
  {
    return m_Hidden;
  }
  const std::string &
  GetCoordinateSystem() const
  {
    return m_CoordinateSystem;
  }
  const std::vector<std::string> &
  GetElements() const
  {
    return m_Elements;
  }
  void
  SetElements(std::vector<std::string> elements);
  int
  GetGroup() const
  {
    return m_Group;
  }
  void
  SetGroup(int group)
  {
    m_Group = group;
  }

  /** An output without flag and index: its value is written to --returnparameterfile. */
  bool
  IsReturnParameter() const
  {
    return m_Output && !HasFlag() && !HasIndex();
  }
  /** image, geometry, transform, table, file, directory, pointfile: the value is a path. */
  bool
  IsPath() const;
  /** integer/float/double (and their enumerations and vectors). */
  bool
  IsNumeric() const;
  bool
  IsEnumeration() const;
  bool
  IsVector() const;
  /** The option as typed on a command line: "--longflag", or "-f", or the name for a positional one. */
  std::string
  GetDisplayName() const;

private:
  ParameterKind            m_Kind;
  std::string              m_Name;
  std::string              m_Label;
  std::string              m_Description;
  std::string              m_Flag;
  std::string              m_LongFlag;
  int                      m_Index{ -1 };
  std::string              m_Default;
  bool                     m_HasDefault{ false };
  bool                     m_HasConstraints{ false };
  double                   m_Minimum{ 0.0 };
  double                   m_Maximum{ 0.0 };
  double                   m_Step{ 0.0 };
  bool                     m_Output{ false };
  std::string              m_FileExtensions;
  std::string              m_Type;
  std::string              m_Reference;
  bool                     m_Multiple{ false };
  bool                     m_Hidden{ false };
  std::string              m_CoordinateSystem;
  std::vector<std::string> m_Elements;
  int                      m_Group{ 0 };
};

/** True when `s` is a C identifier ([A-Za-z_][A-Za-z0-9_]*), the rule Slicer applies to names and long
 * flags. */
bool
IsCIdentifier(const std::string & s);
} // namespace cli
} // namespace cf

#endif
