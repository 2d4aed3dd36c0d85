// Issue 13, part 2: a phantom CT with the teeth in occlusion (no bone-free gap between the jaws), where the image-based
// separation fails, split by the templates fitted together; compared with the subject's true cranium and mandible.
#include "cfTemplateBoneSplitFilter.h"
#include "cfCraniofacialTemplateFittingFilter.h"
#include "cfHeadPhantomGroundTruth.h"
#include "cfHeadPhantomImageSource.h"
#include "cfPhantomTemplates.h"
#include "cfHeadPhantomCohortWriter.h"
#include "cfMeshMeasures.h"
#include "cfTriangleMeshPointLocator.h"

#include <gtest/gtest.h>

namespace
{
using ImageType = itk::Image<short, 3>;

/** A phantom subject with a closed bite: the jaw turned 2° past occlusion, so that teeth and condyles touch. */
cf::HeadPhantomImageSource::Pointer
ClosedJawSubject(unsigned index)
{
  auto source = cf::HeadPhantomImageSource::New();
  source->SetSeed(1);
  source->SetSubjectIndex(index);
  source->SetMouthOpeningDegrees(-2.0);
  source->SetNoiseSigma(20.0);
  return source;
}

/** Mean distance from the vertices of `from` to `to`; the fraction of them nearer `other` than `to` and more than 1 mm
 * from `to` (given to the wrong jaw: where the teeth press together the surface is as near one jaw as the other), and
 * the farthest of those from `to` (a whole tooth on the wrong side would be several mm). */
void
Compare(const cf::TriangleMesh & from, const cf::TriangleMesh & to, const cf::TriangleMesh & other, double & mean,
        double & wrongSide, double & wrongMax)
{
  auto a = cf::TriangleMeshPointLocator::New(), b = cf::TriangleMeshPointLocator::New();
  a->Build(to);
  b->Build(other);
  std::vector<cf::TriangleMeshPointLocator::Result> ra, rb;
  a->FindClosestPoints(from.GetPoints(), ra);
  b->FindClosestPoints(from.GetPoints(), rb);
  double sum = 0;
  long   wrong = 0;
  wrongMax = 0;
  for (size_t i = 0; i < ra.size(); ++i)
  {
    sum += std::sqrt(ra[i].SquaredDistance);
    if (rb[i].SquaredDistance < ra[i].SquaredDistance && ra[i].SquaredDistance > 1.0)
    {
      ++wrong;
      wrongMax = std::max(wrongMax, std::sqrt(ra[i].SquaredDistance));
    }
  }
  mean = sum / static_cast<double>(ra.size());
  wrongSide = static_cast<double>(wrong) / static_cast<double>(ra.size());
}
} // namespace

TEST(TemplateBoneSplitFilter, SplitsClosedJawsAsTheTruthDoes)
{
  const auto & templates = cf::test::PhantomTemplates();
  for (const unsigned index : { 3u, 7u })
  {
    SCOPED_TRACE(index);
    auto       source = ClosedJawSubject(index);
    const auto truth = cf::HeadPhantomGroundTruth::Compute(source->MakeSubject(), true);
    ASSERT_DOUBLE_EQ(source->MakeSubject().GetMouthOpeningDegrees(), -2.0);
    auto surfaces = cf::CraniofacialSurfacesFilter<ImageType>::New();
    surfaces->SetInput(source->GetOutput());
    surfaces->SetSkinThreshold(-400.0);
    surfaces->Update();
    // The premise: with the teeth in occlusion the image-based separation finds no gap.
    EXPECT_EQ(surfaces->GetMandibleOutput()->GetNumberOfPoints(), 0);
    std::cout << "image separation: mandible " << surfaces->GetMandibleOutput()->GetNumberOfPoints() << " method "
              << static_cast<int>(surfaces->GetSeparationMethod()) << "\n";

    auto split = cf::TemplateBoneSplitFilter::New();
    split->SetInput(surfaces->GetCraniumOutput());
    split->SetTemplates(templates.GetMesh(cf::CraniofacialPart::Cranium),
                        templates.GetMesh(cf::CraniofacialPart::Mandible));
    split->Update();
    double mandibleMean, mandibleWrong, mandibleWrongMax, craniumMean, craniumWrong, craniumWrongMax;
    Compare(
      *split->GetMandibleOutput(), *truth.Mandible, *truth.Cranium, mandibleMean, mandibleWrong, mandibleWrongMax);
    Compare(*split->GetCraniumOutput(), *truth.Cranium, *truth.Mandible, craniumMean, craniumWrong, craniumWrongMax);
    std::cout << "subject " << index << ": mandible " << split->GetMandibleOutput()->GetNumberOfPoints()
              << " vertices, mean " << mandibleMean << " mm from the true mandible, " << 100 * mandibleWrong
              << " % on the cranium's side (at most " << mandibleWrongMax << " mm from the mandible); cranium mean "
              << craniumMean << " mm, " << 100 * craniumWrong << " % on the mandible's side (at most "
              << craniumWrongMax << " mm); joint fit " << split->GetRegistrationFilter()->GetSummary().Seconds
              << " s\n";
    EXPECT_LE(mandibleMean, 0.3);
    EXPECT_LE(mandibleWrong, 0.005);
    EXPECT_LE(craniumWrong, 0.005);
    EXPECT_LE(mandibleWrongMax, 3.0) << "a tooth on the wrong side";
    EXPECT_LE(craniumWrongMax, 3.0) << "a tooth on the wrong side";
  }
}

TEST(TemplateBoneSplitFilter, LeavesTheVertebraeOutOfTheMandible)
{
  // Subject 19 of `HeadPhantom --clinical --seed 7` (closed bite, no fillings, C1-C3 touching the skull base,
  // head-rest, turned and moved in the scanner): the vertebrae near the rami went to the fitted mandible template
  // rather than the cranium's, and a piece of mandible touching nothing stayed mandible, so the jaw took them in
  // (Documentation/CraniofacialSurfaces.md, "Measured against the truth"). A piece apart from the jaw that does not
  // follow the fitted template is neither part.
  auto writer = cf::HeadPhantomCohortWriter::New();
  writer->SetSeed(7);
  writer->SetClinicalScanningConditions();
  const std::uint64_t index = 19;
  const auto          conditions = writer->GetScanningConditions(index);
  ASSERT_TRUE(conditions.ClosedBite && conditions.Vertebrae && !conditions.Fillings);
  const auto truth = writer->ComputeGroundTruth(index, true);
  auto       surfaces = cf::CraniofacialSurfacesFilter<cf::HeadPhantomCohortWriter::ImageType>::New();
  surfaces->SetInput(writer->RenderVolume(index));
  surfaces->SetSkinThreshold(-400.0);
  surfaces->Update();
  cf::TriangleMesh::ConstPointer bone = surfaces->GetCraniumOutput();
  for (const cf::TriangleMesh * more : { surfaces->GetMandibleOutput(), surfaces->GetOtherBoneOutput() })
    if (more->GetNumberOfTriangles() > 0)
      bone = cf::AppendMeshes(*bone, *more);

  const auto & templates = cf::test::PhantomTemplates();
  auto         split = cf::TemplateBoneSplitFilter::New();
  split->SetInput(bone);
  split->SetTemplates(templates.GetMesh(cf::CraniofacialPart::Cranium),
                      templates.GetMesh(cf::CraniofacialPart::Mandible));
  split->Update();
  double mean, wrong, wrongMax;
  Compare(*split->GetMandibleOutput(), *truth.Mandible, *truth.Cranium, mean, wrong, wrongMax);
  std::cout << "mandible " << split->GetMandibleOutput()->GetNumberOfPoints() << " vertices, mean " << mean
            << " mm from the true mandible, " << 100 * wrong << " % on the cranium's side; "
            << split->GetNumberOfDroppedTriangles() << " triangles dropped\n";
  EXPECT_LE(mean, 0.3);
  EXPECT_LE(wrong, 0.005);
}

// The fitting pipeline on a closed bite: the templates split the skull, and the cranium and mandible fits meet the
// registration issue's correspondence targets against the truth (the bounds asserted below).
TEST(TemplateBoneSplitFilter, FittingPipelineFitsAClosedBite)
{
  auto       source = ClosedJawSubject(3);
  const auto truth = cf::HeadPhantomGroundTruth::Compute(source->MakeSubject(), false);
  auto       fitter = cf::CraniofacialTemplateFittingFilter<ImageType>::New();
  fitter->SetInput(source->GetOutput());
  fitter->SetTemplates(cf::test::PhantomTemplates());
  fitter->GetSurfacesFilter()->SetSkinThreshold(-400.0);
  fitter->Update();
  EXPECT_TRUE(fitter->GetMandibleSplitByTemplates());
  const cf::TriangleMesh * truths[2] = { truth.CraniumTemplate, truth.MandibleTemplate };
  for (unsigned int p = 0; p < 2; ++p)
  {
    const auto   part = static_cast<cf::CraniofacialPart>(p);
    const auto & fit = *fitter->GetOutput(part);
    const auto & valid = fit.GetPointData("Valid");
    double       sum = 0;
    long         n = 0;
    for (Eigen::Index i = 0; i < fit.GetNumberOfPoints(); ++i)
    {
      if (valid(i, 0) > 0.5)
      {
        sum += (fit.GetPoints().row(i) - truths[p]->GetPoints().row(i)).norm();
        ++n;
      }
    }
    const auto & s = fitter->GetSummary(part);
    std::cout << cf::CraniofacialPartName(part) << ": correspondence " << sum / n << " mm over " << n << " of "
              << fit.GetNumberOfPoints() << " valid vertices; surface mean " << s.TemplateToSubjectMean << " max "
              << s.TemplateToSubjectMax << " mm (" << s.Start << ")\n";
    EXPECT_LE(sum / n, 1.5) << cf::CraniofacialPartName(part);
    EXPECT_LE(s.TemplateToSubjectMean, 0.3) << cf::CraniofacialPartName(part);
    EXPECT_GE(n, 0.9 * fit.GetNumberOfPoints()) << cf::CraniofacialPartName(part);
  }
}
