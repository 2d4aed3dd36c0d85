// The fitting step on a phantom subject: CT at 1 mm with the default scanner noise → surfaces → the three templates
// fitted, compared with the subject's ground truth (the same anatomical point for every template vertex).
#include "cfCraniofacialTemplateFittingFilter.h"
#include "cfHeadPhantomCohortWriter.h"
#include "cfPhantomTemplates.h"
#include "cfHeadPhantomGroundTruth.h"
#include "cfHeadPhantomImageSource.h"

#include "cfNotAHeadImages.h"

#include "itkCommand.h"
#include "itkRegionOfInterestImageFilter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace
{
namespace fs = std::filesystem;
using ImageType = itk::Image<short, 3>;
using FilterType = cf::CraniofacialTemplateFittingFilter<ImageType>;

const cf::CraniofacialTemplates &
Templates()
{
  return cf::test::PhantomTemplates();
}

/** Mean distance between vertex i of the fit and vertex i of the truth, over the fit's valid vertices. */
double
CorrespondenceError(const cf::TriangleMesh & fit, const cf::TriangleMesh & truth, long * validCount = nullptr)
{
  const auto & valid = fit.GetPointData("Valid");
  double       sum = 0.0;
  long         n = 0;
  for (Eigen::Index i = 0; i < fit.GetNumberOfPoints(); ++i)
  {
    if (valid(i, 0) > 0.5)
    {
      sum += (fit.GetPoints().row(i) - truth.GetPoints().row(i)).norm();
      ++n;
    }
  }
  if (validCount)
  {
    *validCount = n;
  }
  return n ? sum / n : 0.0;
}

cf::LandmarkList
TrueLandmarks(const cf::HeadPhantomGroundTruth & truth)
{
  cf::LandmarkList l;
  for (const auto & m : truth.Landmarks)
  {
    l.push_back(cf::Landmark{ m.Label, m.Position });
  }
  return l;
}

struct StartCounter
{
  explicit StartCounter(itk::Object * o)
  {
    auto c = itk::SimpleMemberCommand<StartCounter>::New();
    c->SetCallbackFunction(this, &StartCounter::Count);
    o->AddObserver(itk::StartEvent(), c);
  }
  void
  Count()
  {
    ++Starts;
  }
  int Starts{ 0 };
};
} // namespace

TEST(CraniofacialTemplateFittingFilter, TemplatesFolderSplitsLandmarksByPart)
{
  const auto & t = Templates();
  EXPECT_EQ(t.GetMesh(cf::CraniofacialPart::Cranium)->GetNumberOfPoints(),
            cf::HeadPhantomCanonicalMeshes::Get().CraniumTemplate->GetNumberOfPoints());
  EXPECT_GE(t.GetLandmarks(cf::CraniofacialPart::Cranium).size(), 10u);
  EXPECT_GE(t.GetLandmarks(cf::CraniofacialPart::Mandible).size(), 5u);
  EXPECT_GE(t.GetLandmarks(cf::CraniofacialPart::Face).size(), 10u);
  // Soft-tissue landmarks guide the face fit only; bony ones never do.
  for (const auto & l : t.GetLandmarks(cf::CraniofacialPart::Face))
  {
    EXPECT_NE(l.Label, "nasion");
    EXPECT_NE(l.Label, "pogonion");
  }
  EXPECT_THROW(cf::CraniofacialTemplates::Read("/nonexistent/templates"), itk::ExceptionObject);
}

// Issue 4's targets for one subject: surface distance mean ≤ 0.3 mm and max ≤ 3 mm; correspondence error
// ≤ 1.5 mm (cranium, mandible). The face's target, ≤ 1.0 mm, is a cohort mean (Documentation/Results.md); single
// subjects range 0.7-1.1 mm, so one subject is held to 1.25 mm here. Then lazy update: a change of the face fit alone
// re-runs it alone.
TEST(CraniofacialTemplateFittingFilter, FitsAPhantomCTWithinTheTargetsAndUpdatesLazily)
{
  auto source = cf::HeadPhantomImageSource::New();
  source->SetSeed(1);
  source->SetSubjectIndex(3);
  source->SetNoiseSigma(20.0);
  const auto truth = cf::HeadPhantomGroundTruth::Compute(source->MakeSubject(), false);

  auto fitter = FilterType::New();
  fitter->SetInput(source->GetOutput());
  fitter->SetTemplates(Templates());
  fitter->SetSubjectLandmarks(TrueLandmarks(truth));
  fitter->GetSurfacesFilter()->SetSkinThreshold(-400.0); // the phantom skin's iso-value
  StartCounter surfaces(fitter->GetSurfacesFilter());
  StartCounter cranium(fitter->GetRegistrationFilter(cf::CraniofacialPart::Cranium));
  StartCounter face(fitter->GetRegistrationFilter(cf::CraniofacialPart::Face));
  fitter->Update();

  const cf::TriangleMesh * truths[3] = { truth.CraniumTemplate, truth.MandibleTemplate, truth.FaceTemplate };
  const double             targets[3] = { 1.5, 1.5, 1.25 };
  for (unsigned int p = 0; p < 3; ++p)
  {
    const auto part = static_cast<cf::CraniofacialPart>(p);
    SCOPED_TRACE(cf::CraniofacialPartName(part));
    const auto & s = fitter->GetSummary(part);
    long         valid = 0;
    const double e = CorrespondenceError(*fitter->GetOutput(part), *truths[p], &valid);
    std::cout << cf::CraniofacialPartName(part) << ": distance mean " << s.TemplateToSubjectMean << " p99 "
              << s.TemplateToSubjectP99 << " max " << s.TemplateToSubjectMax << " mm; correspondence " << e
              << " mm; valid " << valid << "/" << fitter->GetOutput(part)->GetNumberOfPoints() << "; landmarks "
              << s.MatchedLandmarks << "; " << s.Seconds << " s\n";
    EXPECT_EQ(fitter->GetOutput(part)->GetNumberOfPoints(), Templates().Meshes[p]->GetNumberOfPoints());
    EXPECT_LE(s.TemplateToSubjectMean, 0.3);
    EXPECT_LE(s.TemplateToSubjectMax, 3.0);
    EXPECT_LE(e, targets[p]);
    EXPECT_GT(s.MinimumJacobianDeterminant, 0.0);
    EXPECT_GE(valid, 0.95 * fitter->GetOutput(part)->GetNumberOfPoints());
    EXPECT_GE(s.MatchedLandmarks, 5u);
  }
  EXPECT_EQ(surfaces.Starts, 1);

  fitter->Update(); // nothing changed
  EXPECT_EQ(surfaces.Starts, 1);
  EXPECT_EQ(cranium.Starts, 1);
  EXPECT_EQ(face.Starts, 1);

  fitter->GetRegistrationFilter(cf::CraniofacialPart::Face)->SetLandmarkWeight(5.0);
  fitter->Update();
  EXPECT_EQ(surfaces.Starts, 1);
  EXPECT_EQ(cranium.Starts, 1);
  EXPECT_EQ(face.Starts, 2);

  // The face from the template carried by the bones' fits (the default) against the face from the cranium's pose:
  // the switch re-runs the face's fit alone, and on this subject the carried start is closer to the true points (on
  // most subjects, not all: Modules/Pipeline/README.md has the comparison).
  const double carried = CorrespondenceError(*fitter->GetOutput(cf::CraniofacialPart::Face), *truth.FaceTemplate);
  EXPECT_TRUE(fitter->GetFaceStartsFromBones());
  EXPECT_TRUE(fitter->GetFaceStartedFromBones()) << "the phantom's bone fits can carry the face";
  fitter->FaceStartsFromBonesOff();
  fitter->Update();
  EXPECT_FALSE(fitter->GetFaceStartedFromBones());
  EXPECT_EQ(cranium.Starts, 1);
  EXPECT_EQ(face.Starts, 3);
  const double fromPose = CorrespondenceError(*fitter->GetOutput(cf::CraniofacialPart::Face), *truth.FaceTemplate);
  std::cout << "face correspondence: " << carried << " mm from the carried template, " << fromPose
            << " mm from the cranium's pose\n";
  EXPECT_LT(carried, fromPose);
}

TEST(CraniofacialTemplateFittingFilter, MissingTemplatesAreAnError)
{
  auto                                    source = cf::HeadPhantomImageSource::New();
  cf::HeadPhantomImageSource::SpacingType spacing;
  spacing.Fill(4.0);
  source->SetSpacing(spacing);
  auto fitter = FilterType::New();
  fitter->SetInput(source->GetOutput());
  fitter->SetInputName("ct.nrrd");
  try
  {
    fitter->Update();
    FAIL() << "no templates: expected an error";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("ct.nrrd: no cranium template"), std::string::npos)
      << e.GetDescription();
  }
}

// Issue 13's pose invariance: the CT's surfaces moved as a rotated direction and a shifted origin would move them (the
// head turned in the scanner, or a header whose axes are not the anatomy's) give the same fitted cranium and face,
// mapped back, with no landmarks: the pose search finds the cranium and the face fit starts from its pose. (On the CT
// itself the mandible split still assumes the LPS frame: issue 13, part 2.)
TEST(CraniofacialTemplateFittingFilter, SameFitInAnyScannerFrame)
{
  // The same CT with its direction cosines and origin rewritten (the head turned and moved in the scanner's frame):
  // every fitted template, mapped back, lands where it did in the original frame.
  auto source = cf::HeadPhantomImageSource::New(); // the subject of the test above, 1 mm
  source->SetSeed(1);
  source->SetSubjectIndex(3);
  source->SetNoiseSigma(20.0);
  source->Update();
  auto reference = FilterType::New();
  reference->SetInput(source->GetOutput());
  reference->SetTemplates(Templates());
  reference->GetSurfacesFilter()->SetSkinThreshold(-400.0);
  reference->Update();
  struct Frame
  {
    double          ax, ay, az;
    Eigen::Vector3d shift;
  };
  // Turned 30°, 15°, 10°; and feet-first prone (180° about y), tilted by 20°.
  for (const auto & f : { Frame{ 30, 15, 10, { 120, -200, 75 } }, Frame{ 20, 180, 0, { -40, 60, 300 } } })
  {
    SCOPED_TRACE(std::to_string(f.ax) + " " + std::to_string(f.ay) + " " + std::to_string(f.az));
    const double          d = 3.14159265358979323846 / 180.0;
    const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(f.az * d, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(f.ay * d, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(f.ax * d, Eigen::Vector3d::UnitX()))
        .toRotationMatrix();
    auto ct = ImageType::New();
    ct->Graft(source->GetOutput());
    ImageType::DirectionType direction;
    ImageType::PointType     origin;
    for (unsigned r = 0; r < 3; ++r)
    {
      origin[r] = f.shift[r];
      for (unsigned c = 0; c < 3; ++c)
      {
        origin[r] += R(r, c) * source->GetOutput()->GetOrigin()[c];
        direction(r, c) = 0.0;
        for (unsigned k = 0; k < 3; ++k)
          direction(r, c) += R(r, k) * source->GetOutput()->GetDirection()(k, c);
      }
    }
    ct->SetDirection(direction);
    ct->SetOrigin(origin);
    auto turned = FilterType::New();
    turned->SetInput(ct);
    turned->SetTemplates(Templates());
    turned->GetSurfacesFilter()->SetSkinThreshold(-400.0);
    turned->Update();
    for (unsigned int p = 0; p < cf::NumberOfCraniofacialParts; ++p)
    {
      const auto   part = static_cast<cf::CraniofacialPart>(p);
      const auto & a = reference->GetOutput(part)->GetPoints();
      const auto & b = turned->GetOutput(part)->GetPoints();
      ASSERT_EQ(a.rows(), b.rows());
      double sum = 0;
      for (Eigen::Index i = 0; i < a.rows(); ++i)
      {
        sum += (a.row(i).transpose() - R.transpose() * (b.row(i).transpose() - f.shift)).norm();
      }
      const double mean = sum / static_cast<double>(a.rows());
      std::cout << cf::CraniofacialPartName(part) << ": mean " << mean << " mm from the fit in the CT's own frame ("
                << turned->GetRegistrationFilter(part)->GetSummary().Start << ", jaw split by templates "
                << turned->GetMandibleSplitByTemplates() << ")\n";
      EXPECT_LE(mean, 0.1) << cf::CraniofacialPartName(part);
    }
  }
}

namespace
{
/** The one-line message of the exception `fitter->Update()` throws; fails the test when it throws none. */
std::string
UpdateError(FilterType * fitter)
{
  try
  {
    fitter->Update();
  }
  catch (const itk::ExceptionObject & e)
  {
    return e.GetDescription();
  }
  ADD_FAILURE() << "the update did not fail";
  return "";
}
} // namespace

TEST(CraniofacialTemplateFittingFilter, SaysSoWhenTheScanHoldsNoSkullOrNoJaw)
{
  // A chest CT: bone and skin, and no skull.
  const auto chest = cf::test::MakeChestCT();
  auto       fitter = FilterType::New();
  fitter->SetInput(chest);
  fitter->SetInputName("chest.nrrd");
  fitter->SetTemplates(Templates());
  std::string message = UpdateError(fitter);
  std::cout << message << '\n';
  EXPECT_EQ(message.rfind("chest.nrrd: no skull in the scan", 0), 0u) << message;

  // A phantom head scanned from the orbits' roof up (the vault only): the skull is found, the jaw is not there.
  auto source = cf::HeadPhantomImageSource::New();
  source->SetSeed(1);
  source->SetSubjectIndex(2);
  source->SetSpacing(1.5);
  source->Update();
  auto       region = source->GetOutput()->GetLargestPossibleRegion();
  const auto keep = static_cast<itk::SizeValueType>(70.0 / source->GetOutput()->GetSpacing()[2]);
  region.SetIndex(2, region.GetIndex(2) + static_cast<itk::IndexValueType>(region.GetSize(2) - keep));
  region.SetSize(2, keep);
  auto vault = itk::RegionOfInterestImageFilter<ImageType, ImageType>::New();
  vault->SetInput(source->GetOutput());
  vault->SetRegionOfInterest(region);
  vault->Update();
  fitter->SetInput(vault->GetOutput());
  fitter->SetInputName("vault.nrrd");
  fitter->GetSurfacesFilter()->SetSkinThreshold(-400.0);
  message = UpdateError(fitter);
  std::cout << message << '\n';
  EXPECT_EQ(message.rfind("vault.nrrd: the jaw is not in the scan", 0), 0u) << message;

  // The checks can be turned off: then the fit fails further on, or fits what it finds.
  EXPECT_EQ(fitter->GetMinimumPoseSearchScore(), 0.25);
  fitter->SetMinimumMandibleInFieldOfView(0.0);
  try
  {
    fitter->Update();
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_EQ(std::string(e.GetDescription()).find("the jaw is not in the scan"), std::string::npos);
  }
}

// template.json damaged or hand-edited wrongly: one line naming the file, no raw bytes of it, nothing on stderr.
TEST(CraniofacialTemplates, DamagedTemplateJSONIsOneLineNamingTheFile)
{
  const fs::path folder = fs::path(CRANIOFACE_TEST_OUTPUT_DIR) / "PipelineTemplatesJSON";
  fs::remove_all(folder);
  Templates().Write(folder.string(), ".vtk", "test");
  const std::string json = (folder / "template.json").string();
  std::string       valid;
  {
    std::ifstream in(json);
    valid.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const struct
  {
    const char * name;
    std::string  content;
    const char * expected;
  } cases[] = {
    { "truncated", valid.substr(0, valid.size() / 2), "not valid JSON (syntax error at byte" },
    { "binary", std::string("{\"meshes\": \x01\n\x02\xff}", 17), "not valid JSON" },
    { "array", "[1, 2]", "not a JSON object" },
    { "meshes", R"({"meshes": 5})", "no \"meshes\" object" },
    { "mesh-type", R"({"meshes": {"cranium": 3}})", "no \"cranium\" mesh" },
    { "landmarks-type", valid.substr(0, valid.rfind('}')) + R"(, "landmarks": 7})", "\"landmarks\" is not an array" },
    { "landmark-name",
      valid.substr(0, valid.rfind('}')) + R"(, "landmarks": [{"name": 5, "mesh": "cranium"}]})",
      "unexpected content (type must be string" },
    { "region-label",
      valid.substr(0, valid.rfind('}')) + R"(, "regions": [{"label": 99999999999}]})",
      "region label 99999999999" },
  };
  for (const auto & c : cases)
  {
    SCOPED_TRACE(c.name);
    std::ofstream(json, std::ios::binary) << c.content;
    std::string message;
    ::testing::internal::CaptureStderr();
    try
    {
      cf::CraniofacialTemplates::Read(folder.string());
    }
    catch (const itk::ExceptionObject & e)
    {
      message = e.GetDescription();
    }
    EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
    EXPECT_EQ(message.rfind(json, 0), 0u) << message;
    EXPECT_NE(message.find(c.expected), std::string::npos) << message;
    EXPECT_TRUE(std::all_of(message.begin(), message.end(), [](char ch) { return ch >= 0x20 && ch < 0x7f; }))
      << message;
  }
}
