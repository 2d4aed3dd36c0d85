#include "cfLandmarkIO.h"

#include "cfMacro.h"
#include "cfStringUtilities.h"
#include "cfTemporaryOutputPath.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <locale>
#include <sstream>

namespace cf
{
namespace
{
const char * const MarkupsSchema = "https://raw.githubusercontent.com/slicer/slicer/master/Modules/Loadable/Markups/"
                                   "Resources/Schema/markups-schema-v1.0.3.json#";

enum class LandmarkFormat
{
  Json,
  Fcsv,
  Unknown
};

LandmarkFormat
FormatOf(const std::string & path)
{
  const std::string ext = ToLower(std::filesystem::path(path).extension().string());
  if (ext == ".json")
  {
    return LandmarkFormat::Json;
  }
  if (ext == ".fcsv")
  {
    return LandmarkFormat::Fcsv;
  }
  return LandmarkFormat::Unknown;
}

std::string
ReadWholeFile(const std::string & path)
{
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
  {
    cfThrowMacro(path << ": file does not exist");
  }
  if (std::filesystem::is_directory(path, ec))
  {
    cfThrowMacro(path << ": is a folder, not a landmark file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    cfThrowMacro(path << ": cannot open file");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void
ToLPS(std::array<double, 3> & p, CoordinateSystem system)
{
  if (system == CoordinateSystem::RAS)
  {
    p[0] = -p[0];
    p[1] = -p[1];
  }
}

// ---------------------------------------------------------------------------------------------- .mrk.json
LandmarkSet
ReadMarkupsJson(const std::string & path)
{
  const std::string text = ReadWholeFile(path);
  nlohmann::json    doc;
  try
  {
    doc = nlohmann::json::parse(text);
  }
  catch (const nlohmann::json::exception & e)
  {
    // Every nlohmann exception type (parse_error, out_of_range.406 "number overflow", ...) becomes one line naming
    // the file. what() starts with "[json.exception.parse_error.101] ": keep only the readable part.
    std::string what = e.what();
    const auto  bracket = what.find("] ");
    cfThrowMacro(path << ": malformed JSON ("
                      << QuoteInputBytes(bracket == std::string::npos ? what : what.substr(bracket + 2), 160) << ")");
  }
  if (!doc.is_object() || !doc.contains("markups") || !doc["markups"].is_array())
  {
    cfThrowMacro(path << ": not a Slicer markups file (no \"markups\" array)");
  }
  try
  {
    const nlohmann::json * markup = nullptr;
    for (const auto & m : doc["markups"])
    {
      if (m.is_object() && m.value("type", std::string()) == "Fiducial")
      {
        markup = &m;
        break;
      }
    }
    if (markup == nullptr)
    {
      for (const auto & m : doc["markups"])
      {
        if (m.is_object() && m.contains("controlPoints"))
        {
          markup = &m;
          break;
        }
      }
    }
    if (markup == nullptr)
    {
      cfThrowMacro(path << ": the markups file holds no point list");
    }
    CoordinateSystem system = CoordinateSystem::LPS; // the schema's default
    if (markup->contains("coordinateSystem"))
    {
      const std::string cs = markup->at("coordinateSystem").get<std::string>();
      if (cs == "RAS")
      {
        system = CoordinateSystem::RAS;
      }
      else if (cs != "LPS")
      {
        cfThrowMacro(path << ": unknown coordinateSystem \"" << QuoteInputBytes(cs) << "\" (LPS or RAS expected)");
      }
    }
    double scale = 1.0;
    if (markup->contains("coordinateUnits"))
    {
      const auto &      units = markup->at("coordinateUnits");
      const std::string unit = units.is_array() && !units.empty()
                                 ? units[0].get<std::string>()
                                 : (units.is_string() ? units.get<std::string>() : "mm");
      if (unit == "um")
      {
        scale = 0.001;
      }
      else if (unit != "mm")
      {
        cfThrowMacro(path << ": unsupported coordinateUnits \"" << QuoteInputBytes(unit) << "\" (mm or um expected)");
      }
    }
    LandmarkSet set;
    set.Name = markup->value("name", std::string());
    const nlohmann::json points = markup->value("controlPoints", nlohmann::json::array());
    if (!points.is_array())
    {
      cfThrowMacro(path << ": \"controlPoints\" is not an array");
    }
    std::size_t index = 0;
    for (const auto & point : points)
    {
      ++index;
      if (point.value("positionStatus", std::string("defined")) != "defined")
      {
        continue; // placeholders of a point list whose position is still to be placed
      }
      if (!point.contains("position") || !point["position"].is_array() || point["position"].size() != 3)
      {
        cfThrowMacro(path << ": control point " << index << " has no 3-number position");
      }
      Landmark landmark;
      for (unsigned c = 0; c < 3; ++c)
      {
        const auto & v = point["position"][c];
        if (!v.is_number() || !std::isfinite(v.get<double>()))
        {
          cfThrowMacro(path << ": control point " << index << " has a non-numeric coordinate");
        }
        landmark.Position[c] = scale * v.get<double>();
      }
      ToLPS(landmark.Position, system);
      landmark.Label = point.value("label", std::string());
      landmark.Description = point.value("description", std::string());
      set.Add(landmark);
    }
    return set;
  }
  catch (const nlohmann::json::exception & e)
  {
    std::string what = e.what();
    const auto  bracket = what.find("] ");
    cfThrowMacro(path << ": unexpected markups content ("
                      << QuoteInputBytes(bracket == std::string::npos ? what : what.substr(bracket + 2), 160) << ")");
  }
}

void
WriteMarkupsJson(const LandmarkSet & set, std::ostream & out, CoordinateSystem system)
{
  nlohmann::json points = nlohmann::json::array();
  int            id = 0;
  // Slicer stores the orientation in the file's system: identity in RAS is diag(-1, -1, 1) in LPS.
  const nlohmann::json orientation = system == CoordinateSystem::LPS
                                       ? nlohmann::json::array({ -1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0 })
                                       : nlohmann::json::array({ 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0 });
  for (const auto & landmark : set)
  {
    std::array<double, 3> p = landmark.Position;
    ToLPS(p, system); // the same negation converts LPS to RAS
    points.push_back({ { "id", std::to_string(++id) },
                       { "label", landmark.Label },
                       { "description", landmark.Description },
                       { "associatedNodeID", "" },
                       { "position", { p[0], p[1], p[2] } },
                       { "orientation", orientation },
                       { "selected", true },
                       { "locked", false },
                       { "visibility", true },
                       { "positionStatus", "defined" } });
  }
  nlohmann::json markup = { { "type", "Fiducial" },
                            { "coordinateSystem", CoordinateSystemToString(system) },
                            { "coordinateUnits", "mm" },
                            { "locked", false },
                            { "fixedNumberOfControlPoints", false },
                            { "labelFormat", "%N-%d" },
                            { "lastUsedControlPointNumber", id },
                            { "controlPoints", points },
                            { "measurements", nlohmann::json::array() } };
  if (!set.Name.empty())
  {
    markup["name"] = set.Name;
  }
  const nlohmann::json doc = { { "@schema", MarkupsSchema }, { "markups", nlohmann::json::array({ markup }) } };
  out << doc.dump(4) << '\n';
}

// ---------------------------------------------------------------------------------------------- .fcsv
/** Splits one CSV record; fields may be quoted with "" standing for a quote inside. */
bool
SplitCsv(const std::string & line, std::vector<std::string> & fields)
{
  fields.clear();
  std::string field;
  bool        quoted = false;
  bool        wasQuoted = false;
  for (std::size_t i = 0; i < line.size(); ++i)
  {
    const char c = line[i];
    if (quoted)
    {
      if (c == '"')
      {
        if (i + 1 < line.size() && line[i + 1] == '"')
        {
          field += '"';
          ++i;
        }
        else
        {
          quoted = false;
        }
      }
      else
      {
        field += c;
      }
    }
    else if (c == '"' && Trim(field).empty())
    {
      quoted = true;
      wasQuoted = true;
      field.clear();
    }
    else if (c == ',')
    {
      fields.push_back(wasQuoted ? field : Trim(field));
      field.clear();
      wasQuoted = false;
    }
    else if (c != '\r')
    {
      field += c;
    }
  }
  fields.push_back(wasQuoted ? field : Trim(field));
  return !quoted;
}

std::string
QuoteCsv(const std::string & s)
{
  if (s.find_first_of(",\"\n\r") == std::string::npos && Trim(s) == s)
  {
    return s;
  }
  std::string q = "\"";
  for (const char c : s)
  {
    q += c;
    if (c == '"')
    {
      q += '"';
    }
  }
  return q + "\"";
}

double
ParseNumber(const std::string & text, const std::string & path, std::size_t lineNumber, const char * what)
{
  std::istringstream in(text);
  in.imbue(std::locale::classic());
  double value = 0.0;
  in >> value;
  if (text.empty() || in.fail() || !(in >> std::ws).eof() || !std::isfinite(value))
  {
    cfThrowMacro(path << ":" << lineNumber << ": " << what << " is not a number ('" << QuoteInputBytes(text) << "')");
  }
  return value;
}

LandmarkSet
ReadFcsv(const std::string & path)
{
  const std::string        text = ReadWholeFile(path);
  std::istringstream       in(text);
  std::string              line;
  std::size_t              lineNumber = 0;
  CoordinateSystem         system = CoordinateSystem::RAS; // files without the line predate LPS files
  std::vector<std::string> columns = { "id", "x",   "y",   "z",    "ow",    "ox",   "oy",
                                       "oz", "vis", "sel", "lock", "label", "desc", "associatedNodeID" };
  auto                     column = [&columns](const std::string & name) -> int {
    const auto it = std::find(columns.begin(), columns.end(), name);
    return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
  };
  LandmarkSet              set;
  std::vector<std::string> fields;
  bool                     sawData = false;
  while (std::getline(in, line))
  {
    ++lineNumber;
    if (!line.empty() && line.back() == '\r')
    {
      line.pop_back();
    }
    if (Trim(line).empty())
    {
      continue;
    }
    if (line[0] == '#')
    {
      const std::string body = Trim(line.substr(1));
      const auto        eq = body.find('=');
      if (eq == std::string::npos)
      {
        continue;
      }
      const std::string key = Trim(body.substr(0, eq));
      const std::string value = Trim(body.substr(eq + 1));
      if (key == "CoordinateSystem")
      {
        if (value == "LPS" || value == "1")
        {
          system = CoordinateSystem::LPS;
        }
        else if (value == "RAS" || value == "0")
        {
          system = CoordinateSystem::RAS;
        }
        else
        {
          cfThrowMacro(path << ":" << lineNumber << ": unsupported CoordinateSystem '" << QuoteInputBytes(value)
                            << "' (LPS, RAS, 0 or 1 expected)");
        }
      }
      else if (key == "columns")
      {
        SplitCsv(value, columns);
      }
      continue;
    }
    if (!SplitCsv(line, fields))
    {
      cfThrowMacro(path << ":" << lineNumber << ": unterminated quoted field");
    }
    const int xc = column("x");
    const int yc = column("y");
    const int zc = column("z");
    if (xc < 0 || yc < 0 || zc < 0)
    {
      cfThrowMacro(path << ": the columns line names no x, y, z columns");
    }
    const int needed = std::max({ xc, yc, zc }) + 1;
    if (static_cast<int>(fields.size()) < needed)
    {
      cfThrowMacro(path << ":" << lineNumber << ": " << fields.size() << " fields, at least " << needed << " expected");
    }
    Landmark landmark;
    landmark.Position = { { ParseNumber(fields[xc], path, lineNumber, "x"),
                            ParseNumber(fields[yc], path, lineNumber, "y"),
                            ParseNumber(fields[zc], path, lineNumber, "z") } };
    ToLPS(landmark.Position, system);
    const int lc = column("label");
    const int dc = column("desc");
    const int ic = column("id");
    if (lc >= 0 && lc < static_cast<int>(fields.size()))
    {
      landmark.Label = fields[lc];
    }
    else if (ic >= 0 && ic < static_cast<int>(fields.size()))
    {
      landmark.Label = fields[ic];
    }
    if (dc >= 0 && dc < static_cast<int>(fields.size()))
    {
      landmark.Description = fields[dc];
    }
    set.Add(landmark);
    sawData = true;
  }
  if (!sawData && text.find("# Markups fiducial file") == std::string::npos &&
      text.find("# columns") == std::string::npos)
  {
    cfThrowMacro(path << ": not a Slicer .fcsv file (no header, no points)");
  }
  return set;
}

void
WriteFcsv(const LandmarkSet & set, std::ostream & out, CoordinateSystem system)
{
  out.imbue(std::locale::classic());
  out.precision(std::numeric_limits<double>::max_digits10);
  out << "# Markups fiducial file version = 4.11\n";
  out << "# CoordinateSystem = " << CoordinateSystemToString(system) << '\n';
  out << "# columns = id,x,y,z,ow,ox,oy,oz,vis,sel,lock,label,desc,associatedNodeID\n";
  int id = 0;
  for (const auto & landmark : set)
  {
    std::array<double, 3> p = landmark.Position;
    ToLPS(p, system);
    out << ++id << ',' << p[0] << ',' << p[1] << ',' << p[2] << ",0,0,0,1,1,1,0," << QuoteCsv(landmark.Label) << ','
        << QuoteCsv(landmark.Description) << ",\n";
  }
}
} // namespace

LandmarkSet
ReadLandmarks(const std::string & path)
{
  LandmarkSet set;
  switch (FormatOf(path))
  {
    case LandmarkFormat::Json:
      set = ReadMarkupsJson(path);
      break;
    case LandmarkFormat::Fcsv:
      set = ReadFcsv(path);
      break;
    default:
      cfThrowMacro(path << ": unknown landmark format (readable: .mrk.json, .json, .fcsv)");
  }
  std::size_t index = 0;
  for (const auto & landmark : set)
  {
    ++index;
    for (const double x : landmark.Position)
    {
      if (std::abs(x) > MaximumCoordinateMagnitude)
      {
        cfThrowMacro(path << ": landmark " << index << " ('" << QuoteInputBytes(landmark.Label) << "') has coordinate "
                          << x << ", beyond +-" << MaximumCoordinateMagnitude << " mm: damaged coordinates");
      }
    }
  }
  return set;
}

void
WriteLandmarks(const LandmarkSet & landmarks, const std::string & path, CoordinateSystem system)
{
  const LandmarkFormat format = FormatOf(path);
  if (format == LandmarkFormat::Unknown)
  {
    cfThrowMacro(path << ": unknown landmark format (writable: .mrk.json, .json, .fcsv)");
  }
  for (std::size_t i = 0; i < landmarks.Size(); ++i)
  {
    const auto & p = landmarks[i].Position;
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
    {
      cfThrowMacro(path << ": landmark " << i + 1 << " ('" << landmarks[i].Label << "') has a non-finite coordinate");
    }
  }
  TemporaryOutputPath output(path);
  {
    std::ofstream out(output.GetPath(), std::ios::binary);
    if (!out)
    {
      cfThrowMacro(path << ": cannot open for writing");
    }
    if (format == LandmarkFormat::Json)
    {
      WriteMarkupsJson(landmarks, out, system);
    }
    else
    {
      WriteFcsv(landmarks, out, system);
    }
    out.close();
    if (!out)
    {
      cfThrowMacro(path << ": write failed (disk full?)");
    }
  }
  output.Commit();
}
} // namespace cf
