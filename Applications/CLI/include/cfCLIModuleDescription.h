#ifndef cfCLIModuleDescription_h
#define cfCLIModuleDescription_h

#include "cfCLIParameterDescription.h"

#include <deque>
#include <string>
#include <vector>

namespace cf
{
namespace cli
{
/** \class ModuleDescription
 * \brief The one declaration of a CLI: its Slicer module XML (ToXML()) and its command-line parser (Run())
 * are both made from it, so there is no second copy to keep in step.
 *
 *   cf::cli::ModuleDescription m("CraniofacialSurfaces");     // executable name
 *   m.Title("Craniofacial Surfaces").Category("CranioFace").Description("...").Version("0.1.0");
 *   m.Group("Input/Output", "Volumes and meshes");
 *   m.AddImage("inputVolume", "Input CT volume").Index(0);
 *   m.AddGeometry("craniumMesh", "Cranium").LongFlag("cranium").Output().FileExtensions(".vtk,.vtp");
 *   m.AddReturnInteger("craniumVertexCount", "Vertices of the cranium");
 *
 * Parameters belong to the group declared last (a group "Parameters" is created when none was).
 * References returned by AddXxx() stay valid for the life of the description.
 * \ingroup CranioFaceCLI
 */
class ModuleDescription
{
public:
  /** `executable` is the program's file name, which Slicer shows nowhere but which must contain no '.'. */
  explicit ModuleDescription(std::string executable);

  ModuleDescription &
  Title(const std::string & title);
  /** Slicer menu; dots make sub-menus ("CranioFace.Surfaces"). */
  ModuleDescription &
  Category(const std::string & category);
  ModuleDescription &
  Description(const std::string & description);
  ModuleDescription &
  Version(const std::string & version);
  ModuleDescription &
  DocumentationURL(const std::string & url);
  ModuleDescription &
  License(const std::string & license);
  ModuleDescription &
  Contributor(const std::string & contributor);
  ModuleDescription &
  Acknowledgements(const std::string & acknowledgements);

  /** Starts a parameter group (<parameters>); `advanced` groups are collapsed in Slicer. */
  ModuleDescription &
  Group(const std::string & label, const std::string & description = "", bool advanced = false);

  ParameterDescription &
  AddInteger(const std::string & name, const std::string & label);
  ParameterDescription &
  AddFloat(const std::string & name, const std::string & label);
  ParameterDescription &
  AddDouble(const std::string & name, const std::string & label);
  /** A bare flag: present = true. The default must stay false (Slicer passes only the flag, so a true
   * default could never be switched off). */
  ParameterDescription &
  AddBoolean(const std::string & name, const std::string & label);
  ParameterDescription &
  AddString(const std::string & name, const std::string & label);
  /** Comma-separated values on the command line ("1,2,3"). */
  ParameterDescription &
  AddIntegerVector(const std::string & name, const std::string & label);
  ParameterDescription &
  AddFloatVector(const std::string & name, const std::string & label);
  ParameterDescription &
  AddDoubleVector(const std::string & name, const std::string & label);
  ParameterDescription &
  AddStringVector(const std::string & name, const std::string & label);
  /** The default is the first element unless Default() says otherwise. */
  ParameterDescription &
  AddStringEnumeration(const std::string & name, const std::string & label, const std::vector<std::string> & elements);
  ParameterDescription &
  AddIntegerEnumeration(const std::string & name, const std::string & label, const std::vector<int> & elements);
  ParameterDescription &
  AddDoubleEnumeration(const std::string & name, const std::string & label, const std::vector<double> & elements);
  /** "x,y,z" in LPS millimetres (CoordinateSystem() to change); Multiple() for a repeated flag. */
  ParameterDescription &
  AddPoint(const std::string & name, const std::string & label);
  /** "x,y,z,rx,ry,rz": centre and radii of a box. */
  ParameterDescription &
  AddRegion(const std::string & name, const std::string & label);
  /** A markups file (.mrk.json / .fcsv). */
  ParameterDescription &
  AddPointFile(const std::string & name, const std::string & label);
  ParameterDescription &
  AddFile(const std::string & name, const std::string & label);
  ParameterDescription &
  AddDirectory(const std::string & name, const std::string & label);
  ParameterDescription &
  AddImage(const std::string & name, const std::string & label);
  /** A mesh (`type="model"`). */
  ParameterDescription &
  AddGeometry(const std::string & name, const std::string & label);
  ParameterDescription &
  AddTransform(const std::string & name, const std::string & label);
  ParameterDescription &
  AddTable(const std::string & name, const std::string & label);

  /** Return parameters: outputs without flag or index, written to --returnparameterfile. They all go into one
   * visible group "Results", written last, whatever group is open: Slicer shows a return value only in its
   * panel, and a collapsed advanced group hides it. The open group stays the one parameters go to. */
  ParameterDescription &
  AddReturnInteger(const std::string & name, const std::string & label);
  ParameterDescription &
  AddReturnDouble(const std::string & name, const std::string & label);
  ParameterDescription &
  AddReturnBoolean(const std::string & name, const std::string & label);
  ParameterDescription &
  AddReturnString(const std::string & name, const std::string & label);
  ParameterDescription &
  AddReturnDoubleVector(const std::string & name, const std::string & label);

  /** Throws itk::ExceptionObject ("<executable>: parameter 'x': <problem>") on what Slicer would reject or
   * what cannot be parsed: duplicate names/flags, a parameter without flag or index that is not a return
   * parameter, positional indices not 0..n-1, a default outside the constraints or the enumeration, an
   * output file without flag or index, a `reference` to an unknown parameter. Run() calls it first. */
  void
  Validate() const;

  /** The Slicer module description (what `--xml` prints). Well-formed: text is escaped. */
  std::string
  ToXML() const;

  struct GroupInfo
  {
    std::string Label;
    std::string Description;
    bool        Advanced{ false };
  };

  const std::string &
  GetExecutable() const
  {
    return m_Executable;
  }
  const std::string &
  GetTitle() const
  {
    return m_Title;
  }
  const std::string &
  GetCategory() const
  {
    return m_Category;
  }
  const std::string &
  GetDescription() const
  {
    return m_Description;
  }
  const std::string &
  GetVersion() const
  {
    return m_Version;
  }
  const std::string &
  GetDocumentationURL() const
  {
    return m_DocumentationURL;
  }
  const std::string &
  GetLicense() const
  {
    return m_License;
  }
  const std::string &
  GetContributor() const
  {
    return m_Contributor;
  }
  const std::string &
  GetAcknowledgements() const
  {
    return m_Acknowledgements;
  }
  const std::vector<GroupInfo> &
  GetGroups() const
  {
    return m_Groups;
  }
  /** Parameters in declaration order (a deque so that references handed out stay valid). */
  const std::deque<ParameterDescription> &
  GetParameters() const
  {
    return m_Parameters;
  }
  /** nullptr when there is no parameter of that name. */
  const ParameterDescription *
  FindParameter(const std::string & name) const;
  bool
  HasReturnParameters() const;

private:
  ParameterDescription &
  Add(ParameterKind kind, const std::string & name, const std::string & label);
  ParameterDescription &
  AddReturn(ParameterKind kind, const std::string & name, const std::string & label);

  std::string                      m_Executable;
  std::string                      m_Title;
  std::string                      m_Category;
  std::string                      m_Description;
  std::string                      m_Version;
  std::string                      m_DocumentationURL;
  std::string                      m_License;
  std::string                      m_Contributor;
  std::string                      m_Acknowledgements;
  std::vector<GroupInfo>           m_Groups;
  std::deque<ParameterDescription> m_Parameters;
  int                              m_OpenGroup{ -1 };
  int                              m_ResultsGroup{ -1 };
};
} // namespace cli
} // namespace cf

#endif
