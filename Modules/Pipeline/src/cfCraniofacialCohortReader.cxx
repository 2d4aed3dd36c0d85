#include "cfCraniofacialCohortReader.h"

#include "cfCraniofacialPart.h"

#include "cfJSONProblem.h"
#include "cfMacro.h"
#include "cfMeshIO.h"
#include "cfShapeRepresenter.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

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
  const std::vector<std::string> subjects = ListCraniofacialCohortSubjects(folder);
  if (subjects.size() < 3)
  {
    cfThrowMacro(folder << ": " << subjects.size() << " subject folder(s), a model needs at least 3");
  }
  return ReadCraniofacialCohort(subjects, groundTruth, progress);
}

std::vector<std::string>
ListCraniofacialCohortSubjects(const std::string & folder)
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
  return std::vector<std::string>(subjects.begin(), subjects.end());
}

namespace
{
FaceCovariateValues
ReadSubjectDescriptionCovariates(const fs::path & file)
{
  const std::string   name = file.string();
  FaceCovariateValues v;
  try
  {
    std::ifstream  in(file, std::ios::binary);
    nlohmann::json j = nlohmann::json::parse(in);
    if (!j.is_object())
    {
      cfThrowMacro(name << ": not a JSON object");
    }
    if (j.contains("sex") && !j["sex"].is_null())
    {
      const double sex = j["sex"].is_string() ? ParseSex(j["sex"].get<std::string>(), name) : j["sex"].get<double>();
      if (std::isfinite(sex))
      {
        v.Set(FaceCovariate::Sex, sex, name);
      }
    }
    if (j.contains("age") && !j["age"].is_null())
    {
      v.Set(FaceCovariate::Age, j["age"].get<double>(), name);
    }
    if (j.contains("bmi") && !j["bmi"].is_null())
    {
      v.Set(FaceCovariate::BodyMassIndex, j["bmi"].get<double>(), name);
    }
  }
  catch (const nlohmann::json::exception & e)
  {
    cfThrowMacro(name << ": " << JSONProblem(e));
  }
  return v;
}
} // namespace

CohortCovariates
ReadCraniofacialCohortCovariates(const std::vector<std::string> & subjectFolders, const std::string & table,
                                 bool findTable)
{
  CohortCovariates out;
  if (subjectFolders.empty())
  {
    return out;
  }
  std::error_code ec;
  std::string     tableFile = table;
  if (tableFile.empty() && findTable)
  {
    const fs::path candidate = fs::path(subjectFolders.front()).parent_path() / CohortCovariatesFileName;
    if (fs::is_regular_file(candidate, ec))
    {
      tableFile = candidate.string();
    }
  }
  if (!tableFile.empty())
  {
    auto                  rows = ReadFaceCovariateTable(tableFile);
    std::set<std::string> used;
    for (const auto & folder : subjectFolders)
    {
      const std::string subject = fs::path(folder).filename().string();
      const auto        it = rows.find(subject);
      if (it == rows.end())
      {
        cfThrowMacro(tableFile << ": no row for subject " << QuoteInputBytes(subject, 80)
                               << " (add one, with empty cells for unknown values)");
      }
      out.Values.push_back(it->second);
      used.insert(subject);
    }
    std::vector<std::string> extra;
    for (const auto & row : rows)
    {
      if (used.count(row.first) == 0)
      {
        extra.push_back(row.first);
      }
    }
    if (!extra.empty())
    {
      out.Warnings.push_back(
        tableFile + ": " + std::to_string(extra.size()) +
        " row(s) for subjects not in the cohort, ignored (first: " + QuoteInputBytes(extra.front(), 80) + ")");
    }
    out.Source = tableFile;
    return out;
  }
  size_t described = 0;
  for (const auto & folder : subjectFolders)
  {
    described += fs::is_regular_file(fs::path(folder) / "subject.json", ec) ? 1 : 0;
  }
  if (described == 0)
  {
    return out;
  }
  for (const auto & folder : subjectFolders)
  {
    const fs::path file = fs::path(folder) / "subject.json";
    if (!fs::is_regular_file(file, ec))
    {
      cfThrowMacro(file.string() << ": missing (" << described << " of the " << subjectFolders.size()
                                 << " subjects have one; give the covariates as a table instead)");
    }
    out.Values.push_back(ReadSubjectDescriptionCovariates(file));
  }
  out.Source = "subject.json";
  return out;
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
