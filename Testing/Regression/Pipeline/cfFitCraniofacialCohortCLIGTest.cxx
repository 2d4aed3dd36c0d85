// FitCraniofacialCohort on a small HeadPhantom cohort at 1.5 mm (MakePipelineCohort.cmake): 3 NRRD subjects,
// 1 DICOM subject, 1 truncated volume. Its model (fit/model.h5) is the fixture PipelineFittedCohort of the
// ReconstructFace tests.
#include "cfPipelineCLITestHelpers.h"

#include <map>

using namespace cfPipelineTest;

// The whole cohort with 2 workers: 4 subjects fitted (one from DICOM), the truncated volume reported with its file
// name, exit 0, the model built; the correspondence error against the phantom's ground truth in fit.json. Then a
// rerun reuses every subject without touching it, and an interrupted run resumes. (One test: the fits are the
// expensive part, and each step needs the previous one's folder.)
TEST(FitCraniofacialCohortCLI, FitsReportsFailuresBuildsTheModelReusesAndResumes)
{
  const fs::path dir = FreshTestFolder("PipelineCLI", "fit");
  const fs::path out = dir / "out";
  fs::create_directories(out);
  const std::string args = "--inputDirectory " + Q(Data / "cohort") + " --templates " + Q(Templates) +
                           " --skinThreshold -400 --threads 2 --useLandmarks --outputModel " + Q(dir / "model.h5") +
                           " " + Q(out);
  double             firstSeconds = 0;
  const CLIRunResult r = RunTimed(CF_FIT_COHORT_CLI, args, dir, &firstSeconds);
  ASSERT_EQ(r.ExitCode, 0) << Errors(r);
  EXPECT_TRUE(r.StderrLines.empty()) << Errors(r);
  EXPECT_EQ(r.Returns.at("numberOfSubjectsFitted"), "4");
  EXPECT_EQ(r.Returns.at("numberOfSubjectsReused"), "0");
  EXPECT_EQ(r.Returns.at("numberOfSubjectsFailed"), "1");
  std::cout << "first run: " << firstSeconds << " s\n";

  const auto failures = Lines(out / "failures.csv");
  ASSERT_EQ(failures.size(), 2u);
  EXPECT_EQ(failures[0], "subject,input,reason");
  EXPECT_EQ(failures[1].rfind("broken,", 0), 0u) << failures[1];
  EXPECT_NE(failures[1].find("broken.nrrd:"), std::string::npos) << failures[1]; // the reason names the file
  EXPECT_NE(r.Stdout.find("broken: FAILED"), std::string::npos) << r.Stdout;
  EXPECT_NE(r.Stdout.find("4 fitted, 0 reused, 1 failed"), std::string::npos) << r.Stdout;

  std::map<std::string, double> meanCorrespondence;
  for (int i = 0; i < 4; ++i)
  {
    const std::string name = "subject_0000" + std::to_string(i);
    SCOPED_TRACE(name);
    const fs::path subject = out / name;
    const auto     fit = ReadJSON(subject / "fit.json");
    EXPECT_EQ(fit.at("input").get<std::string>().find(i == 3 ? "ct_dicom" : "ct.nrrd") != std::string::npos, true);
    EXPECT_FALSE(fit.at("settings").at("landmarks").get<std::string>().empty());
    for (const char * part : Parts)
    {
      SCOPED_TRACE(part);
      const auto mesh = cf::ReadMesh((subject / (std::string(part) + ".vtk")).string());
      const auto truth = cf::ReadMesh((Data / "cohort" / name / (std::string(part) + "_template.vtk")).string());
      ASSERT_EQ(mesh->GetNumberOfPoints(), truth->GetNumberOfPoints());
      EXPECT_TRUE(mesh->HasPointData("Valid"));
      EXPECT_LE(fit.at("fits").at(part).at("templateToSubjectMean").get<double>(), 0.5);
      const auto & e = fit.at("correspondenceError").at(part);
      std::cout << name << " " << part << ": correspondence mean " << e.at("mean") << " p95 " << e.at("p95") << " max "
                << e.at("max") << " mm\n";
      // Every subject within the bone parts' target (at 1.5 mm voxels here); the cohort means below.
      EXPECT_LE(e.at("mean").get<double>(), 1.5);
      meanCorrespondence[part] += e.at("mean").get<double>() / 4.0;
      EXPECT_LE(e.at("mean").get<double>(), e.at("p95").get<double>());
      EXPECT_LE(e.at("p95").get<double>(), e.at("max").get<double>());
      EXPECT_GE(e.at("validVertices").get<double>(), 0.9 * mesh->GetNumberOfPoints());
    }
  }
  // Issue 12's targets for the cohort mean: 1.5 / 1.5 / 1.0 mm (cranium / mandible / face).
  for (const char * part : Parts)
  {
    std::cout << part << ": cohort mean correspondence " << meanCorrespondence[part] << " mm\n";
    EXPECT_LE(meanCorrespondence[part], std::string(part) == "face" ? 1.0 : 1.5) << part;
  }
  EXPECT_GT(fs::file_size(dir / "model.h5"), 1000u);
  EXPECT_FALSE(HasHiddenEntries(out));

  // Rerun: everything reused, nothing rewritten; the broken volume is tried again and fails again.
  const auto   before = fs::last_write_time(out / "subject_00000" / "cranium.vtk");
  double       rerunSeconds = 0;
  CLIRunResult again = RunTimed(CF_FIT_COHORT_CLI,
                                "--inputDirectory " + Q(Data / "cohort") + " --templates " + Q(Templates) +
                                  " --skinThreshold -400 --threads 2 --useLandmarks " + Q(out),
                                dir,
                                &rerunSeconds);
  ASSERT_EQ(again.ExitCode, 0) << Errors(again);
  EXPECT_EQ(again.Returns.at("numberOfSubjectsReused"), "4");
  EXPECT_EQ(again.Returns.at("numberOfSubjectsFitted"), "0");
  EXPECT_EQ(again.Returns.at("numberOfSubjectsFailed"), "1");
  EXPECT_EQ(fs::last_write_time(out / "subject_00000" / "cranium.vtk"), before);
  EXPECT_LT(rerunSeconds, 0.5 * firstSeconds);
  std::cout << "rerun: " << rerunSeconds << " s\n";

  // An interrupted run, as a run killed while writing subject_00001 leaves it (its folder missing, a stale
  // partial one), plus a stale partial folder of a complete subject. The rerun, with 1 worker instead of 2,
  // removes the stale folders, recomputes subject_00001 only, and gets the same meshes.
  const auto firstFace = cf::ReadMesh((out / "subject_00001" / "face.vtk").string());
  fs::remove_all(out / "subject_00001");
  fs::create_directories(out / ".subject_00001.partial");
  std::ofstream(out / ".subject_00001.partial" / "cranium.vtk") << "half a mesh";
  fs::create_directories(out / ".subject_00002.partial");
  CLIRunResult resumed = RunTimed(CF_FIT_COHORT_CLI,
                                  "--inputDirectory " + Q(Data / "cohort") + " --templates " + Q(Templates) +
                                    " --skinThreshold -400 --threads 1 --useLandmarks --quiet " + Q(out),
                                  dir);
  ASSERT_EQ(resumed.ExitCode, 0) << Errors(resumed);
  EXPECT_EQ(resumed.Returns.at("numberOfSubjectsFitted"), "1");
  EXPECT_EQ(resumed.Returns.at("numberOfSubjectsReused"), "3");
  EXPECT_EQ(resumed.Returns.at("numberOfSubjectsFailed"), "1");
  EXPECT_EQ(resumed.Stdout.find("FitCraniofacialCohort: ["), std::string::npos) << "--quiet: no per-subject lines";
  EXPECT_FALSE(HasHiddenEntries(out));
  EXPECT_EQ(fs::last_write_time(out / "subject_00000" / "cranium.vtk"), before);
  const auto refitted = cf::ReadMesh((out / "subject_00001" / "face.vtk").string());
  ASSERT_EQ(refitted->GetNumberOfPoints(), firstFace->GetNumberOfPoints());
  EXPECT_EQ((refitted->GetPoints() - firstFace->GetPoints()).cwiseAbs().maxCoeff(), 0.0)
    << "1 worker and 2 workers must give the same fit";
}

TEST(FitCraniofacialCohortCLI, BadInputsAreOneLineErrors)
{
  const fs::path dir = FreshTestFolder("PipelineCLI", "bad");
  const fs::path out = dir / "out";
  fs::create_directories(out);
  // A list that does not exist: the CLI's own check, before any work.
  CLIRunResult r = RunTimed(CF_FIT_COHORT_CLI, "--inputList " + Q(dir / "none.txt") + " " + Q(out), dir);
  EXPECT_NE(r.ExitCode, 0);
  EXPECT_EQ(r.StderrLines.size(), 1u) << Errors(r);
  // No templates.
  r = RunTimed(CF_FIT_COHORT_CLI, "--inputDirectory " + Q(Data / "cohort") + " " + Q(out), dir);
  EXPECT_NE(r.ExitCode, 0);
  ASSERT_EQ(r.StderrLines.size(), 1u) << Errors(r);
  EXPECT_NE(r.StderrLines[0].find("--templates"), std::string::npos) << r.StderrLines[0];
  // Only a broken volume: nothing fitted is a failure of the run, with the reason on record.
  std::ofstream(dir / "broken.txt") << (Data / "cohort" / "broken.nrrd").string() << "\n";
  r = RunTimed(
    CF_FIT_COHORT_CLI, "--inputList " + Q(dir / "broken.txt") + " --templates " + Q(Templates) + " " + Q(out), dir);
  EXPECT_NE(r.ExitCode, 0);
  ASSERT_EQ(r.StderrLines.size(), 1u) << Errors(r);
  EXPECT_NE(r.StderrLines[0].find("no subject could be fitted"), std::string::npos) << r.StderrLines[0];
  EXPECT_EQ(Lines(out / "failures.csv").size(), 2u);
}

// Scans that are not a head CT, among good ones: an empty volume, a chest CT, a head scanned over the vault only and
// an MR image of a head. FitCraniofacialCohort fits the good subject and lists each of the others in failures.csv with
// a reason that says what is wrong; ReconstructFace stops with that one line and writes nothing.
TEST(FitCraniofacialCohortCLI, ScansThatAreNotAHeadCTAreListedAsFailures)
{
  const fs::path dir = FreshTestFolder("PipelineCLI", "notahead");
  const fs::path out = dir / "out";
  fs::create_directories(out);
  const auto    expected = WriteScansThatAreNotAHeadCT(dir);
  std::ofstream list(dir / "list.txt");
  list << (Data / "cohort" / "subject_00000").string() << "\n";
  for (const auto & e : expected)
  {
    list << e.first << ".nrrd\n";
  }
  list.close();
  const CLIRunResult r = RunTimed(CF_FIT_COHORT_CLI,
                                  "--inputList " + Q(dir / "list.txt") + " --templates " + Q(Templates) +
                                    " --skinThreshold -400 --threads 2 " + Q(out),
                                  dir);
  ASSERT_EQ(r.ExitCode, 0) << Errors(r);
  EXPECT_EQ(r.Returns.at("numberOfSubjectsFitted"), "1");
  EXPECT_EQ(r.Returns.at("numberOfSubjectsFailed"), std::to_string(expected.size()));
  std::map<std::string, std::string> reason;
  for (const auto & line : Lines(out / "failures.csv"))
  {
    reason[line.substr(0, line.find(','))] = line;
  }
  for (const auto & [name, what] : expected)
  {
    ASSERT_EQ(reason.count(name), 1u) << name;
    EXPECT_NE(reason[name].find(what), std::string::npos) << reason[name];
    EXPECT_FALSE(fs::exists(out / name / "face.vtk")) << name;
  }
}
