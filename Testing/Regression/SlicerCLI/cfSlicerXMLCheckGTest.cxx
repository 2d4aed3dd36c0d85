// Each rule of cfSlicerXMLCheck is shown to catch a description that breaks it, and to accept a valid one,
// so a CLI test that passes the checker means something.
#include "cfSlicerXMLChecker.h"

#include <gtest/gtest.h>

#include <string>

namespace
{
std::string
Module(const std::string & parameters, const std::string & header = "<category>CranioFace</category>\n"
                                                                    "<title>T</title>\n")
{
  return "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<executable>\n" + header + "<parameters>\n<label>IO</label>\n" +
         parameters + "</parameters>\n</executable>\n";
}

const char * const ValidParameters = R"(
<image type="scalar" fileExtensions=".nrrd,.nii.gz"><name>inputVolume</name><index>0</index>
  <label>In</label><channel>input</channel></image>
<geometry type="model"><name>skin</name><longflag>skin</longflag><label>Skin</label><channel>output</channel></geometry>
<double><name>threshold</name><flag>t</flag><longflag>--threshold</longflag><label>T</label><default>300</default>
  <constraints><minimum>-1000</minimum><maximum>3000</maximum><step>10</step></constraints></double>
<string-enumeration><name>mode</name><longflag>mode</longflag><label>M</label><default>auto</default>
  <element>auto</element><element>plane</element></string-enumeration>
<point multiple="true" coordinateSystem="lps"><name>seed</name><longflag>seed</longflag><label>S</label></point>
<boolean><name>verbose</name><longflag>verbose</longflag><label>V</label><default>false</default></boolean>
<integer><name>vertexCount</name><label>N</label><channel>output</channel></integer>
)";

std::string
FirstViolation(const std::string & xml)
{
  const auto v = cf::slicer::CheckModuleDescription(xml);
  return v.empty() ? std::string() : v.front();
}

void
ExpectViolation(const std::string & xml, const std::string & fragment)
{
  const auto v = cf::slicer::CheckModuleDescription(xml);
  ASSERT_FALSE(v.empty()) << "accepted:\n" << xml;
  bool found = false;
  for (const auto & m : v)
  {
    found = found || m.find(fragment) != std::string::npos;
  }
  EXPECT_TRUE(found) << "expected '" << fragment << "', got '" << v.front() << "'";
}
} // namespace

TEST(SlicerXMLCheck, AcceptsValidDescription)
{
  cf::slicer::ModuleXML module;
  const auto            v = cf::slicer::CheckModuleDescription(Module(ValidParameters), &module);
  EXPECT_TRUE(v.empty()) << v.front();
  ASSERT_EQ(module.Parameters.size(), 7u);
  EXPECT_EQ(module.Parameters[2].LongFlag, "threshold"); // leading dashes dropped, as Slicer does
  EXPECT_TRUE(module.Parameters[6].IsReturnParameter());
  EXPECT_FALSE(module.Parameters[1].IsReturnParameter());
}

TEST(SlicerXMLCheck, RejectsMalformedXML)
{
  ExpectViolation("<executable><title>a & b</title></executable>", "not well-formed");
  ExpectViolation("<executable><title>x</title>", "not well-formed");
  ExpectViolation("", "not well-formed");
}

TEST(SlicerXMLCheck, RejectsWrongNesting)
{
  ExpectViolation("<module><title>T</title></module>", "root element is <module>");
  ExpectViolation("<executable><category>C</category><title>T</title><integer><name>a</name><flag>a</flag>"
                  "</integer></executable>",
                  "not inside <parameters>");
  ExpectViolation("<executable><category>C</category><title>T</title><parameters><label>L</label>"
                  "<parameters><label>x</label></parameters></parameters></executable>",
                  "not directly inside <executable>");
  ExpectViolation(Module("<executable/>"), "<executable> inside");
}

TEST(SlicerXMLCheck, RejectsUnknownElementsAndAttributes)
{
  ExpectViolation(Module("<integr><name>a</name></integr>"), "unknown element <integr>");
  ExpectViolation(Module("<integer><name>a</name><flag>a</flag><colour>red</colour></integer>"),
                  "unknown element <colour>");
  ExpectViolation(Module("<point hidden=\"true\"><name>p</name><flag>p</flag></point>"),
                  "attribute 'hidden' is not accepted on <point>");
  ExpectViolation(Module("<point coordinateSystem=\"xyz\"><name>p</name><flag>p</flag></point>"), "coordinateSystem");
  ExpectViolation(Module("<integer multiple=\"yes\"><name>a</name><flag>a</flag></integer>"), "not true or false");
}

TEST(SlicerXMLCheck, RequiresTitleCategoryAndGroupLabel)
{
  ExpectViolation(Module(ValidParameters, "<category>C</category>"), "without <title>");
  ExpectViolation(Module(ValidParameters, "<title>T</title>"), "without <category>");
  ExpectViolation("<executable><category>C</category><title>T</title><parameters></parameters></executable>",
                  "without <label>");
}

TEST(SlicerXMLCheck, RejectsBadNamesAndFlags)
{
  ExpectViolation(Module("<integer><name>1abc</name><flag>a</flag></integer>"), "not a C identifier");
  ExpectViolation(Module("<integer><name>a-b</name><flag>a</flag></integer>"), "not a C identifier");
  ExpectViolation(Module("<integer><name>a</name><longflag>no.dots</longflag></integer>"),
                  "longflag 'no.dots' is not a C identifier");
  ExpectViolation(Module("<integer><name>a</name><flag>ab</flag></integer>"), "more than one character");
  ExpectViolation(Module("<integer><flag>a</flag></integer>"), "without <name> or <longflag>");
}

TEST(SlicerXMLCheck, RejectsIndexWithFlagInEitherOrder)
{
  ExpectViolation(Module("<image><name>a</name><flag>a</flag><index>0</index><channel>input</channel></image>"),
                  "index together with flag");
  ExpectViolation(Module("<image><name>a</name><index>0</index><longflag>a</longflag><channel>input</channel></image>"),
                  "index together with flag");
}

TEST(SlicerXMLCheck, RejectsBadChannelAndTypes)
{
  ExpectViolation(Module("<image><name>a</name><index>0</index><channel>inout</channel></image>"), "channel 'inout'");
  ExpectViolation(Module("<image type=\"colour\"><name>a</name><index>0</index><channel>input</channel></image>"),
                  "not a known <image> type");
  ExpectViolation(Module("<geometry type=\"mesh\"><name>a</name><index>0</index><channel>input</channel></geometry>"),
                  "not a known <geometry> type");
  ExpectViolation(
    Module("<transform type=\"affine\"><name>a</name><index>0</index><channel>input</channel></transform>"),
    "not a known <transform> type");
  ExpectViolation(Module("<image><name>a</name><index>0</index></image>"), "no <channel>");
}

TEST(SlicerXMLCheck, RejectsBadEnumerations)
{
  ExpectViolation(Module("<string-enumeration><name>m</name><flag>m</flag></string-enumeration>"), "without <element>");
  ExpectViolation(Module("<string-enumeration><name>m</name><flag>m</flag><default>c</default><element>a</element>"
                         "</string-enumeration>"),
                  "not one of its elements");
  ExpectViolation(Module("<integer><name>m</name><flag>m</flag><element>1</element></integer>"), "not an enumeration");
}

TEST(SlicerXMLCheck, RejectsDefaultsOutsideConstraints)
{
  ExpectViolation(Module("<double><name>d</name><flag>d</flag><default>5</default><constraints><minimum>0"
                         "</minimum><maximum>1</maximum><step>0.1</step></constraints></double>"),
                  "outside the constraints");
  ExpectViolation(Module("<double><name>d</name><flag>d</flag><constraints><minimum>2</minimum><maximum>1"
                         "</maximum></constraints></double>"),
                  "is above maximum");
  ExpectViolation(Module("<integer><name>d</name><flag>d</flag><default>1.5</default></integer>"), "not an integer");
  ExpectViolation(Module("<double-vector><name>d</name><flag>d</flag><default>1,x</default></double-vector>"),
                  "not a number");
  ExpectViolation(Module("<boolean><name>b</name><flag>b</flag><default>yes</default></boolean>"), "not true or false");
}

TEST(SlicerXMLCheck, RejectsDuplicates)
{
  ExpectViolation(Module("<integer><name>a</name><flag>a</flag></integer><double><name>a</name><flag>b</flag>"
                         "</double>"),
                  "name 'a' is also used");
  ExpectViolation(Module("<integer><name>a</name><flag>x</flag></integer><double><name>b</name><flag>x</flag>"
                         "</double>"),
                  "flag 'x' is also used");
  ExpectViolation(Module("<integer><name>a</name><longflag>x</longflag></integer><double><name>b</name>"
                         "<longflag>--x</longflag></double>"),
                  "longflag 'x' is also used");
  ExpectViolation(Module("<image><name>a</name><index>0</index><channel>input</channel></image><image><name>b"
                         "</name><index>0</index><channel>input</channel></image>"),
                  "index 0 is also used");
  ExpectViolation(Module("<image><name>a</name><index>1</index><channel>input</channel></image>"),
                  "leaves index 0 unused");
}

TEST(SlicerXMLCheck, ReturnParametersAreOutputValuesWithoutFlagOrIndex)
{
  ExpectViolation(Module("<integer><name>n</name><label>N</label></integer>"), "an input without flag");
  ExpectViolation(Module("<geometry><name>g</name><channel>output</channel></geometry>"),
                  "output without flag or index");
  EXPECT_EQ(FirstViolation(Module("<double><name>d</name><channel>output</channel></double>")), "");
}

TEST(SlicerXMLCheck, BuildsSlicerCommandLine)
{
  cf::slicer::ModuleXML module;
  ASSERT_TRUE(cf::slicer::CheckModuleDescription(Module(ValidParameters), &module).empty());
  const auto args = cf::slicer::SlicerCommandLine(
    module, { "seed=1,2,3", "inputVolume=in.nrrd", "verbose=true", "threshold=250", "seed=4,5,6" }, "rp.txt");
  const std::vector<std::string> expected{ "--threshold", "250",    "--seed",    "1,2,3",
                                           "--seed",      "4,5,6",  "--verbose", "--returnparameterfile",
                                           "rp.txt",      "in.nrrd" };
  EXPECT_EQ(args, expected);
  EXPECT_EQ(cf::slicer::SlicerCommandLine(module, { "inputVolume=a", "verbose=false" }, "").size(), 1u);
  EXPECT_THROW(cf::slicer::SlicerCommandLine(module, { "nothere=1", "inputVolume=a" }, ""), std::runtime_error);
  EXPECT_THROW(cf::slicer::SlicerCommandLine(module, { "threshold=1" }, ""), std::runtime_error);
  EXPECT_THROW(cf::slicer::SlicerCommandLine(module, { "inputVolume=a", "vertexCount=3" }, ""), std::runtime_error);
}

TEST(SlicerXMLCheck, ChecksProgressTags)
{
  int stages = 0;
  EXPECT_TRUE(cf::slicer::CheckProgressTags("<filter-start><filter-name>A</filter-name><filter-comment>c"
                                            "</filter-comment></filter-start>\n<filter-progress>0.5</filter-progress>"
                                            "\n<filter-end><filter-name>A</filter-name><filter-time>0.1</filter-time>"
                                            "</filter-end>\n",
                                            &stages)
                .empty());
  EXPECT_EQ(stages, 1);
  EXPECT_FALSE(cf::slicer::CheckProgressTags("<filter-progress>1.5</filter-progress>").empty());
  EXPECT_FALSE(cf::slicer::CheckProgressTags("<filter-progress>abc</filter-progress>").empty());
  EXPECT_FALSE(cf::slicer::CheckProgressTags("<filter-start><filter-name>A</filter-name></filter-start>").empty());
  EXPECT_FALSE(cf::slicer::CheckProgressTags("<filter-end><filter-name>B</filter-name><filter-time>1</filter-time>"
                                             "</filter-end>")
                 .empty());
  EXPECT_FALSE(cf::slicer::CheckProgressTags("<filter-progress>0.5").empty());
}

TEST(SlicerXMLCheck, ChecksReturnParameterFile)
{
  cf::slicer::ModuleXML module;
  ASSERT_TRUE(cf::slicer::CheckModuleDescription(Module(ValidParameters), &module).empty());
  EXPECT_TRUE(cf::slicer::CheckReturnParameterFile(module, "vertexCount = 12\n").empty());
  EXPECT_FALSE(cf::slicer::CheckReturnParameterFile(module, "").empty());
  EXPECT_FALSE(cf::slicer::CheckReturnParameterFile(module, "vertexCount=12\n").empty());
  EXPECT_FALSE(cf::slicer::CheckReturnParameterFile(module, "vertexCount = 12\nthreshold = 3\n").empty());
}
