#include "cfCraniofacialCohortReader.h"

#include "cfCraniofacialPart.h"

#include "cfMacro.h"
#include "cfMeshIO.h"
#include "cfShapeRepresenter.h"

#include <algorithm>
#include <filesystem>

namespace cf
{
namespace fs = std::filesystem;

std::string
CraniofacialSegmentFileName(const std::string & segment, bool groundTruth)
{
  return groundTruth ? segment + "_template.vtk" : segment + ".vtk";
}

ShapeSampleSet::Pointer
ReadCraniofacialCohort(const std::string & folder, bool groundTruth, const std::function<void(double)> & progress)
{
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
  {
    cfThrowMacro(folder << ": not a folder");
  }
  std::vector<fs::path> subjects;
  for (const auto & entry : fs::directory_iterator(folder, ec))
  {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() && !name.empty() && name[0] != '.')
    {
      subjects.push_back(entry.path());
    }
  }
  std::sort(subjects.begin(), subjects.end());
  if (subjects.size() < 3)
  {
    cfThrowMacro(folder << ": " << subjects.size() << " subject folder(s), a model needs at least 3");
  }
  std::vector<std::string> names;
  for (const auto & s : subjects)
  {
    names.push_back(s.string());
  }
  return ReadCraniofacialCohort(names, groundTruth, progress);
}

ShapeSampleSet::Pointer
ReadCraniofacialCohort(const std::vector<std::string> & subjectFolders, bool groundTruth,
                       const std::function<void(double)> & progress)
{
  std::error_code       ec;
  std::vector<fs::path> subjects(subjectFolders.begin(), subjectFolders.end());
  if (subjects.size() < 3)
  {
    cfThrowMacro((subjects.empty() ? std::string("cohort") : subjects.front().parent_path().string())
                 << ": " << subjects.size() << " subject(s), a model needs at least 3");
  }

  std::vector<std::string> segments; // every part, in the order of CraniofacialPart
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    segments.emplace_back(CraniofacialPartName(CraniofacialPart(p)));
  }
  ShapeSampleSet::Pointer   samples = ShapeSampleSet::New();
  ShapeRepresenter::Pointer representer;
  for (size_t i = 0; i < subjects.size(); ++i)
  {
    std::vector<TriangleMesh::Pointer> meshes;
    for (const auto & segment : segments)
    {
      const fs::path file = subjects[i] / CraniofacialSegmentFileName(segment, groundTruth);
      if (!fs::is_regular_file(file, ec))
      {
        cfThrowMacro(file.string() << ": no such file");
      }
      TriangleMesh::Pointer mesh = ReadMesh(file.string());
      if (mesh->GetNumberOfPoints() == 0)
      {
        cfThrowMacro(file.string() << ": empty mesh");
      }
      // HeadPhantom writes the face regions as "region"; the representer's per-region tables read "Region".
      if (!mesh->HasPointData(ShapeRepresenter::RegionArrayName) && mesh->HasPointData("region"))
      {
        mesh->SetPointData(ShapeRepresenter::RegionArrayName, mesh->GetPointData("region"), true);
      }
      meshes.push_back(mesh);
    }
    if (!representer)
    {
      representer = ShapeRepresenter::New();
      for (size_t s = 0; s < segments.size(); ++s)
      {
        representer->AddSegment(segments[s], meshes[s]);
      }
      samples->SetRepresenter(representer);
    }
    // The representer names the segment, not the file: name the folder here so a user finds the culprit.
    try
    {
      samples->AddSubject(subjects[i].filename().string(),
                          { meshes[0].GetPointer(), meshes[1].GetPointer(), meshes[2].GetPointer() });
    }
    catch (const itk::ExceptionObject & e)
    {
      cfThrowMacro(subjects[i].string() << ": " << e.GetDescription());
    }
    if (progress)
    {
      progress(double(i + 1) / double(subjects.size()));
    }
  }
  return samples;
}
} // namespace cf
