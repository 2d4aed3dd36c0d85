#include "cfCraniofacialCohortFitter.h"

#include "cfCraniofacialTemplateFittingFilter.h"
#include "cfImageIO.h"
#include "cfLandmarkIO.h"
#include "cfMacro.h"
#include "cfMeshIO.h"
#include "cfStringUtilities.h"
#include "cfTemporaryOutputPath.h"

#include "itkMultiThreaderBase.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

namespace cf
{
namespace
{
namespace fs = std::filesystem;
using ImageType = itk::Image<short, 3>;
using Clock = std::chrono::steady_clock;

double
SecondsSince(Clock::time_point start)
{
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/** The stem of a CT file name without its volume extension, or "" when the name is not a volume's. */
std::string
VolumeStem(const std::string & fileName)
{
  const std::string lower = ToLower(fileName);
  for (const char * ext : { ".nii.gz", ".nrrd", ".nhdr", ".mha", ".mhd", ".nii" })
  {
    if (EndsWith(lower, ext) && lower.size() > std::string(ext).size())
    {
      return fileName.substr(0, fileName.size() - std::string(ext).size());
    }
  }
  return "";
}

/** A subject from a folder (HeadPhantom subject or DICOM series) or a CT file; false when `path` is neither. */
bool
MakeSubject(const fs::path & path, bool fromList, CraniofacialCohortSubject & subject)
{
  std::error_code ec;
  if (fs::is_directory(path, ec))
  {
    subject.Name = path.filename().string();
    if (fs::is_regular_file(path / "ct.nrrd", ec))
    {
      subject.ImagePath = (path / "ct.nrrd").string();
    }
    else if (fs::is_directory(path / "ct_dicom", ec))
    {
      subject.ImagePath = (path / "ct_dicom").string();
    }
    else
    {
      subject.ImagePath = path.string(); // a DICOM series folder
      return true;
    }
    if (fs::is_regular_file(path / "landmarks.mrk.json", ec))
    {
      subject.LandmarksPath = (path / "landmarks.mrk.json").string();
    }
    if (fs::is_regular_file(path / "cranium_template.vtk", ec))
    {
      subject.GroundTruthFolder = path.string();
    }
    return true;
  }
  const std::string stem = VolumeStem(path.filename().string());
  if (stem.empty())
  {
    if (!fromList)
    {
      return false;
    }
    subject.Name = path.stem().string(); // a listed file is a CT whatever its name; ReadImage judges it
  }
  else
  {
    subject.Name = stem;
  }
  if (fromList && (subject.Name == "ct") && path.has_parent_path())
  {
    subject.Name = path.parent_path().filename().string();
  }
  subject.ImagePath = path.string();
  const fs::path landmarks = path.parent_path() / (subject.Name + ".mrk.json");
  if (fs::is_regular_file(landmarks, ec))
  {
    subject.LandmarksPath = landmarks.string();
  }
  return true;
}

std::string
CSVField(const std::string & s)
{
  if (s.find_first_of(",\"\n") == std::string::npos)
  {
    return s;
  }
  std::string q = "\"";
  for (char c : s)
  {
    q += c == '"' ? std::string("\"\"") : std::string(1, c);
  }
  return q + "\"";
}

nlohmann::json
SummaryToJSON(const RegistrationSummary & s)
{
  return { { "templateToSubjectMean", s.TemplateToSubjectMean },
           { "templateToSubjectP95", s.TemplateToSubjectP95 },
           { "templateToSubjectP99", s.TemplateToSubjectP99 },
           { "templateToSubjectMax", s.TemplateToSubjectMax },
           { "subjectToTemplateMean", s.SubjectToTemplateMean },
           { "subjectToTemplateP95", s.SubjectToTemplateP95 },
           { "subjectToTemplateP99", s.SubjectToTemplateP99 },
           { "subjectToTemplateMax", s.SubjectToTemplateMax },
           { "landmarkRMS", s.LandmarkRMS },
           { "matchedLandmarks", s.MatchedLandmarks },
           { "validVertices", s.ValidVertices },
           { "subjectPointsUsed", s.SubjectPointsUsed },
           { "minimumJacobianDeterminant", s.MinimumJacobianDeterminant },
           { "flippedTriangles", s.FlippedTriangles },
           { "iterations", s.Iterations },
           { "evaluations", s.Evaluations },
           { "numberOfParameters", s.NumberOfParameters },
           { "start", s.Start },
           { "poseSearchScore", s.PoseSearchScore },
           { "poseSearchRotation", s.PoseSearchRotation },
           { "poseSearchSeconds", s.PoseSearchSeconds },
           { "seconds", s.Seconds } };
}

/** Mean, p95, max distance of fitted vertex i to true vertex i over the fit's valid vertices. */
nlohmann::json
CorrespondenceError(const TriangleMesh & fit, const std::string & truthFile)
{
  TriangleMesh::Pointer truth = ReadMesh(truthFile);
  // Templates other than the phantom's generic ones (e.g. built with BuildCraniofacialTemplates) have no
  // vertex-by-vertex truth in a phantom subject folder: no figure rather than a failed subject.
  if (truth->GetNumberOfPoints() != fit.GetNumberOfPoints() || truth->GetTriangles() != fit.GetTriangles())
  {
    return nlohmann::json(nullptr);
  }
  const bool          hasValid = fit.HasPointData("Valid");
  std::vector<double> d;
  for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(fit.GetNumberOfPoints()); ++i)
  {
    if (!hasValid || fit.GetPointData("Valid")(i, 0) > 0.5)
    {
      d.push_back((fit.GetPoints().row(i) - truth->GetPoints().row(i)).norm());
    }
  }
  nlohmann::json j{ { "validVertices", d.size() }, { "mean", 0.0 }, { "p95", 0.0 }, { "max", 0.0 } };
  if (!d.empty())
  {
    double sum = 0.0;
    for (double x : d)
    {
      sum += x;
    }
    j["mean"] = sum / double(d.size());
    j["max"] = *std::max_element(d.begin(), d.end());
    const auto k = static_cast<std::ptrdiff_t>(std::min(d.size() - 1, static_cast<std::size_t>(0.95 * d.size())));
    std::nth_element(d.begin(), d.begin() + k, d.end());
    j["p95"] = d[static_cast<std::size_t>(k)];
  }
  return j;
}

void
WriteTextFile(const fs::path & file, const std::string & text)
{
  TemporaryOutputPath output(file.string());
  {
    std::ofstream out(output.GetPath());
    out << text;
    if (!out)
    {
      cfThrowMacro(file.string() << ": cannot write");
    }
  }
  output.Commit();
}

bool
IsComplete(const fs::path & folder)
{
  std::error_code ec;
  for (const auto & f : CraniofacialCohortFitter::SubjectFileNames())
  {
    if (!fs::is_regular_file(folder / f, ec))
    {
      return false;
    }
  }
  return true;
}

/** The settings a fit depends on; a complete folder is reused only when its fit.json has the same. */
nlohmann::json
Settings(const CraniofacialCohortSubject & s, const std::string & templates, double bone, double skin)
{
  return {
    { "templates", templates }, { "boneThreshold", bone }, { "skinThreshold", skin }, { "landmarks", s.LandmarksPath }
  };
}

bool
SameSettings(const fs::path & fitJSON, const nlohmann::json & settings)
{
  try
  {
    std::ifstream in(fitJSON);
    return nlohmann::json::parse(in).at("settings") == settings;
  }
  catch (const std::exception &)
  {
    return false;
  }
}

/** Fits one subject into `folder` (created) and returns its fit.json. */
nlohmann::json
FitSubject(const CraniofacialCohortSubject & subject, const CraniofacialTemplates & templates, double bone, double skin,
           const fs::path & folder)
{
  const auto         start = Clock::now();
  nlohmann::json     seconds;
  ImageType::Pointer image = ReadImage<ImageType>(subject.ImagePath);
  const LandmarkList landmarks =
    subject.LandmarksPath.empty() ? LandmarkList() : ReadLandmarks(subject.LandmarksPath).GetLandmarks();
  seconds["read"] = SecondsSince(start);

  using FilterType = CraniofacialTemplateFittingFilter<ImageType>;
  auto fitter = FilterType::New();
  fitter->SetInput(image);
  fitter->SetInputName(subject.ImagePath);
  fitter->SetTemplates(templates);
  fitter->SetSubjectLandmarks(landmarks);
  fitter->SetNumberOfThreads(1);
  fitter->GetSurfacesFilter()->SetBoneThreshold(bone);
  fitter->GetSurfacesFilter()->SetSkinThreshold(skin);
  image = nullptr;
  fitter->Update();
  seconds["surfaces"] = fitter->GetSurfaceSeconds();

  nlohmann::json j;
  j["subject"] = subject.Name;
  j["input"] = subject.ImagePath;
  j["chosenBoneThreshold"] = fitter->GetSurfacesFilter()->GetChosenBoneThreshold();
  j["chosenSkinThreshold"] = fitter->GetSurfacesFilter()->GetChosenSkinThreshold();
  const auto writeStart = Clock::now();
  fs::create_directories(folder);
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    const auto        part = static_cast<CraniofacialPart>(p);
    const std::string name = CraniofacialPartName(part);
    j["fits"][name] = SummaryToJSON(fitter->GetSummary(part));
    if (part == CraniofacialPart::Face)
    {
      j["fits"][name]["startedFromBones"] = fitter->GetFaceStartedFromBones(); // else from the cranium's pose
    }
    seconds[name] = fitter->GetSummary(part).Seconds;
    WriteMesh(fitter->GetOutput(part), (folder / (name + ".vtk")).string());
  }
  seconds["write"] = SecondsSince(writeStart);
  if (!subject.GroundTruthFolder.empty())
  {
    for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
    {
      const auto        part = static_cast<CraniofacialPart>(p);
      const std::string name = CraniofacialPartName(part);
      j["correspondenceError"][name] = CorrespondenceError(
        *fitter->GetOutput(part), (fs::path(subject.GroundTruthFolder) / (name + "_template.vtk")).string());
    }
  }
  seconds["total"] = SecondsSince(start);
  j["seconds"] = seconds;
  return j;
}

/** Restores ITK's global default number of threads on scope exit. */
struct GlobalThreadsGuard
{
  explicit GlobalThreadsGuard(itk::ThreadIdType n)
    : Saved(itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads())
  {
    itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(n);
  }
  ~GlobalThreadsGuard() { itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(Saved); }
  GlobalThreadsGuard(const GlobalThreadsGuard &) = delete;
  GlobalThreadsGuard &
                    operator=(const GlobalThreadsGuard &) = delete;
  itk::ThreadIdType Saved;
};
} // namespace

const std::vector<std::string> &
CraniofacialCohortFitter::SubjectFileNames()
{
  static const std::vector<std::string> names{ "cranium.vtk", "mandible.vtk", "face.vtk", "fit.json" };
  return names;
}

std::size_t
CraniofacialCohortFitter::GetNumberOf(CraniofacialCohortOutcome::StatusType status) const
{
  return static_cast<std::size_t>(
    std::count_if(m_Outcomes.begin(), m_Outcomes.end(), [status](const CraniofacialCohortOutcome & o) {
      return o.Status == status;
    }));
}

std::vector<CraniofacialCohortSubject>
CraniofacialCohortFitter::FindSubjects(const std::string & input)
{
  std::error_code                        ec;
  std::vector<CraniofacialCohortSubject> subjects;
  if (fs::is_directory(input, ec))
  {
    for (const auto & entry : fs::directory_iterator(input, ec))
    {
      const std::string         name = entry.path().filename().string();
      CraniofacialCohortSubject s;
      if (!name.empty() && name[0] != '.' && MakeSubject(entry.path(), false, s))
      {
        subjects.push_back(s);
      }
    }
  }
  else if (fs::is_regular_file(input, ec))
  {
    std::ifstream  in(input);
    const fs::path base = fs::path(input).parent_path();
    int            lineNumber = 0;
    for (std::string line; std::getline(in, line);)
    {
      ++lineNumber;
      line = line.substr(0, line.find('#'));
      const auto first = line.find_first_not_of(" \t\r");
      if (first == std::string::npos)
      {
        continue;
      }
      line = line.substr(first, line.find_last_not_of(" \t\r") - first + 1);
      fs::path path(line);
      if (path.is_relative())
      {
        path = base / path;
      }
      if (!fs::exists(path, ec))
      {
        // The line is the file's bytes: a binary file given as the list must not reach the terminal raw.
        cfThrowMacro(input << ":" << lineNumber << ": " << QuoteInputBytes(path.string(), 200)
                           << ": no such file or folder");
      }
      CraniofacialCohortSubject s;
      MakeSubject(path, true, s);
      subjects.push_back(s);
    }
  }
  else
  {
    cfThrowMacro(input << ": no such folder or file");
  }
  if (subjects.empty())
  {
    cfThrowMacro(input << ": no subjects (CT files, DICOM folders or HeadPhantom subject folders)");
  }
  std::sort(subjects.begin(),
            subjects.end(),
            [](const CraniofacialCohortSubject & a, const CraniofacialCohortSubject & b) { return a.Name < b.Name; });
  for (std::size_t i = 1; i < subjects.size(); ++i)
  {
    if (subjects[i].Name == subjects[i - 1].Name)
    {
      cfThrowMacro(input << ": two subjects named '" << subjects[i].Name << "' (" << subjects[i - 1].ImagePath
                         << " and " << subjects[i].ImagePath << ")");
    }
  }
  return subjects;
}

void
CraniofacialCohortFitter::Run()
{
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    if (m_Templates.Meshes[p].IsNull())
    {
      cfThrowMacro("CraniofacialCohortFitter: no " << CraniofacialPartName(static_cast<CraniofacialPart>(p))
                                                   << " template (SetTemplates)");
    }
  }
  const fs::path  out(m_OutputDirectory);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (!fs::is_directory(out, ec))
  {
    cfThrowMacro(m_OutputDirectory << ": cannot create the output folder");
  }
  std::map<std::string, std::size_t> names;
  for (std::size_t i = 0; i < m_Subjects.size(); ++i)
  {
    const std::string & n = m_Subjects[i].Name;
    if (n.empty() || n[0] == '.' || n.find('/') != std::string::npos || n == "failures.csv")
    {
      cfThrowMacro(m_Subjects[i].ImagePath << ": '" << n << "' cannot be a subject folder name");
    }
    if (!names.emplace(n, i).second)
    {
      cfThrowMacro(m_OutputDirectory << ": two subjects named '" << n << "'");
    }
  }
  // Interrupted runs: their hidden partial folders are stale.
  for (const auto & entry : fs::directory_iterator(out, ec))
  {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() && name.size() > 9 && name[0] == '.' && EndsWith(name, ".partial"))
    {
      fs::remove_all(entry.path(), ec);
    }
  }
  const std::string templatesFolder =
    m_Templates.Folder.empty() ? std::string() : fs::weakly_canonical(m_Templates.Folder).string();

  const std::size_t total = m_Subjects.size();
  m_Outcomes.assign(total, CraniofacialCohortOutcome());
  unsigned int workers = m_NumberOfWorkers ? m_NumberOfWorkers : std::max(1u, std::thread::hardware_concurrency());
  workers = static_cast<unsigned int>(std::min<std::size_t>(workers, std::max<std::size_t>(total, 1)));

  const auto               start = Clock::now();
  std::atomic<std::size_t> next{ 0 };
  std::mutex               lock;
  std::size_t              done = 0, fitted = 0;
  double                   fitSeconds = 0.0;
  auto                     work = [&]() {
    // Each worker fits with its own copy of the templates: no mesh is shared between threads.
    CraniofacialTemplates templates = m_Templates;
    for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
    {
      templates.Meshes[p] = TriangleMesh::New();
      templates.Meshes[p]->DeepCopy(m_Templates.Meshes[p]);
    }
    for (std::size_t i; (i = next++) < total;)
    {
      const CraniofacialCohortSubject & s = m_Subjects[i];
      CraniofacialCohortOutcome         o;
      o.Name = s.Name;
      o.ImagePath = s.ImagePath;
      const fs::path       final = out / s.Name;
      const fs::path       partial = out / ("." + s.Name + ".partial");
      const nlohmann::json settings = Settings(s, templatesFolder, m_BoneThreshold, m_SkinThreshold);
      const auto           subjectStart = Clock::now();
      std::error_code      e;
      if (IsComplete(final) && SameSettings(final / "fit.json", settings))
      {
        o.Status = CraniofacialCohortOutcome::StatusType::Reused;
      }
      else
      {
        try
        {
          fs::remove_all(partial, e);
          nlohmann::json j = FitSubject(s, templates, m_BoneThreshold, m_SkinThreshold, partial);
          j["settings"] = settings;
          WriteTextFile(partial / "fit.json", j.dump(2) + "\n");
          fs::remove_all(final, e);
          fs::rename(partial, final);
          o.Status = CraniofacialCohortOutcome::StatusType::Fitted;
        }
        catch (const itk::ExceptionObject & x)
        {
          o.Reason = OneLine(x.GetDescription());
        }
        catch (const std::exception & x)
        {
          o.Reason = OneLine(s.ImagePath + ": " + x.what());
        }
        if (o.Status == CraniofacialCohortOutcome::StatusType::Failed)
        {
          fs::remove_all(partial, e);
        }
        o.Seconds = SecondsSince(subjectStart);
      }
      std::lock_guard<std::mutex> guard(lock);
      m_Outcomes[i] = o;
      ++done;
      if (o.Status != CraniofacialCohortOutcome::StatusType::Reused)
      {
        ++fitted;
        fitSeconds += o.Seconds;
      }
      if (m_ProgressCallback)
      {
        CraniofacialCohortProgress progress;
        progress.Done = done;
        progress.Total = total;
        progress.Last = &m_Outcomes[i];
        progress.ElapsedSeconds = SecondsSince(start);
        // Subjects not started yet are assumed to need fitting, at the mean time of those fitted so far.
        const std::size_t left = total - done;
        progress.RemainingSeconds = fitted ? fitSeconds / double(fitted) * double(left) / double(workers) : 0.0;
        m_ProgressCallback(progress);
      }
    }
  };
  {
    const GlobalThreadsGuard singleThreaded(1);
    std::vector<std::thread> threads;
    for (unsigned int w = 1; w < workers; ++w)
    {
      threads.emplace_back(work);
    }
    work();
    for (auto & t : threads)
    {
      t.join();
    }
  }

  std::string csv = "subject,input,reason\n";
  for (const auto & o : m_Outcomes)
  {
    if (o.Status == CraniofacialCohortOutcome::StatusType::Failed)
    {
      csv += CSVField(o.Name) + "," + CSVField(o.ImagePath) + "," + CSVField(o.Reason) + "\n";
    }
  }
  WriteTextFile(out / "failures.csv", csv);
}

void
CraniofacialCohortFitter::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Subjects: " << m_Subjects.size() << '\n';
  os << indent << "Templates: " << (m_Templates.Folder.empty() ? "(in memory)" : m_Templates.Folder) << '\n';
  os << indent << "OutputDirectory: " << m_OutputDirectory << '\n';
  os << indent << "NumberOfWorkers: " << m_NumberOfWorkers << '\n';
  os << indent << "BoneThreshold: " << m_BoneThreshold << '\n';
  os << indent << "SkinThreshold: " << m_SkinThreshold << '\n';
}
} // namespace cf
