// The cohort fitter's bookkeeping, without fitting: which entries of a cohort folder or list are subjects, and a run
// whose subjects all fail (failures.csv, stale partial folders, reuse of complete folders). The fits themselves are
// tested by Testing/Regression/Pipeline.
#include "cfCraniofacialCohortFitter.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace
{
namespace fs = std::filesystem;

fs::path
Fresh(const std::string & name)
{
  const fs::path dir = fs::path(CRANIOFACE_TEST_OUTPUT_DIR) / "PipelineCohortFitter" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void
Touch(const fs::path & file, const std::string & text = "x")
{
  fs::create_directories(file.parent_path());
  std::ofstream(file) << text;
}
} // namespace

TEST(CraniofacialCohortFitter, FindsCTFilesDICOMFoldersAndHeadPhantomSubjects)
{
  const fs::path dir = Fresh("find");
  Touch(dir / "cohort" / "a.nii.gz");
  Touch(dir / "cohort" / "a.mrk.json");
  Touch(dir / "cohort" / "b.nhdr");
  Touch(dir / "cohort" / "b.raw.gz"); // the NRRD's data file: not a subject
  Touch(dir / "cohort" / "notes.txt");
  Touch(dir / "cohort" / ".hidden.nrrd");
  Touch(dir / "cohort" / "dicom_subject" / "IM00001.dcm");
  Touch(dir / "cohort" / "subject_00007" / "ct.nrrd");
  Touch(dir / "cohort" / "subject_00007" / "landmarks.mrk.json");
  Touch(dir / "cohort" / "subject_00007" / "cranium_template.vtk");
  Touch(dir / "cohort" / "subject_00008" / "ct_dicom" / "IM00001.dcm");

  const auto s = cf::CraniofacialCohortFitter::FindSubjects((dir / "cohort").string());
  ASSERT_EQ(s.size(), 5u);
  EXPECT_EQ(s[0].Name, "a");
  EXPECT_EQ(s[0].LandmarksPath, (dir / "cohort" / "a.mrk.json").string());
  EXPECT_EQ(s[1].Name, "b");
  EXPECT_TRUE(s[1].LandmarksPath.empty());
  EXPECT_EQ(s[2].Name, "dicom_subject");
  EXPECT_EQ(s[2].ImagePath, (dir / "cohort" / "dicom_subject").string());
  EXPECT_EQ(s[3].Name, "subject_00007");
  EXPECT_EQ(s[3].ImagePath, (dir / "cohort" / "subject_00007" / "ct.nrrd").string());
  EXPECT_EQ(s[3].GroundTruthFolder, (dir / "cohort" / "subject_00007").string());
  EXPECT_FALSE(s[3].LandmarksPath.empty());
  EXPECT_EQ(s[4].ImagePath, (dir / "cohort" / "subject_00008" / "ct_dicom").string());
  EXPECT_TRUE(s[4].GroundTruthFolder.empty());

  // A list: relative to its folder, comments and blank lines skipped, ct.* named after its folder.
  Touch(dir / "list.txt", "# subjects\ncohort/subject_00007/ct.nrrd\n\n  cohort/b.nhdr  # the second\n");
  const auto l = cf::CraniofacialCohortFitter::FindSubjects((dir / "list.txt").string());
  ASSERT_EQ(l.size(), 2u);
  EXPECT_EQ(l[0].Name, "b");
  EXPECT_EQ(l[1].Name, "subject_00007");

  Touch(dir / "cohort" / "a.nrrd"); // a second subject "a"
  EXPECT_THROW(cf::CraniofacialCohortFitter::FindSubjects((dir / "cohort").string()), itk::ExceptionObject);
  Touch(dir / "missing.txt", "cohort/nothing.nrrd\n");
  EXPECT_THROW(cf::CraniofacialCohortFitter::FindSubjects((dir / "missing.txt").string()), itk::ExceptionObject);
  EXPECT_THROW(cf::CraniofacialCohortFitter::FindSubjects((dir / "none").string()), itk::ExceptionObject);
}

TEST(CraniofacialCohortFitter, FailuresAreRecordedAndStalePartialFoldersRemoved)
{
  const fs::path dir = Fresh("failures");
  Touch(dir / "in" / "truncated.nrrd", "NRRD0004\ntype: short\ndimension: 3\nsizes: 32 32 32\nencoding: raw\n\n12");
  Touch(dir / "in" / "garbage.mha", "not an image");
  Touch(dir / "out" / ".truncated.partial" / "cranium.vtk"); // an interrupted run's leftover
  Touch(dir / "out" / ".other.partial" / "fit.json");

  cf::CraniofacialTemplates templates;
  for (auto & m : templates.Meshes)
  {
    m = cf::TriangleMesh::New();
  }
  auto fitter = cf::CraniofacialCohortFitter::New();
  EXPECT_THROW(fitter->Run(), itk::ExceptionObject); // no templates
  fitter->SetTemplates(templates);
  fitter->SetSubjects(cf::CraniofacialCohortFitter::FindSubjects((dir / "in").string()));
  fitter->SetOutputDirectory((dir / "out").string());
  fitter->SetNumberOfWorkers(2);
  std::vector<std::size_t> done;
  fitter->SetProgressCallback([&done](const cf::CraniofacialCohortProgress & p) {
    EXPECT_EQ(p.Total, 2u);
    EXPECT_NE(p.Last, nullptr);
    done.push_back(p.Done);
  });
  fitter->Run();
  EXPECT_EQ(done, (std::vector<std::size_t>{ 1, 2 }));
  using Status = cf::CraniofacialCohortOutcome::StatusType;
  EXPECT_EQ(fitter->GetNumberOf(Status::Failed), 2u);
  ASSERT_EQ(fitter->GetOutcomes().size(), 2u);
  EXPECT_EQ(fitter->GetOutcomes()[0].Name, "garbage");
  EXPECT_NE(fitter->GetOutcomes()[0].Reason.find("garbage.mha"), std::string::npos) << fitter->GetOutcomes()[0].Reason;
  EXPECT_NE(fitter->GetOutcomes()[1].Reason.find("truncated.nrrd"), std::string::npos)
    << fitter->GetOutcomes()[1].Reason;
  EXPECT_EQ(fitter->GetOutcomes()[1].Reason.find('\n'), std::string::npos);

  std::ifstream            csv(dir / "out" / "failures.csv");
  std::vector<std::string> lines;
  for (std::string l; std::getline(csv, l);)
  {
    lines.push_back(l);
  }
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], "subject,input,reason");
  EXPECT_EQ(lines[1].rfind("garbage,", 0), 0u);
  EXPECT_EQ(lines[2].rfind("truncated,", 0), 0u);
  for (const auto & e : fs::directory_iterator(dir / "out"))
  {
    EXPECT_EQ(e.path().filename(), "failures.csv") << "left behind: " << e.path();
  }
}
