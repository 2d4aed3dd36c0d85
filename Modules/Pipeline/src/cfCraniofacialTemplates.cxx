#include "cfCraniofacialTemplates.h"

#include "cfLandmarkIO.h"
#include "cfMacro.h"
#include "cfMeshIO.h"

#include <nlohmann/json.hpp>

#include <fstream>
#include <set>

namespace cf
{
const char *
CraniofacialPartName(CraniofacialPart part)
{
  switch (part)
  {
    case CraniofacialPart::Cranium:
      return "cranium";
    case CraniofacialPart::Mandible:
      return "mandible";
    case CraniofacialPart::Face:
      return "face";
  }
  return "?";
}

CraniofacialTemplates
CraniofacialTemplates::Read(const std::string & folder)
{
  CraniofacialTemplates t;
  t.Folder = folder;
  const std::string descriptionPath = folder + "/template.json";
  std::ifstream     in(descriptionPath);
  if (!in)
  {
    cfThrowMacro(descriptionPath << ": cannot open (a templates folder is written by HeadPhantom --template)");
  }
  nlohmann::json description;
  try
  {
    in >> description;
  }
  catch (const std::exception & e)
  {
    cfThrowMacro(descriptionPath << ": not valid JSON (" << e.what() << ")");
  }
  if (!description.contains("meshes") || !description["meshes"].is_object())
  {
    cfThrowMacro(descriptionPath << ": no \"meshes\" object");
  }
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    const std::string name = CraniofacialPartName(static_cast<CraniofacialPart>(p));
    if (!description["meshes"].contains(name) || !description["meshes"][name].is_string())
    {
      cfThrowMacro(descriptionPath << ": no \"" << name << "\" mesh");
    }
    const std::string meshPath = folder + "/" + description["meshes"][name].get<std::string>();
    t.Meshes[p] = ReadMesh(meshPath);
    if (t.Meshes[p]->GetNumberOfPoints() == 0)
    {
      cfThrowMacro(meshPath << ": empty mesh");
    }
  }
  // Which mesh each landmark is on comes from template.json; the positions from the Slicer file (they agree,
  // the file is what users edit).
  std::map<std::string, unsigned int> partOfLabel;
  if (description.contains("landmarks"))
  {
    for (const auto & l : description["landmarks"])
    {
      const std::string mesh = l.value("mesh", "");
      const std::string label = l.value("name", "");
      for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
      {
        if (mesh == CraniofacialPartName(static_cast<CraniofacialPart>(p)))
        {
          partOfLabel[label] = p;
        }
      }
      if (partOfLabel.count(label) == 0)
      {
        cfThrowMacro(descriptionPath << ": landmark \"" << label << "\" is on mesh \"" << mesh
                                     << "\", not cranium, mandible or face");
      }
    }
  }
  const std::string landmarksPath = folder + "/landmarks.mrk.json";
  if (!partOfLabel.empty())
  {
    const LandmarkSet set = ReadLandmarks(landmarksPath);
    for (const auto & l : set)
    {
      const auto it = partOfLabel.find(l.Label);
      if (it != partOfLabel.end())
      {
        t.Landmarks[it->second].push_back(LabeledPoint{ l.Label, l.Position });
      }
    }
  }
  return t;
}

LandmarkList
SelectLandmarksByLabel(const LandmarkList & subject, const LandmarkList & templateLandmarks)
{
  std::set<std::string> labels;
  for (const auto & l : templateLandmarks)
  {
    labels.insert(l.Label);
  }
  LandmarkList selected;
  for (const auto & l : subject)
  {
    if (labels.count(l.Label))
    {
      selected.push_back(l);
    }
  }
  return selected;
}
} // namespace cf
