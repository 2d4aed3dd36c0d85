#include "cfLandmarkIO.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

#include "cfIOTestFolder.h"

namespace
{
using cf::iotest::TestFolder;

std::string
OutputPath(const std::string & name)
{
  return (TestFolder("Landmarks") / name).string();
}

cf::LandmarkSet
MakeLandmarks()
{
  cf::LandmarkSet set;
  set.Name = "Craniometric";
  set.Add("Nasion", { { 1.0 / 3.0, -85.125, 12.5 } }, "frontonasal suture");
  set.Add("Gnathion", { { -0.1, -70.0, -60.75 } });
  set.Add("Left, Porion \"L\"", { { 65.2, 10.0, 0.0 } }, "label with a comma and quotes");
  return set;
}

std::string
ReadText(const std::string & path)
{
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/** Checks `value` against the parts of JSON Schema draft 7 that Slicer's markups schema uses: type, required,
 * enum, properties, items, anyOf, minItems, maxItems. Returns the problems found. */
void
Validate(const nlohmann::json & value, const nlohmann::json & schema, const std::string & where,
         std::vector<std::string> & problems)
{
  if (schema.contains("anyOf"))
  {
    bool any = false;
    for (const auto & option : schema["anyOf"])
    {
      std::vector<std::string> local;
      Validate(value, option, where, local);
      any = any || local.empty();
    }
    if (!any)
    {
      problems.push_back(where + ": matches none of anyOf");
    }
    return;
  }
  if (schema.contains("type"))
  {
    const std::string type = schema["type"];
    const bool        ok = (type == "object" && value.is_object()) || (type == "array" && value.is_array()) ||
                    (type == "string" && value.is_string()) || (type == "number" && value.is_number()) ||
                    (type == "integer" && value.is_number_integer()) || (type == "boolean" && value.is_boolean());
    if (!ok)
    {
      problems.push_back(where + ": not of type " + type);
      return;
    }
  }
  if (schema.contains("enum") && std::find(schema["enum"].begin(), schema["enum"].end(), value) == schema["enum"].end())
  {
    problems.push_back(where + ": value not in enum");
  }
  if (value.is_object())
  {
    for (const auto & name : schema.value("required", nlohmann::json::array()))
    {
      if (!value.contains(name.get<std::string>()))
      {
        problems.push_back(where + ": missing required " + name.get<std::string>());
      }
    }
    if (schema.contains("properties"))
    {
      for (auto it = value.begin(); it != value.end(); ++it)
      {
        if (schema["properties"].contains(it.key()))
        {
          Validate(it.value(), schema["properties"][it.key()], where + "/" + it.key(), problems);
        }
      }
    }
  }
  if (value.is_array())
  {
    if (schema.contains("minItems") && value.size() < schema["minItems"].get<size_t>())
    {
      problems.push_back(where + ": too few items");
    }
    if (schema.contains("maxItems") && value.size() > schema["maxItems"].get<size_t>())
    {
      problems.push_back(where + ": too many items");
    }
    if (schema.contains("items") && schema["items"].is_object())
    {
      for (size_t i = 0; i < value.size(); ++i)
      {
        Validate(value[i], schema["items"], where + "[" + std::to_string(i) + "]", problems);
      }
    }
  }
}

class LandmarkRoundTrip : public ::testing::TestWithParam<std::tuple<std::string, cf::CoordinateSystem>>
{};

TEST_P(LandmarkRoundTrip, PositionsLabelsAndDescriptionsSurviveInLPS)
{
  const auto [extension, system] = GetParam();
  const std::string path = OutputPath(std::string("roundtrip-") + cf::CoordinateSystemToString(system) + extension);
  const auto        set = MakeLandmarks();
  cf::WriteLandmarks(set, path, system);
  const std::string text = ReadText(path);
  // The file holds the positions in the system asked for.
  if (extension == ".fcsv")
  {
    EXPECT_NE(text.find(std::string("# CoordinateSystem = ") + cf::CoordinateSystemToString(system)),
              std::string::npos);
    EXPECT_NE(text.find(system == cf::CoordinateSystem::RAS ? ",85.125," : ",-85.125,"), std::string::npos) << text;
  }
  else
  {
    const auto doc = nlohmann::json::parse(text);
    EXPECT_EQ(doc["markups"][0]["coordinateSystem"], cf::CoordinateSystemToString(system));
    EXPECT_DOUBLE_EQ(doc["markups"][0]["controlPoints"][0]["position"][1].get<double>(),
                     system == cf::CoordinateSystem::RAS ? 85.125 : -85.125);
  }
  const auto back = cf::ReadLandmarks(path);
  ASSERT_EQ(back.Size(), set.Size());
  for (size_t i = 0; i < set.Size(); ++i)
  {
    EXPECT_EQ(back[i].Label, set[i].Label);
    EXPECT_EQ(back[i].Description, set[i].Description);
    for (int c = 0; c < 3; ++c)
    {
      EXPECT_EQ(back[i].Position[c], set[i].Position[c]) << set[i].Label << " " << c; // 17 digits: exact
    }
  }
  EXPECT_EQ(back.GetPosition("Gnathion")[2], -60.75);
  EXPECT_EQ(back.Find("Bregma"), nullptr);
  EXPECT_THROW(back.GetPosition("Bregma"), itk::ExceptionObject);
}

INSTANTIATE_TEST_SUITE_P(FormatsAndSystems, LandmarkRoundTrip,
                         ::testing::Combine(::testing::Values(".mrk.json", ".fcsv"),
                                            ::testing::Values(cf::CoordinateSystem::LPS, cf::CoordinateSystem::RAS)));

TEST(LandmarkIO, WrittenMarkupsFileSatisfiesSlicersSchema)
{
  const std::string schemaPath =
    std::string(CRANIOFACE_SOURCE_DIR) + "/../shared/reference/slicer/markups-schema-v1.0.3.json";
  if (!fs::exists(schemaPath))
  {
    GTEST_SKIP() << "markups schema not found at " << schemaPath;
  }
  const auto        schema = nlohmann::json::parse(ReadText(schemaPath));
  const std::string path = OutputPath("schema.mrk.json");
  cf::WriteLandmarks(MakeLandmarks(), path);
  const auto doc = nlohmann::json::parse(ReadText(path));
  EXPECT_EQ(doc["@schema"],
            "https://raw.githubusercontent.com/slicer/slicer/master/Modules/Loadable/Markups/Resources/Schema/"
            "markups-schema-v1.0.3.json#");
  std::vector<std::string> problems;
  Validate(doc, schema, "", problems);
  EXPECT_TRUE(problems.empty()) << problems.front();
  // The validator is not blind: a file without its markups fails it.
  std::vector<std::string> broken;
  Validate(nlohmann::json{ { "@schema", "x" } }, schema, "", broken);
  EXPECT_FALSE(broken.empty());
  EXPECT_EQ(doc["markups"][0]["type"], "Fiducial");
  EXPECT_EQ(doc["markups"][0]["controlPoints"].size(), 3u);
}

TEST(LandmarkIO, ReadsSlicerFilesAsSlicerWritesThem)
{
  // Slicer 5 point list in RAS, with a point still to be placed.
  const std::string json = OutputPath("slicer.mrk.json");
  std::ofstream(json)
    << R"({"@schema": "https://raw.githubusercontent.com/slicer/slicer/master/Modules/Loadable/Markups/Resources/Schema/markups-schema-v1.0.3.json#",
  "markups": [{"type": "Fiducial", "coordinateSystem": "RAS", "coordinateUnits": "mm", "controlPoints": [
    {"id": "1", "label": "F-1", "position": [10.0, -20.0, 30.0], "positionStatus": "defined"},
    {"id": "2", "label": "F-2", "position": [0.0, 0.0, 0.0], "positionStatus": "undefined"}]}]})";
  const auto fromJson = cf::ReadLandmarks(json);
  ASSERT_EQ(fromJson.Size(), 1u);
  EXPECT_EQ(fromJson[0].Position, (std::array<double, 3>{ { -10.0, 20.0, 30.0 } }));

  // Old .fcsv with the numeric code: 0 = RAS.
  const std::string oldFcsv = OutputPath("old.fcsv");
  std::ofstream(oldFcsv) << "# Markups fiducial file version = 4.6\n# CoordinateSystem = 0\n"
                            "# columns = id,x,y,z,ow,ox,oy,oz,vis,sel,lock,label,desc,associatedNodeID\n"
                            "vtkMRMLMarkupsFiducialNode_0,1.5,2.5,3.5,0,0,0,1,1,1,0,A,,vtkMRMLScalarVolumeNode1\n";
  const auto old = cf::ReadLandmarks(oldFcsv);
  ASSERT_EQ(old.Size(), 1u);
  EXPECT_EQ(old[0].Label, "A");
  EXPECT_EQ(old[0].Position, (std::array<double, 3>{ { -1.5, -2.5, 3.5 } }));
  // 1 = LPS.
  const std::string lpsFcsv = OutputPath("lps-code.fcsv");
  std::ofstream(lpsFcsv) << "# CoordinateSystem = 1\n1,1.5,2.5,3.5,0,0,0,1,1,1,0,B,,\n";
  EXPECT_EQ(cf::ReadLandmarks(lpsFcsv)[0].Position, (std::array<double, 3>{ { 1.5, 2.5, 3.5 } }));
}

TEST(LandmarkIO, MalformedFilesThrowNamingTheFile)
{
  auto expectFailure = [](const std::string & path, const std::string & content) {
    std::ofstream(path) << content;
    try
    {
      cf::ReadLandmarks(path);
      ADD_FAILURE() << "no exception for " << content;
    }
    catch (const itk::ExceptionObject & e)
    {
      const std::string message = e.GetDescription();
      EXPECT_EQ(message.rfind(path, 0), 0u) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
  };
  const std::string json = OutputPath("bad.mrk.json");
  expectFailure(json, "{\"markups\": [ {\"type\": \"Fiducial\", ");
  expectFailure(json, "{\"something\": 1}");
  expectFailure(json, R"({"markups":[{"type":"Fiducial","controlPoints":[{"position":[1,2]}]}]})");
  expectFailure(json, R"({"markups":[{"type":"Fiducial","controlPoints":[{"position":[1,"a",2]}]}]})");
  expectFailure(json, R"({"markups":[{"type":"Fiducial","coordinateSystem":"IJK","controlPoints":[]}]})");
  expectFailure(json, R"({"markups":[{"type":"Fiducial","controlPoints":{"position":[1,2,3]}}]})");
  const std::string fcsv = OutputPath("bad.fcsv");
  expectFailure(fcsv, "# CoordinateSystem = LPS\n1,abc,2,3,0,0,0,1,1,1,0,A,,\n");
  expectFailure(fcsv, "# CoordinateSystem = LPS\n1,2\n");
  expectFailure(fcsv, "# CoordinateSystem = XYZ\n1,1,2,3,0,0,0,1,1,1,0,A,,\n");
  expectFailure(fcsv, "# CoordinateSystem = LPS\n1,1,2,3,0,0,0,1,1,1,0,\"unterminated,,\n");
  expectFailure(fcsv, "# CoordinateSystem = LPS\n1,nan,2,3,0,0,0,1,1,1,0,A,,\n");
  expectFailure(OutputPath("missing.fcsv"), "");
  fs::remove(OutputPath("missing2.fcsv"));
  EXPECT_THROW(cf::ReadLandmarks(OutputPath("missing2.fcsv")), itk::ExceptionObject);
  EXPECT_THROW(cf::ReadLandmarks(OutputPath("landmarks.txt")), itk::ExceptionObject);

  cf::LandmarkSet bad;
  bad.Add("X", { { 0.0, std::numeric_limits<double>::infinity(), 0.0 } });
  EXPECT_THROW(cf::WriteLandmarks(bad, OutputPath("inf.fcsv")), itk::ExceptionObject);
  EXPECT_FALSE(fs::exists(OutputPath("inf.fcsv")));
}
} // namespace
