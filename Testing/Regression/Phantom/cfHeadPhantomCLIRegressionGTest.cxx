// Runs the HeadPhantom CLI as a user would: a small cohort (complete folders, resume, refusal to mix
// parameters), one subject with its ground truth, the generic templates, and bad input (each must give one
// line on stderr, a non-zero exit code and no output).
#include "cfHeadAnatomy.h"
#include "cfHeadPhantomLatentModel.h"
#include "cfImageIO.h"
#include "cfLandmarkIO.h"
#include "cfMeshIO.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

#include "../Common/cfCLITestRunner.h"

namespace fs = std::filesystem;

namespace
{
const bool kCacheSet = [] {
  // The canonical meshes are shared with the Phantom module tests through this cache (built once).
  setenv("CRANIOFACE_PHANTOM_CACHE_DIR", CRANIOFACE_TEST_OUTPUT_DIR "/phantom-cache", 0);
  return true;
}();

using RunResult = cf::regression::CLIRunResult;

fs::path
WorkDir(const std::string & name)
{
  return cf::regression::FreshTestFolder("HeadPhantom", name);
}

RunResult
RunCLI(const std::string & arguments, const fs::path & dir)
{
  return cf::regression::RunCLI(CRANIOFACE_HEADPHANTOM_CLI, arguments, dir, true);
}

nlohmann::json
ReadJSON(const fs::path & path)
{
  std::ifstream  in(path);
  nlohmann::json j;
  in >> j;
  return j;
}

std::set<std::string>
Entries(const fs::path & dir)
{
  std::set<std::string> names;
  for (const auto & e : fs::directory_iterator(dir))
  {
    names.insert(e.path().filename().string());
  }
  return names;
}

using ImageType = itk::Image<short, 3>;

/** Trilinear CT value at a physical point. */
double
ValueAt(const ImageType * image, const std::array<double, 3> & p)
{
  itk::Point<double, 3> point;
  for (unsigned i = 0; i < 3; ++i)
  {
    point[i] = p[i];
  }
  const auto c = image->TransformPhysicalPointToContinuousIndex<double>(point);
  double     v = 0.0;
  for (int corner = 0; corner < 8; ++corner)
  {
    ImageType::IndexType idx;
    double               w = 1.0;
    for (unsigned d = 0; d < 3; ++d)
    {
      const double f = std::floor(c[d]);
      const int    bit = (corner >> d) & 1;
      idx[d] = static_cast<long>(f) + bit;
      w *= bit ? (c[d] - f) : (1.0 - (c[d] - f));
    }
    v += w * image->GetPixel(idx);
  }
  return v;
}
} // namespace

TEST(HeadPhantomCLI, CohortFoldersAreCompleteAndResumeSkipsThem)
{
  const fs::path dir = WorkDir("Cohort");
  const fs::path out = dir / "cohort";
  fs::create_directories(out);
  // A hidden folder left by a killed run (no such process) is cleaned away.
  fs::create_directories(out / ".subject_00009.tmp-999999999-0/subject_00009");

  const std::string common =
    "--seed 11 --spacing 3 --templateResolutionOnly --outputDirectory \"" + out.string() + "\"";
  RunResult r = RunCLI("--count 2 " + common, dir);
  ASSERT_EQ(r.ExitCode, 0) << (r.StderrLines.empty() ? "" : r.StderrLines[0]);
  EXPECT_EQ(r.Returns["numberOfSubjectsWritten"], "2");
  EXPECT_EQ(r.Returns["numberOfSubjectsSkipped"], "0");
  EXPECT_NE(r.Stdout.find("<filter-progress>"), std::string::npos) << "no progress reported";
  EXPECT_EQ(Entries(out), (std::set<std::string>{ "subject_00000", "subject_00001" }));

  for (const char * name : { "subject_00000", "subject_00001" })
  {
    const fs::path s = out / name;
    EXPECT_EQ(Entries(s),
              (std::set<std::string>{ "ct.nrrd",
                                      "cranium_template.vtk",
                                      "mandible_template.vtk",
                                      "face_template.vtk",
                                      "landmarks.mrk.json",
                                      "subject.json" }))
      << name;
    const auto j = ReadJSON(s / "subject.json");
    EXPECT_EQ(j["seed"], 11);
    EXPECT_EQ(j["latent"].size(), static_cast<size_t>(cf::HeadPhantomLatentModel::NumberOfFactors));
    EXPECT_EQ(j["latent"][0]["name"], "size");
    EXPECT_TRUE(j["sex"] == "male" || j["sex"] == "female");
    EXPECT_GE(j["age"].get<double>(), cf::HeadPhantomLatentModel::MinimumAge);
    EXPECT_LE(j["bmi"].get<double>(), cf::HeadPhantomLatentModel::MaximumBodyMassIndex);
    EXPECT_GT(j["measures"]["maximumCranialLength"].get<double>(), 150.0);
    EXPECT_LT(j["measures"]["maximumCranialLength"].get<double>(), 220.0);

    const auto image = cf::ReadImage<ImageType>((s / "ct.nrrd").string());
    const auto size = image->GetLargestPossibleRegion().GetSize();
    for (unsigned d = 0; d < 3; ++d)
    {
      EXPECT_EQ(size[d], j["volume"]["size"][d].get<std::size_t>());
      EXPECT_DOUBLE_EQ(image->GetSpacing()[d], 3.0);
    }
    // The landmarks lie on the volume's surfaces: noise-free bone crosses 300 HU at the bony ones.
    const auto landmarks = cf::ReadLandmarks((s / "landmarks.mrk.json").string());
    ASSERT_EQ(landmarks.Size(), 36u);
    for (const char * bony : { "nasion", "bregma", "opisthocranion" })
    {
      const double v = ValueAt(image, landmarks.GetPosition(bony));
      EXPECT_NEAR(v, cf::HeadAnatomy::BoneThresholdHU, 400.0) << name << ' ' << bony;
    }
    const auto face = cf::ReadMesh((s / "face_template.vtk").string());
    ASSERT_TRUE(face->HasPointData("region"));
    EXPECT_FALSE(face->HasPointData("searchDirection"));
    std::set<int> regions;
    const auto &  labels = face->GetPointData("region");
    for (Eigen::Index i = 0; i < labels.rows(); ++i)
    {
      regions.insert(static_cast<int>(labels(i, 0)));
    }
    EXPECT_EQ(regions, (std::set<int>{ 1, 2, 3, 4, 5, 6, 7, 8 }));
  }
  // Different subjects.
  EXPECT_NE(ReadJSON(out / "subject_00000/subject.json")["latent"][0]["value"],
            ReadJSON(out / "subject_00001/subject.json")["latent"][0]["value"]);

  // Resume: the complete folders are kept as they are, the missing subject is added.
  const auto before = fs::last_write_time(out / "subject_00000/ct.nrrd");
  r = RunCLI("--count 3 " + common, dir);
  ASSERT_EQ(r.ExitCode, 0) << (r.StderrLines.empty() ? "" : r.StderrLines[0]);
  EXPECT_EQ(r.Returns["numberOfSubjectsWritten"], "1");
  EXPECT_EQ(r.Returns["numberOfSubjectsSkipped"], "2");
  EXPECT_EQ(fs::last_write_time(out / "subject_00000/ct.nrrd"), before);
  EXPECT_EQ(Entries(out), (std::set<std::string>{ "subject_00000", "subject_00001", "subject_00002" }));

  // Other scanner parameters into the same folder: refused, nothing added.
  r = RunCLI("--count 4 --seed 11 --spacing 2.5 --templateResolutionOnly --outputDirectory \"" + out.string() + "\"",
             dir);
  EXPECT_NE(r.ExitCode, 0);
  ASSERT_EQ(r.StderrLines.size(), 1u);
  EXPECT_NE(r.StderrLines[0].find("other scanner parameters"), std::string::npos) << r.StderrLines[0];
  EXPECT_EQ(Entries(out), (std::set<std::string>{ "subject_00000", "subject_00001", "subject_00002" }));

  // A folder an earlier version of the phantom wrote (here: one latent factor changed): refused, nothing added.
  {
    auto subject = ReadJSON(out / "subject_00001/subject.json");
    subject["latent"][0]["value"] = subject["latent"][0]["value"].get<double>() + 0.5;
    std::ofstream(out / "subject_00001/subject.json") << subject.dump(2);
  }
  r = RunCLI("--count 4 " + common, dir);
  EXPECT_NE(r.ExitCode, 0);
  ASSERT_EQ(r.StderrLines.size(), 1u);
  EXPECT_NE(r.StderrLines[0].find("another version of the phantom"), std::string::npos) << r.StderrLines[0];
  EXPECT_EQ(Entries(out), (std::set<std::string>{ "subject_00000", "subject_00001", "subject_00002" }));
}

TEST(HeadPhantomCLI, OneSubjectWithGroundTruthAndDICOM)
{
  const fs::path  dir = WorkDir("OneSubject");
  const auto      at = [&dir](const char * name) { return "\"" + (dir / name).string() + "\""; };
  const RunResult r =
    RunCLI("--seed 3 --index 5 --spacing 3 --blurSigma 1 --noiseSigma 10 --metalArtifacts "
           "--vaultCutHeight 60 --outputVolume " +
             at("ct.nrrd") + " --outputDICOM " + at("dicom") + " --cranium " + at("cranium.vtp") + " --faceTemplate " +
             at("face.vtk") + " --landmarks " + at("lm.mrk.json") + " --subjectDescription " + at("subject.json"),
           dir);
  ASSERT_EQ(r.ExitCode, 0) << (r.StderrLines.empty() ? "" : r.StderrLines[0]);
  const auto j = ReadJSON(dir / "subject.json");
  EXPECT_EQ(j["index"], 5);
  EXPECT_EQ(r.Returns.at("sex"), j["sex"].get<std::string>());
  EXPECT_DOUBLE_EQ(j["scanner"]["vaultCutHeight"].get<double>(), 60.0);

  const auto image = cf::ReadImage<ImageType>((dir / "ct.nrrd").string());
  const auto dicom = cf::ReadImage<ImageType>((dir / "dicom").string());
  const auto size = image->GetLargestPossibleRegion().GetSize();
  EXPECT_EQ(r.Returns.at("volumeSize"),
            std::to_string(size[0]) + "," + std::to_string(size[1]) + "," + std::to_string(size[2]));
  ASSERT_EQ(dicom->GetLargestPossibleRegion().GetSize(), size);
  for (unsigned d = 0; d < 3; ++d)
  {
    EXPECT_NEAR(dicom->GetOrigin()[d], image->GetOrigin()[d], 1e-3);
  }
  const std::size_t n = image->GetLargestPossibleRegion().GetNumberOfPixels();
  EXPECT_TRUE(std::equal(image->GetBufferPointer(), image->GetBufferPointer() + n, dicom->GetBufferPointer()));
  // The vault is cut at z = 60 mm: the top slice centre lies at or below it.
  itk::Point<double, 3> top;
  ImageType::IndexType  last = { { 0, 0, static_cast<long>(size[2]) - 1 } };
  image->TransformIndexToPhysicalPoint(last, top);
  EXPECT_LE(top[2], 60.0 + 1e-6);
  // Blur before noise: the noise in the air keeps its full size (10 HU), it is not smoothed away.
  double sum = 0.0, sum2 = 0.0;
  long   count = 0;
  for (long k = 0; k < static_cast<long>(size[2]); ++k)
  {
    itk::Point<double, 3> p;
    image->TransformIndexToPhysicalPoint(ImageType::IndexType{ { 0, 0, k } }, p);
    if (p[2] < 10.0) // the metal streaks run through the axial slices of the teeth (z near -35 mm)
    {
      continue;
    }
    for (long i = 0; i < 16; ++i) // a 4x4 column in the corner of the field of view: air
    {
      const double v = image->GetPixel({ { i % 4, i / 4, k } });
      sum += v;
      sum2 += v * v;
      ++count;
    }
  }
  ASSERT_GT(count, 100);
  const double mean = sum / count;
  EXPECT_NEAR(mean, -1000.0, 3.0);
  EXPECT_NEAR(std::sqrt(sum2 / count - mean * mean), 10.0, 2.0);

  const auto cranium = cf::ReadMesh((dir / "cranium.vtp").string());
  EXPECT_GT(cranium->GetNumberOfPoints(), 100000);
  const auto face = cf::ReadMesh((dir / "face.vtk").string());
  EXPECT_TRUE(face->HasPointData("region"));
  EXPECT_EQ(cf::ReadLandmarks((dir / "lm.mrk.json").string()).Size(), 36u);
}

TEST(HeadPhantomCLI, TemplatesHaveLandmarksOnTheirVertices)
{
  const fs::path  dir = WorkDir("Templates");
  const fs::path  t = dir / "templates";
  const RunResult r = RunCLI("--templates \"" + t.string() + "\"", dir);
  ASSERT_EQ(r.ExitCode, 0) << (r.StderrLines.empty() ? "" : r.StderrLines[0]);
  EXPECT_EQ(
    Entries(t),
    (std::set<std::string>{
      "cranium_template.vtk", "mandible_template.vtk", "face_template.vtk", "landmarks.mrk.json", "template.json" }));
  const auto                                       j = ReadJSON(t / "template.json");
  std::map<std::string, cf::TriangleMesh::Pointer> meshes;
  for (const char * part : { "cranium", "mandible", "face" })
  {
    meshes[part] = cf::ReadMesh((t / j["meshes"][part].get<std::string>()).string());
    EXPECT_EQ(meshes[part]->GetNumberOfPoints(), j["numberOfVertices"][part].get<long>());
  }
  EXPECT_TRUE(meshes["face"]->HasPointData("region"));
  EXPECT_EQ(j["regions"].size(), 9u);
  ASSERT_EQ(j["landmarks"].size(), 36u);
  // Each landmark's template vertex is where the landmark is (within the template's resolution).
  for (const auto & l : j["landmarks"])
  {
    const auto & p = meshes[l["mesh"].get<std::string>()]->GetPoints();
    const long   v = l["templateVertex"].get<long>();
    ASSERT_GE(v, 0);
    ASSERT_LT(v, p.rows());
    const Eigen::Vector3d x(
      l["position"][0].get<double>(), l["position"][1].get<double>(), l["position"][2].get<double>());
    EXPECT_LT((p.row(v).transpose() - x).norm(), 6.0) << l["name"];
  }
}

TEST(HeadPhantomCLI, BadInputGivesOneLineNonZeroExitAndNoOutput)
{
  const fs::path dir = WorkDir("BadInput");
  const fs::path cohort = dir / "cohort";
  fs::create_directories(cohort);
  const fs::path aFile = dir / "not-a-folder";
  std::ofstream(aFile) << "x";
  const std::string                                      vol = " --outputVolume \"" + (dir / "ct.nrrd").string() + "\"";
  const std::string                                      coh = " --outputDirectory \"" + cohort.string() + "\"";
  const std::vector<std::pair<std::string, std::string>> cases = {
    { "--spacing -1" + vol, "spacing" },
    { "--spacing 0" + vol, "spacing" },
    { "--noiseSigma -5" + vol, "noiseSigma" },
    { "--count 0" + coh, "count" },
    { "--seed -2" + coh, "seed" },
    { "--frobnicate 3" + vol, "frobnicate" },
    { "--spacing abc" + vol, "spacing" },
    { "--count 2" + vol, "count" },
    { "", "no output" },
    { vol + coh, "one mode" },
    { "--outputDirectory \"" + (dir / "missing" / "deeper").string() + "\"", "missing" },
    { "--outputDirectory \"" + aFile.string() + "\"", "not-a-folder" },
    { "--outputVolume \"" + (dir / "missing" / "ct.nrrd").string() + "\"", "missing" },
    { "--templates \"" + cohort.parent_path().string() + "\"", "not empty" },
  };
  for (const auto & c : cases)
  {
    const RunResult r = RunCLI(c.first, dir);
    EXPECT_NE(r.ExitCode, 0) << c.first;
    ASSERT_EQ(r.StderrLines.size(), 1u) << c.first;
    EXPECT_NE(r.StderrLines[0].find(c.second), std::string::npos) << c.first << " -> " << r.StderrLines[0];
    EXPECT_FALSE(fs::exists(dir / "ct.nrrd")) << c.first;
    EXPECT_TRUE(fs::is_empty(cohort)) << c.first;
  }

  // A folder the user cannot write to (not testable as root, who may write anywhere).
  if (geteuid() != 0)
  {
    const fs::path locked = dir / "locked";
    fs::create_directories(locked);
    ::chmod(locked.c_str(), 0555);
    const RunResult r = RunCLI("--count 1 --spacing 3 --outputDirectory \"" + locked.string() + "\"", dir);
    ::chmod(locked.c_str(), 0755);
    EXPECT_NE(r.ExitCode, 0);
    ASSERT_EQ(r.StderrLines.size(), 1u);
    EXPECT_NE(r.StderrLines[0].find("writable"), std::string::npos) << r.StderrLines[0];
    EXPECT_TRUE(fs::is_empty(locked));
  }
  else
  {
    // /proc refuses new folders even to root.
    const RunResult r = RunCLI("--count 1 --spacing 3 --outputDirectory /proc/self", dir);
    EXPECT_NE(r.ExitCode, 0);
    EXPECT_EQ(r.StderrLines.size(), 1u);
  }
}

TEST(HeadPhantomCLI, CohortAsDICOMReadsBackWithTheRecordedGeometry)
{
  const fs::path dir = WorkDir("CohortDICOM");
  const fs::path out = dir / "cohort";
  fs::create_directories(out);
  const RunResult r = RunCLI("--seed 4 --index 7 --spacing 3 --volumeFormat dicom --meshFormat vtp "
                             "--templateResolutionOnly --outputDirectory \"" +
                               out.string() + "\"",
                             dir);
  ASSERT_EQ(r.ExitCode, 0) << (r.StderrLines.empty() ? "" : r.StderrLines[0]);
  const fs::path s = out / "subject_00007";
  EXPECT_EQ(Entries(s),
            (std::set<std::string>{ "ct_dicom",
                                    "cranium_template.vtp",
                                    "mandible_template.vtp",
                                    "face_template.vtp",
                                    "landmarks.mrk.json",
                                    "subject.json" }));
  const auto j = ReadJSON(s / "subject.json");
  EXPECT_EQ(j["files"]["ct_dicom"], "ct_dicom");
  EXPECT_EQ(j["files"]["landmarks"], "landmarks.mrk.json");
  const auto image = cf::ReadImage<ImageType>((s / "ct_dicom").string());
  for (unsigned d = 0; d < 3; ++d)
  {
    EXPECT_EQ(image->GetLargestPossibleRegion().GetSize(d), j["volume"]["size"][d].get<std::size_t>());
    EXPECT_NEAR(image->GetOrigin()[d], j["volume"]["origin"][d].get<double>(), 1e-3);
  }
  EXPECT_TRUE(cf::ReadMesh((s / "face_template.vtp").string())->HasPointData("region"));
}

TEST(HeadPhantomCLI, ClinicalScanningConditionsAreDrawnRecordedAndChecked)
{
  const fs::path dir = WorkDir("Clinical");
  const fs::path out = dir / "cohort";
  fs::create_directories(out);
  // --clinical with one flag overridden: poses within ±20°, everything else as the preset says.
  RunResult r = RunCLI("--count 3 --seed 5 --spacing 4 --templateResolutionOnly --clinical --maxRotation 20 "
                       "--outputDirectory \"" +
                         out.string() + "\"",
                       dir);
  ASSERT_EQ(r.ExitCode, 0) << (r.StderrLines.empty() ? "" : r.StderrLines[0]);
  int headRests = 0, vertebrae = 0;
  for (const char * name : { "subject_00000", "subject_00001", "subject_00002" })
  {
    const auto j = ReadJSON(out / name / "subject.json");
    ASSERT_TRUE(j.contains("scanningConditions")) << name;
    const auto & c = j["scanningConditions"];
    for (int a = 0; a < 3; ++a)
    {
      EXPECT_LE(std::abs(c["rotationDegrees"][a].get<double>()), 20.0) << name;
      EXPECT_LE(std::abs(c["translation"][a].get<double>()), 150.0) << name;
    }
    headRests += c["headRest"].get<bool>();
    vertebrae += c["vertebrae"].get<bool>();
    // The recorded matrix is a rotation (the frame rule: meshes and landmarks are posed by it).
    double       det = 0.0;
    const auto & m = c["anatomicalToScanner"];
    for (int k = 0; k < 3; ++k)
    {
      det += m[0][k].get<double>() * (m[1][(k + 1) % 3].get<double>() * m[2][(k + 2) % 3].get<double>() -
                                      m[1][(k + 2) % 3].get<double>() * m[2][(k + 1) % 3].get<double>());
    }
    EXPECT_NEAR(det, 1.0, 1e-9) << name;
  }
  EXPECT_EQ(headRests, 3);
  EXPECT_EQ(vertebrae, 3);

  // An impossible value: one line naming the flag, nothing written.
  const fs::path bad = dir / "bad";
  fs::create_directories(bad);
  r = RunCLI("--count 1 --maxRotation 200 --outputDirectory \"" + bad.string() + "\"", dir);
  EXPECT_NE(r.ExitCode, 0);
  ASSERT_EQ(r.StderrLines.size(), 1u);
  EXPECT_NE(r.StderrLines[0].find("--maxRotation"), std::string::npos) << r.StderrLines[0];
  EXPECT_TRUE(fs::is_empty(bad));
}
