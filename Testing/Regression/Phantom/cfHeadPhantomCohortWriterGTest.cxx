// cf::HeadPhantomCohortWriter used from C++: the same volume at any thread count (blur and noise included),
// the parameter checks, and a cohort folder that is not a subject folder.
#include "cfHeadPhantomCohortWriter.h"

#include "itkMultiThreaderBase.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace
{
const bool kCacheSet = [] {
  setenv("CRANIOFACE_PHANTOM_CACHE_DIR", CRANIOFACE_TEST_OUTPUT_DIR "/phantom-cache", 0);
  return true;
}();

cf::HeadPhantomCohortWriter::Pointer
SmallScanner()
{
  auto w = cf::HeadPhantomCohortWriter::New();
  w->SetSeed(5);
  w->SetSpacing(3.0);
  w->SetBlurSigma(1.5);
  w->SetNoiseSigma(15.0);
  return w;
}
} // namespace

TEST(HeadPhantomCohortWriter, VolumeIsTheSameAtAnyThreadCount)
{
  const auto before = itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads();
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(1);
  const auto one = SmallScanner()->RenderVolume(2);
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(4);
  const auto four = SmallScanner()->RenderVolume(2);
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(before);
  ASSERT_EQ(one->GetLargestPossibleRegion(), four->GetLargestPossibleRegion());
  const std::size_t n = one->GetLargestPossibleRegion().GetNumberOfPixels();
  EXPECT_TRUE(std::equal(one->GetBufferPointer(), one->GetBufferPointer() + n, four->GetBufferPointer()));
  // And it is a head: bone, soft tissue and air are all there.
  const auto [lo, hi] = std::minmax_element(one->GetBufferPointer(), one->GetBufferPointer() + n);
  EXPECT_LT(*lo, -900);
  EXPECT_GT(*hi, 1000);
}

TEST(HeadPhantomCohortWriter, ImpossibleParametersNameTheParameter)
{
  const std::pair<void (*)(cf::HeadPhantomCohortWriter *), const char *> cases[] = {
    { [](cf::HeadPhantomCohortWriter * w) { w->SetSpacing(-1.0); }, "spacing" },
    { [](cf::HeadPhantomCohortWriter * w) { w->SetSpacing(std::nan("")); }, "spacing" },
    { [](cf::HeadPhantomCohortWriter * w) { w->SetNoiseSigma(-1.0); }, "noiseSigma" },
    { [](cf::HeadPhantomCohortWriter * w) { w->SetBlurSigma(std::nan("")); }, "blurSigma" },
    { [](cf::HeadPhantomCohortWriter * w) { w->SetNumberOfSubjects(0); }, "count" },
    { [](cf::HeadPhantomCohortWriter * w) { w->SetMeshExtension(".xyz"); }, "meshExtension" },
  };
  for (const auto & c : cases)
  {
    auto w = SmallScanner();
    c.first(w);
    try
    {
      w->CheckParameters();
      ADD_FAILURE() << c.second << ": accepted";
    }
    catch (const itk::ExceptionObject & e)
    {
      EXPECT_NE(std::string(e.GetDescription()).find(c.second), std::string::npos) << e.GetDescription();
    }
  }
}

TEST(HeadPhantomCohortWriter, RefusesAFolderThatIsNotASubject)
{
  const fs::path out = fs::path(CRANIOFACE_TEST_OUTPUT_DIR) / "HeadPhantomCohortWriter" / "NotASubject";
  fs::remove_all(out);
  fs::create_directories(out / cf::HeadPhantomCohortWriter::SubjectFolderName(0));
  std::ofstream(out / cf::HeadPhantomCohortWriter::SubjectFolderName(0) / "notes.txt") << "mine";
  auto w = SmallScanner();
  w->SetOutputDirectory(out.string());
  try
  {
    w->Update();
    ADD_FAILURE() << "a foreign folder was taken for a complete subject";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("subject_00000"), std::string::npos) << e.GetDescription();
  }
  EXPECT_EQ(w->GetNumberOfSubjectsWritten(), 0u);
  EXPECT_TRUE(fs::exists(out / "subject_00000" / "notes.txt")); // left alone
}
