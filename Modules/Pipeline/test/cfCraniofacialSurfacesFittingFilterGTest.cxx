// Given surfaces → fitted templates: a fitted mesh passes through, a raw surface gets its template fitted onto it
// (compared with the phantom subject's ground truth), and the errors a user meets say what to do.
#include "cfCraniofacialSurfacesFittingFilter.h"
#include "cfHeadPhantomCohortWriter.h"
#include "cfHeadPhantomGroundTruth.h"
#include "cfPhantomTemplates.h"

#include <gtest/gtest.h>

namespace
{
using cf::CraniofacialPart;

const cf::HeadPhantomGroundTruth &
Truth()
{
  static const cf::HeadPhantomGroundTruth truth = [] {
    auto writer = cf::HeadPhantomCohortWriter::New();
    writer->SetSeed(3);
    return writer->ComputeGroundTruth(2, true);
  }();
  return truth;
}

double
MeanCorrespondenceError(const cf::TriangleMesh & fit, const cf::TriangleMesh & truth)
{
  double sum = 0.0;
  for (Eigen::Index i = 0; i < fit.GetNumberOfPoints(); ++i)
  {
    sum += (fit.GetPoints().row(i) - truth.GetPoints().row(i)).norm();
  }
  return sum / static_cast<double>(fit.GetNumberOfPoints());
}
} // namespace

TEST(CraniofacialSurfacesFittingFilter, PassesFittedMeshesThroughAndFitsRawSurfaces)
{
  const auto & truth = Truth();
  auto         filter = cf::CraniofacialSurfacesFittingFilter::New();
  filter->SetTemplates(cf::test::PhantomTemplates());
  filter->SetSurface(CraniofacialPart::Cranium, truth.Cranium, "cranium surface");
  filter->SetSurface(CraniofacialPart::Mandible, truth.MandibleTemplate, "fitted mandible");
  filter->Update();

  EXPECT_TRUE(filter->GetFitted(CraniofacialPart::Cranium));
  EXPECT_FALSE(filter->GetFitted(CraniofacialPart::Mandible));
  EXPECT_FALSE(filter->GetFitted(CraniofacialPart::Face));
  const cf::TriangleMesh * cranium = filter->GetOutput(CraniofacialPart::Cranium);
  ASSERT_EQ(cranium->GetNumberOfPoints(), truth.CraniumTemplate->GetNumberOfPoints());
  // The fit from the pose search onto the full-resolution truth finds each anatomical point to about a millimetre.
  EXPECT_LT(MeanCorrespondenceError(*cranium, *truth.CraniumTemplate), 1.5);
  const cf::TriangleMesh * mandible = filter->GetOutput(CraniofacialPart::Mandible);
  EXPECT_TRUE(mandible->GetPoints().isApprox(truth.MandibleTemplate->GetPoints()));
  EXPECT_EQ(filter->GetOutput(CraniofacialPart::Face)->GetNumberOfPoints(), 0);

  // Nothing changed: nothing is fitted again.
  const auto fitTime = filter->GetRegistrationFilter(CraniofacialPart::Cranium)->GetOutput()->GetMTime();
  filter->Update();
  EXPECT_EQ(filter->GetRegistrationFilter(CraniofacialPart::Cranium)->GetOutput()->GetMTime(), fitTime);
}

// The face onto a raw skin surface, given the fitted cranium and mandible: from the face template they carry (the
// default) its vertices land about as close to their anatomical points as from the face's own pose search (the
// cranium was not fitted here), within the target; switching re-runs it. The carried start is closer on most phantom
// CTs and a little farther on a few (Modules/Pipeline/README.md has the comparison); this subject is a close one.
TEST(CraniofacialSurfacesFittingFilter, FaceStartsFromTheTemplateTheFittedBonesCarry)
{
  const auto & truth = Truth();
  auto         filter = cf::CraniofacialSurfacesFittingFilter::New();
  filter->SetTemplates(cf::test::PhantomTemplates());
  filter->SetSurface(CraniofacialPart::Cranium, truth.CraniumTemplate, "fitted cranium");
  filter->SetSurface(CraniofacialPart::Mandible, truth.MandibleTemplate, "fitted mandible");
  filter->SetSurface(CraniofacialPart::Face, truth.Skin, "skin surface");
  EXPECT_TRUE(filter->GetFaceStartsFromBones());
  filter->Update();
  EXPECT_TRUE(filter->GetFitted(CraniofacialPart::Face));
  EXPECT_TRUE(filter->GetFaceStartedFromBones());
  const double carried = MeanCorrespondenceError(*filter->GetOutput(CraniofacialPart::Face), *truth.FaceTemplate);
  const auto   fitTime = filter->GetRegistrationFilter(CraniofacialPart::Face)->GetOutput()->GetMTime();
  filter->Update(); // the same carried template: not fitted again
  EXPECT_EQ(filter->GetRegistrationFilter(CraniofacialPart::Face)->GetOutput()->GetMTime(), fitTime);

  filter->FaceStartsFromBonesOff();
  filter->Update();
  EXPECT_FALSE(filter->GetFaceStartedFromBones());
  const double fromPose = MeanCorrespondenceError(*filter->GetOutput(CraniofacialPart::Face), *truth.FaceTemplate);
  std::cout << "face correspondence: " << carried << " mm from the carried template, " << fromPose
            << " mm from the initial pose search\n";
  EXPECT_LT(carried, fromPose + 0.05);
  EXPECT_LT(carried, 1.25);
}

TEST(CraniofacialSurfacesFittingFilter, SaysWhatIsMissingOrWrong)
{
  const auto & truth = Truth();
  // A raw surface without templates: the file and what it needs.
  auto filter = cf::CraniofacialSurfacesFittingFilter::New();
  filter->SetFittedNumberOfPoints(CraniofacialPart::Cranium, truth.CraniumTemplate->GetNumberOfPoints());
  filter->SetSurface(CraniofacialPart::Cranium, truth.Cranium, "raw.vtk");
  try
  {
    filter->Update();
    FAIL() << "a raw surface without templates was accepted";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("raw.vtk"), std::string::npos) << e.GetDescription();
    EXPECT_NE(std::string(e.GetDescription()).find("needs the templates"), std::string::npos) << e.GetDescription();
  }
  // Fitted meshes need no templates.
  filter->SetSurface(CraniofacialPart::Cranium, truth.CraniumTemplate, "fitted.vtk");
  EXPECT_NO_THROW(filter->Update());
  EXPECT_FALSE(filter->GetFitted(CraniofacialPart::Cranium));

  // Templates that are not the ones the fitted count stands for.
  filter->SetFittedNumberOfPoints(CraniofacialPart::Cranium, truth.CraniumTemplate->GetNumberOfPoints() + 1);
  filter->SetTemplates(cf::test::PhantomTemplates());
  EXPECT_THROW(filter->Update(), itk::ExceptionObject);
}
