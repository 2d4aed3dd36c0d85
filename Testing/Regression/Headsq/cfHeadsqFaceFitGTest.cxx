// Real data: the generic face template (phantom templates) fitted onto the skin of VTK's headsq CT (64×64×93,
// 3.2×3.2×1.5 mm, uncalibrated uint16) with the landmarks a user would place on it
// (Testing/Data/headsq/headsq-face.mrk.json, README.md beside it). Figures and limits: Documentation/HeadsqFaceFit.md.
// cfTriangleMesh.h (through the registration header) first: the system Eigen before any ITK header.
#include "cfCraniofacialTemplates.h"
#include "cfMeshToMeshRegistrationFilter.h"
#include "cfTriangleMeshPointLocator.h"

#include "cfCraniofacialSurfacesFilter.h"
#include "cfPhantomTemplates.h"
#include "cfImageIO.h"
#include "cfLandmarkIO.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <unistd.h>
#include <vector>

namespace
{
namespace fs = std::filesystem;
using ImageType = itk::Image<unsigned short, 3>;

std::string
HeadsqPath()
{
  const std::string dir = CRANIOFACE_DATA_DIR;
  const std::string path = dir + "/headsq/headsq.nhdr";
  return (!dir.empty() && std::ifstream(path).good()) ? path : std::string();
}

/** headsq's skin (automatic thresholds), the generic templates and the subject landmarks, computed once. */
struct HeadsqFace
{
  cf::TriangleMesh::Pointer Skin;
  cf::CraniofacialTemplates Templates;
  cf::LandmarkList          Landmarks;

  static const HeadsqFace &
  Get()
  {
    static const HeadsqFace data = [] {
      HeadsqFace d;
      auto       surfaces = cf::CraniofacialSurfacesFilter<ImageType>::New();
      surfaces->SetInput(cf::ReadImage<ImageType>(HeadsqPath()));
      surfaces->Update();
      d.Skin = surfaces->GetSkinOutput();
      d.Templates = cf::test::PhantomTemplates();
      for (const auto & l : cf::ReadLandmarks(CRANIOFACE_HEADSQ_LANDMARKS))
      {
        d.Landmarks.push_back({ l.Label, l.Position });
      }
      return d;
    }();
    return data;
  }
};

/** The face template's landmarks that the subject has too (the subject misses glabella, nasion and stomion). */
cf::LandmarkList
PairedTemplateLandmarks(const HeadsqFace & d)
{
  return cf::PairLandmarksByLabel(d.Templates.GetLandmarks(cf::CraniofacialPart::Face), d.Landmarks).First;
}

cf::MeshToMeshRegistrationFilter::Pointer
FitFace(const HeadsqFace & d, unsigned int levels)
{
  auto filter = cf::MeshToMeshRegistrationFilter::New();
  filter->SetMovingMesh(d.Templates.GetMesh(cf::CraniofacialPart::Face));
  filter->SetFixedMesh(d.Skin);
  filter->SetMovingLandmarks(PairedTemplateLandmarks(d));
  filter->SetFixedLandmarks(d.Landmarks);
  filter->SetNumberOfLevels(levels);
  filter->Update();
  return filter;
}

struct DistanceFigures
{
  double       Mean{ 0 }, P95{ 0 }, Max{ 0 };
  std::int64_t Valid{ 0 };
};

/** Template→skin distance over the valid vertices, recomputed from the fitted vertices (not the filter's summary). */
DistanceFigures
MeasureDistances(const cf::TriangleMesh & fitted, const cf::TriangleMesh & skin)
{
  auto locator = cf::TriangleMeshPointLocator::New();
  locator->Build(skin);
  std::vector<cf::TriangleMeshPointLocator::Result> closest;
  locator->FindClosestPoints(fitted.GetPoints(), closest);
  const auto &        valid = fitted.GetPointData("Valid");
  std::vector<double> distances;
  for (Eigen::Index i = 0; i < fitted.GetNumberOfPoints(); ++i)
  {
    if (valid(i, 0) > 0.5)
    {
      distances.push_back(std::sqrt(closest[static_cast<size_t>(i)].SquaredDistance));
    }
  }
  DistanceFigures f;
  f.Valid = static_cast<std::int64_t>(distances.size());
  if (distances.empty())
  {
    return f;
  }
  std::sort(distances.begin(), distances.end());
  for (double x : distances)
  {
    f.Mean += x / static_cast<double>(distances.size());
  }
  f.P95 = distances[static_cast<size_t>(0.95 * static_cast<double>(distances.size() - 1))];
  f.Max = distances.back();
  return f;
}
} // namespace

// The landmarks file is the user's input: every point must lie on the skin the pipeline extracts, and every label
// must be one of the face template's.
TEST(HeadsqFaceFit, LandmarksLieOnTheSkinAndPairWithTheTemplate)
{
  if (HeadsqPath().empty())
  {
    GTEST_SKIP() << "headsq not available (CRANIOFACE_DATA_DIR='" << CRANIOFACE_DATA_DIR << "')";
  }
  const auto & d = HeadsqFace::Get();
  ASSERT_GE(d.Landmarks.size(), 10u);
  EXPECT_EQ(PairedTemplateLandmarks(d).size(), d.Landmarks.size()) << "a label the face template does not have";
  auto locator = cf::TriangleMeshPointLocator::New();
  locator->Build(*d.Skin);
  for (const auto & l : d.Landmarks)
  {
    cf::TriangleMeshPointLocator::Result r;
    locator->FindClosestPoint(l.Position.data(), r);
    EXPECT_LT(std::sqrt(r.SquaredDistance), 0.5) << l.Label << " is not on the skin";
  }
}

// The fit a user gets from these landmarks: close to the skin where the scan has skin, the forehead (above the
// scan) flagged rather than dragged onto the cut, no fold, and clearly better than the similarity start.
TEST(HeadsqFaceFit, FitsTheLowerFaceAndFlagsTheForehead)
{
  if (HeadsqPath().empty())
  {
    GTEST_SKIP() << "headsq not available (CRANIOFACE_DATA_DIR='" << CRANIOFACE_DATA_DIR << "')";
  }
  const auto & d = HeadsqFace::Get();
  const auto   start = std::chrono::steady_clock::now();
  const auto   fit = FitFace(d, 6);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto   similarity = FitFace(d, 0); // the start alone: what a fit that never deforms would give

  const auto & s = fit->GetSummary();
  const auto * fitted = fit->GetOutput();
  const auto   n = fitted->GetNumberOfPoints();
  const auto   measured = MeasureDistances(*fitted, *d.Skin);
  const auto   startFigures = MeasureDistances(*similarity->GetOutput(), *d.Skin);
  const double validFraction = static_cast<double>(s.ValidVertices) / static_cast<double>(n);
  std::cout << "headsq face fit (" << n << " template vertices onto " << d.Skin->GetNumberOfPoints()
            << " skin vertices, " << s.MatchedLandmarks << " landmarks, " << seconds << " s):\n"
            << "  template->skin over valid vertices: mean " << measured.Mean << " mm, p95 " << measured.P95
            << " mm, max " << measured.Max << " mm (filter summary: " << s.TemplateToSubjectMean << " / "
            << s.TemplateToSubjectP95 << " / " << s.TemplateToSubjectMax << ")\n"
            << "  valid vertices " << s.ValidVertices << " (" << 100.0 * validFraction << " %), landmark RMS "
            << s.LandmarkRMS << " mm, min det(grad T) " << s.MinimumJacobianDeterminant << ", flipped triangles "
            << s.FlippedTriangles << ", iterations " << s.Iterations << "\n"
            << "  similarity start: mean " << startFigures.Mean << " mm, p95 " << startFigures.P95 << " mm, valid "
            << startFigures.Valid << ", landmark RMS " << similarity->GetSummary().LandmarkRMS << " mm\n";

  // Where the fit and the placed landmarks disagree (the landmark term decays at the finer levels).
  std::map<std::string, std::array<double, 3>> placed;
  for (const auto & l : d.Landmarks)
  {
    placed[l.Label] = l.Position;
  }
  for (const auto & l : PairedTemplateLandmarks(d))
  {
    cf::MeshToMeshRegistrationFilter::TransformType::InputPointType x;
    std::copy(l.Position.begin(), l.Position.end(), x.Begin());
    const auto   y = fit->GetTransform()->TransformPoint(x);
    const auto & q = placed[l.Label];
    std::cout << "  " << l.Label << ": fitted template landmark " << std::hypot(y[0] - q[0], y[1] - q[1], y[2] - q[2])
              << " mm from the placed one\n";
  }

  // Valid fraction per face region (template.json's names): the scan starts at the eyes.
  std::map<int, std::pair<double, double>> regions; // label → (valid, total)
  const auto *                             templ = d.Templates.GetMesh(cf::CraniofacialPart::Face);
  ASSERT_TRUE(templ->HasPointData("region"));
  const auto & region = templ->GetPointData("region");
  const auto & valid = fitted->GetPointData("Valid");
  for (Eigen::Index i = 0; i < n; ++i)
  {
    auto & r = regions[static_cast<int>(std::lround(region(i, 0)))];
    r.first += valid(i, 0) > 0.5 ? 1.0 : 0.0;
    r.second += 1.0;
  }
  const char * names[] = { "other", "forehead", "eyes", "nose", "cheeks", "lips", "chin", "jaw", "boundary" };
  std::map<std::string, double> regionValid;
  for (const auto & [label, r] : regions)
  {
    const std::string name = label >= 0 && label <= 8 ? names[label] : std::to_string(label);
    regionValid[name] = r.first / r.second;
    std::cout << "  " << name << ": " << 100.0 * r.first / r.second << " % valid of " << r.second << "\n";
  }

  // Thresholds: measured values (Documentation/HeadsqFaceFit.md) with a margin; the similarity start fails them.
  EXPECT_EQ(s.MatchedLandmarks, d.Landmarks.size());
  EXPECT_EQ(measured.Valid, s.ValidVertices);
  EXPECT_NEAR(measured.Mean, s.TemplateToSubjectMean, 0.05) << "the fitted vertices and the summary disagree";
  EXPECT_LT(measured.Mean, 2.2);
  EXPECT_LT(measured.P95, 4.5);
  EXPECT_LT(measured.Max, 6.0);
  EXPECT_LT(s.LandmarkRMS, 3.5);
  EXPECT_GT(validFraction, 0.65);
  EXPECT_LT(validFraction, 0.95) << "the forehead above the scan must be flagged, not dragged onto the cut";
  EXPECT_GT(s.MinimumJacobianDeterminant, 0.0);
  EXPECT_EQ(s.FlippedTriangles, 0);
  EXPECT_LT(measured.Mean, 0.6 * startFigures.Mean) << "the deformation must improve on the similarity start";
  EXPECT_LT(s.LandmarkRMS, 0.6 * similarity->GetSummary().LandmarkRMS);
  for (const char * covered : { "nose", "lips", "cheeks" })
  {
    EXPECT_GT(regionValid[covered], 0.85) << covered << " lies inside the scan";
  }
  EXPECT_LT(regionValid["forehead"], 0.75) << "the scan's first slice is at the eyebrows: the forehead is flagged";
}
