// The declaration: mistakes are caught when declared (or by Validate()), and the XML made from it is what
// Slicer's parser accepts (checked with cfSlicerXMLCheck's rules) and says what was declared.
#include "cfCLIModuleDescription.h"
#include "cfSlicerXMLChecker.h"

#include "itkMacro.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

namespace
{
cf::cli::ModuleDescription
Example()
{
  cf::cli::ModuleDescription m("CraniofacialSurfaces");
  m.Title("Craniofacial Surfaces")
    .Category("CranioFace")
    .Description("Bone & skin <surfaces> from \"CT\"")
    .Version("0.1.0")
    .Contributor("CranioFace developers")
    .License("BSD")
    .DocumentationURL("https://example.org/?a=1&b=2")
    .Acknowledgements("Berar et al. 2005");
  m.Group("Input/Output", "Volumes and meshes");
  m.AddImage("inputVolume", "Input CT volume").Index(0).FileExtensions(".nrrd,.nii.gz");
  m.AddGeometry("craniumMesh", "Cranium").LongFlag("cranium").Output().FileExtensions(".vtk,.vtp");
  m.AddTransform("initialTransform", "Initial transform").LongFlag("initialTransform").Type("linear");
  m.AddTable("measurements", "Measurements").LongFlag("measurements").Output();
  m.AddPointFile("landmarks", "Landmarks").LongFlag("landmarks").FileExtensions(".mrk.json,.fcsv");
  m.AddFile("log", "Log").LongFlag("log").Output();
  m.AddDirectory("workFolder", "Work folder").LongFlag("workFolder");
  m.Group("Thresholds", "Iso-values", true);
  m.AddDouble("boneThreshold", "Bone threshold (HU)")
    .Flag("b")
    .LongFlag("boneThreshold")
    .Default(300.0)
    .Constraints(-2000, 5000, 10);
  m.AddInteger("iterations", "Iterations").LongFlag("iterations").Default(20).Constraints(1, 1000, 1);
  m.AddFloat("weight", "Weight").LongFlag("weight").Default(0.1);
  m.AddBoolean("autoThresholds", "Automatic thresholds").LongFlag("autoThresholds");
  m.AddString("label", "Label").LongFlag("label").Default("subject");
  m.AddStringEnumeration("mandibleMode", "Mandible", { "auto", "plane" }).LongFlag("mandibleMode").Default("plane");
  m.AddIntegerEnumeration("levels", "Levels", { 1, 2, 3 }).LongFlag("levels");
  m.AddDoubleEnumeration("spacing", "Spacing", { 0.5, 1.0 }).LongFlag("spacing");
  m.AddDoubleVector("origin", "Origin").LongFlag("origin").Default(std::vector<double>{ 0.0, -1.5, 2.0 });
  m.AddIntegerVector("size", "Size").LongFlag("size");
  m.AddStringVector("tags", "Tags").LongFlag("tags");
  m.AddFloatVector("sigmas", "Sigmas").LongFlag("sigmas");
  m.AddPoint("seed", "Seed").LongFlag("seed").Multiple();
  m.AddRegion("box", "Box").LongFlag("box");
  m.AddReturnInteger("craniumVertexCount", "Cranium vertices");
  m.AddReturnDouble("usedThreshold", "Threshold used");
  m.AddReturnBoolean("converged", "Converged");
  m.AddReturnString("summary", "Summary");
  m.AddReturnDoubleVector("centroid", "Centroid");
  return m;
}

std::string
Message(const std::function<void()> & f)
{
  try
  {
    f();
  }
  catch (const itk::ExceptionObject & e)
  {
    return e.GetDescription();
  }
  return "";
}

const cf::slicer::ModuleParameter *
Find(const cf::slicer::ModuleXML & m, const std::string & name)
{
  for (const auto & p : m.Parameters)
  {
    if (p.Name == name)
    {
      return &p;
    }
  }
  return nullptr;
}
} // namespace

TEST(CLIModuleDescription, XMLOfEveryKindPassesSlicerRules)
{
  const cf::cli::ModuleDescription m = Example();
  ASSERT_NO_THROW(m.Validate());
  const std::string     xml = m.ToXML();
  cf::slicer::ModuleXML parsed;
  const auto            violations = cf::slicer::CheckModuleDescription(xml, &parsed);
  EXPECT_TRUE(violations.empty()) << violations.front() << "\n" << xml;
  EXPECT_EQ(parsed.Title, "Craniofacial Surfaces");
  EXPECT_EQ(parsed.Category, "CranioFace");
  ASSERT_EQ(parsed.Parameters.size(), m.GetParameters().size());

  const auto * image = Find(parsed, "inputVolume");
  ASSERT_NE(image, nullptr);
  EXPECT_EQ(image->Index, "0");
  EXPECT_EQ(image->Channel, "input");
  const auto * bone = Find(parsed, "boneThreshold");
  ASSERT_NE(bone, nullptr);
  EXPECT_EQ(bone->Flag, "b");
  EXPECT_EQ(bone->LongFlag, "boneThreshold");
  EXPECT_EQ(bone->Default, "300");
  EXPECT_EQ(Find(parsed, "weight")->Default, "0.1");
  EXPECT_EQ(Find(parsed, "origin")->Default, "0,-1.5,2");
  EXPECT_EQ(Find(parsed, "mandibleMode")->Default, "plane");
  EXPECT_EQ(Find(parsed, "levels")->Default, "1");
  EXPECT_TRUE(Find(parsed, "seed")->Multiple);
  EXPECT_EQ(Find(parsed, "craniumMesh")->Channel, "output");
  EXPECT_TRUE(Find(parsed, "craniumVertexCount")->IsReturnParameter());
  EXPECT_TRUE(Find(parsed, "centroid")->IsReturnParameter());
  EXPECT_FALSE(Find(parsed, "craniumMesh")->IsReturnParameter());
}

TEST(CLIModuleDescription, XMLEscapesTextAndMarksAdvancedGroupsAndLPS)
{
  const std::string xml = Example().ToXML();
  EXPECT_NE(xml.find("Bone &amp; skin &lt;surfaces&gt; from &quot;CT&quot;"), std::string::npos);
  EXPECT_NE(xml.find("https://example.org/?a=1&amp;b=2"), std::string::npos);
  EXPECT_NE(xml.find("<parameters advanced=\"true\">"), std::string::npos);
  EXPECT_NE(xml.find("<geometry type=\"model\""), std::string::npos);
  // CranioFace works in LPS, so Slicer must convert the points it passes.
  EXPECT_NE(xml.find("<point multiple=\"true\" coordinateSystem=\"lps\">"), std::string::npos);
  EXPECT_EQ(xml.rfind("<?xml", 0), 0u);
}

TEST(CLIModuleDescription, DeclarationMistakesThrowAtOnce)
{
  cf::cli::ModuleDescription m("Tool");
  EXPECT_NE(Message([&] { m.AddInteger("2fast", "x"); }).find("not a C identifier"), std::string::npos);
  EXPECT_NE(Message([&] { m.AddInteger("with space", "x"); }).find("not a C identifier"), std::string::npos);
  EXPECT_NE(Message([&] { m.AddInteger("a", "x").Flag("ab"); }).find("one character"), std::string::npos);
  EXPECT_NE(Message([&] { m.AddInteger("b", "x").Flag("f").Index(0); }).find("index"), std::string::npos);
  EXPECT_NE(Message([&] { m.AddImage("c", "x").Index(0).LongFlag("c"); }).find("index"), std::string::npos);
  EXPECT_NE(Message([&] { m.AddInteger("d", "x").LongFlag("no-dash"); }).find("not a C identifier"), std::string::npos);
  EXPECT_NE(Message([&] { m.AddBoolean("e", "x").Default(true); }).find("must be false"), std::string::npos);
  EXPECT_NE(Message([&] { m.AddDouble("f", "x").Constraints(5, 1, 1); }).find("above maximum"), std::string::npos);
  EXPECT_NE(Message([&] { m.AddInteger("g", "x").FileExtensions(".vtk"); }).find("fileExtensions"), std::string::npos);
  EXPECT_NE(Message([&] { m.AddImage("h", "x").Type("colour"); }).find("not one Slicer accepts"), std::string::npos);
  EXPECT_NE(Message([&] { m.AddPoint("i", "x").Hidden(); }).find("hidden"), std::string::npos);
  EXPECT_NE(Message([&] { m.AddInteger("j", "x").Default(1.5); }).find("not an integer"), std::string::npos);
  EXPECT_NE(Message([&] { m.AddStringEnumeration("k", "x", {}); }).find("at least one"), std::string::npos);
  EXPECT_NE(Message([&] {
              m.AddDouble("boneThreshold", "x");
              m.AddDouble("boneThreshold", "y");
            }).find("declared twice"),
            std::string::npos);
}

TEST(CLIModuleDescription, ValidateCatchesWholeModuleMistakes)
{
  auto base = [] {
    cf::cli::ModuleDescription m("Tool");
    m.Title("Tool").Category("CranioFace");
    return m;
  };
  auto problem = [](const cf::cli::ModuleDescription & m) { return Message([&] { m.Validate(); }); };
  {
    cf::cli::ModuleDescription m = base();
    m.AddDouble("a", "A").LongFlag("x");
    m.AddDouble("b", "B").LongFlag("x");
    EXPECT_NE(problem(m).find("--x is also used by 'a'"), std::string::npos);
  }
  {
    cf::cli::ModuleDescription m = base();
    m.AddDouble("a", "A").Flag("h");
    EXPECT_NE(problem(m).find("reserved"), std::string::npos);
  }
  {
    cf::cli::ModuleDescription m = base();
    m.AddBoolean("a", "A").LongFlag("xml");
    EXPECT_NE(problem(m).find("reserved"), std::string::npos);
  }
  {
    cf::cli::ModuleDescription m = base();
    m.AddDouble("a", "A");
    EXPECT_NE(problem(m).find("needs a Flag(), LongFlag() or Index()"), std::string::npos);
  }
  {
    cf::cli::ModuleDescription m = base();
    m.AddGeometry("a", "A").Output();
    EXPECT_NE(problem(m).find("needs a flag or index"), std::string::npos);
  }
  {
    cf::cli::ModuleDescription m = base();
    m.AddImage("a", "A").Index(1);
    EXPECT_NE(problem(m).find("index 0 unused"), std::string::npos);
  }
  {
    cf::cli::ModuleDescription m = base();
    m.AddDouble("a", "A").LongFlag("a").Default(10.0).Constraints(0, 1, 0.1);
    EXPECT_NE(problem(m).find("outside its constraints"), std::string::npos);
  }
  {
    cf::cli::ModuleDescription m = base();
    m.AddStringEnumeration("a", "A", { "x", "y" }).LongFlag("a").Default("z");
    EXPECT_NE(problem(m).find("not one of its elements"), std::string::npos);
  }
  {
    cf::cli::ModuleDescription m = base();
    m.AddImage("a", "A").LongFlag("a").Output().Reference("nothere");
    EXPECT_NE(problem(m).find("reference 'nothere'"), std::string::npos);
  }
  {
    cf::cli::ModuleDescription m("Tool.exe");
    m.Title("Tool").Category("CranioFace");
    EXPECT_NE(problem(m).find("without '.'"), std::string::npos);
  }
  {
    cf::cli::ModuleDescription m("Tool");
    m.Category("CranioFace");
    EXPECT_NE(problem(m).find("title is empty"), std::string::npos);
  }
}

TEST(CLIModuleDescription, ParametersKeepDeclarationOrderAndGroups)
{
  const cf::cli::ModuleDescription m = Example();
  ASSERT_EQ(m.GetGroups().size(), 3u); // Input/Output, Thresholds, Results
  EXPECT_TRUE(m.GetGroups()[1].Advanced);
  EXPECT_EQ(m.GetParameters().front().GetName(), "inputVolume");
  EXPECT_EQ(m.FindParameter("boneThreshold")->GetGroup(), 1);
  EXPECT_EQ(m.FindParameter("nothere"), nullptr);
  EXPECT_TRUE(m.HasReturnParameters());
  // A parameter declared before any group lands in a default one, which Slicer requires.
  cf::cli::ModuleDescription bare("Bare");
  bare.AddDouble("x", "X").LongFlag("x");
  EXPECT_EQ(bare.GetGroups().size(), 1u);
  EXPECT_EQ(bare.GetGroups()[0].Label, "Parameters");
}

TEST(CLIModuleDescription, ReturnValuesGoToAVisibleResultsGroupWrittenLast)
{
  // Declared inside an advanced group, as Example() does: Slicer would hide them in a collapsed group.
  const cf::cli::ModuleDescription m = Example();
  const auto &                     results = m.GetGroups()[m.FindParameter("converged")->GetGroup()];
  EXPECT_EQ(results.Label, "Results");
  EXPECT_FALSE(results.Advanced);
  // The open group is still the advanced one: a parameter declared after a return value stays there.
  cf::cli::ModuleDescription later = Example();
  later.AddDouble("afterReturns", "After").LongFlag("afterReturns");
  EXPECT_EQ(later.FindParameter("afterReturns")->GetGroup(), 1);

  cf::slicer::ModuleXML module;
  const auto            problems = cf::slicer::CheckModuleDescription(later.ToXML(), &module);
  EXPECT_TRUE(problems.empty()) << problems.front();
  ASSERT_FALSE(module.Groups.empty());
  EXPECT_EQ(module.Groups.back().Label, "Results");
  for (const auto & p : module.Parameters)
  {
    EXPECT_EQ(p.IsReturnParameter(), module.Groups[p.Group].Label == "Results") << p.Name;
  }
}

TEST(CLIModuleDescription, IntegersAreWrittenAsIntegers)
{
  cf::cli::ModuleDescription m("Tool");
  m.Title("Tool").Category("CranioFace");
  // Large whole numbers: their shortest form is exponent notation, which Slicer's QString::toInt reads as 0.
  m.AddInteger("count", "Count").LongFlag("count").Default(100000.0).Constraints(0, 10000000, 1000);
  m.AddDouble("big", "Big").LongFlag("big").Default(1e6).Constraints(0, 1e7, 1e5);
  m.AddIntegerVector("sizes", "Sizes").LongFlag("sizes").Default(std::vector<int>{ 1000000, 2 });
  const std::string xml = m.ToXML();
  EXPECT_EQ(xml.find("e+"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<maximum>10000000</maximum>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<default>100000</default>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<default>1000000,2</default>"), std::string::npos) << xml;
  EXPECT_TRUE(cf::slicer::CheckModuleDescription(xml).empty());
  // A fraction cannot be an integer's bound.
  EXPECT_THROW(m.AddInteger("half", "Half").LongFlag("half").Constraints(0, 10, 0.5), itk::ExceptionObject);
  // The checker refuses what Slicer would misread.
  const std::string bad = "<?xml version=\"1.0\"?><executable><category>C</category><title>T</title><parameters>"
                          "<label>P</label><integer><name>n</name><longflag>n</longflag><label>N</label>"
                          "<default>1</default><constraints><minimum>0</minimum><maximum>1e+05</maximum>"
                          "<step>1</step></constraints></integer></parameters></executable>";
  const auto        problems = cf::slicer::CheckModuleDescription(bad);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("not written as an integer"), std::string::npos) << problems[0];
}
