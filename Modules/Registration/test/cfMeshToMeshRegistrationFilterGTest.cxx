#include "cfMeshToMeshRegistrationFilter.h"
#include "cfMeshMeasures.h"
#include "cfSyntheticMeshes.h"
#include "cfTriangleMeshPointLocator.h"
#include "cfVTKMeshBridge.h"

#include "itkCommand.h"

#include <vtkConeSource.h>
#include <vtkPolyData.h>
#include <vtkTriangleFilter.h>
#include <vtkLinearSubdivisionFilter.h>

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

namespace
{
using Filter = cf::MeshToMeshRegistrationFilter;

using cf::test::BumpyEllipsoid;
using cf::test::Sphere;

double
MeanDistance(const cf::TriangleMesh & from, const cf::TriangleMesh & to)
{
  auto locator = cf::TriangleMeshPointLocator::New();
  locator->Build(to);
  std::vector<cf::TriangleMeshPointLocator::Result> res;
  locator->FindClosestPoints(from.GetPoints(), res);
  double sum = 0;
  for (const auto & r : res)
    sum += std::sqrt(r.SquaredDistance);
  return sum / static_cast<double>(res.size());
}
} // namespace

TEST(MeshToMeshRegistrationFilter, FitsASphereTemplateOntoABumpyEllipsoid)
{
  auto templ = Sphere(40.0, 60); // 3482 vertices
  auto subject = BumpyEllipsoid(160);
  auto filter = Filter::New();
  filter->SetMovingMesh(templ);
  filter->SetFixedMesh(subject);
  filter->Update();
  const auto & s = filter->GetSummary();
  std::cout << "t->s mean " << s.TemplateToSubjectMean << " p95 " << s.TemplateToSubjectP95 << " max "
            << s.TemplateToSubjectMax << "; s->t mean " << s.SubjectToTemplateMean << " max " << s.SubjectToTemplateMax
            << "; iterations " << s.Iterations << " evaluations " << s.Evaluations << " parameters "
            << s.NumberOfParameters << " min det " << s.MinimumJacobianDeterminant << " in " << s.Seconds << " s\n";
  const auto * out = filter->GetOutput();
  ASSERT_EQ(out->GetNumberOfPoints(), templ->GetNumberOfPoints());
  EXPECT_TRUE(out->GetTriangles() == templ->GetTriangles());
  ASSERT_TRUE(out->HasPointData("Distance"));
  ASSERT_TRUE(out->HasPointData("Valid"));
  EXPECT_LT(s.TemplateToSubjectMean, 0.3);
  EXPECT_LT(s.TemplateToSubjectMax, 1.5);
  EXPECT_LT(s.SubjectToTemplateMean, 0.3);
  EXPECT_EQ(s.ValidVertices, templ->GetNumberOfPoints());
  EXPECT_GT(s.MinimumJacobianDeterminant, 0.0);
  EXPECT_EQ(s.FlippedTriangles, 0);
  EXPECT_GT(cf::ComputeEnclosedVolume(*out), 0.0); // still oriented outward: nothing turned inside out
}

namespace
{
/** A capped cone along x, triangulated and subdivided so that it is dense enough to deform. */
cf::TriangleMesh::Pointer
Cone()
{
  auto cone = vtkSmartPointer<vtkConeSource>::New();
  cone->SetHeight(60.0);
  cone->SetRadius(12.0); // a slim cone: the one-sided fit leaves most of the sphere uncovered
  cone->SetResolution(48);
  cone->SetCenter(0, 0, 0);
  cone->CappingOn();
  auto triangles = vtkSmartPointer<vtkTriangleFilter>::New();
  triangles->SetInputConnection(cone->GetOutputPort());
  auto subdivide = vtkSmartPointer<vtkLinearSubdivisionFilter>::New();
  subdivide->SetInputConnection(triangles->GetOutputPort());
  subdivide->SetNumberOfSubdivisions(3);
  subdivide->Update();
  return cf::PolyDataToTriangleMesh(subdivide->GetOutput());
}

/** Fraction of the subject's points farther than `tolerance` from the fitted template: the uncovered part. */
double
UncoveredFraction(const cf::TriangleMesh & subject, const cf::TriangleMesh & fitted, double tolerance)
{
  auto locator = cf::TriangleMeshPointLocator::New();
  locator->Build(fitted);
  std::vector<cf::TriangleMeshPointLocator::Result> res;
  locator->FindClosestPoints(subject.GetPoints(), res);
  const auto far = std::count_if(
    res.begin(), res.end(), [tolerance](const auto & r) { return r.SquaredDistance > tolerance * tolerance; });
  return static_cast<double>(far) / static_cast<double>(res.size());
}
} // namespace

// The paper's Figure 4: a cone matched to a sphere. With the one-sided cost every cone vertex reaches the sphere,
// yet part of the sphere stays uncovered (the cone flattens onto one side); the symmetric cost covers it.
TEST(MeshToMeshRegistrationFilter, ConeOnSphereOneSidedCollapsesSymmetricDoesNot)
{
  auto   cone = Cone();
  auto   sphere = Sphere(30.0, 80);
  double uncovered[2], backwardP95[2], backwardMean[2], forwardMean[2];
  for (int symmetric = 0; symmetric < 2; ++symmetric)
  {
    auto filter = Filter::New();
    filter->SetMovingMesh(cone);
    filter->SetFixedMesh(sphere);
    filter->SetSymmetric(symmetric == 1);
    filter->SetNumberOfLevels(4);
    // The cone is centred in the sphere, as in the paper's figure; a sphere has no pose of its own to search for.
    filter->SetStart(cf::RegistrationStart::Identity);
    filter->Update();
    const auto & s = filter->GetSummary();
    uncovered[symmetric] = UncoveredFraction(*sphere, *filter->GetOutput(), 3.0);
    backwardP95[symmetric] = s.SubjectToTemplateP95;
    backwardMean[symmetric] = s.SubjectToTemplateMean;
    forwardMean[symmetric] = s.TemplateToSubjectMean;
    std::cout << (symmetric ? "symmetric" : "one-sided") << ": cone->sphere mean " << s.TemplateToSubjectMean
              << " mm, sphere->cone mean " << s.SubjectToTemplateMean << " p95 " << s.SubjectToTemplateP95 << " max "
              << s.SubjectToTemplateMax << " mm, sphere uncovered (> 3 mm) " << 100 * uncovered[symmetric]
              << " %, flipped " << s.FlippedTriangles << ", " << s.Seconds << " s\n";
    EXPECT_EQ(s.FlippedTriangles, 0);
    EXPECT_GT(s.MinimumJacobianDeterminant, 0.0);
  }
  // Both bring the cone onto the sphere...
  EXPECT_LT(forwardMean[0], 1.0);
  EXPECT_LT(forwardMean[1], 2.0);
  // ...but the one-sided fit collapses it onto a patch of the sphere, and only the symmetric one covers the sphere.
  EXPECT_GT(backwardMean[0], 10.0);
  EXPECT_LT(backwardMean[1], 0.2 * backwardMean[0]);
  EXPECT_LT(backwardP95[1], 0.25 * backwardP95[0]);
  EXPECT_GT(uncovered[0], 0.8);
  EXPECT_LT(uncovered[1], 0.5 * uncovered[0]);
}

TEST(MeshToMeshRegistrationFilter, PartialScanFlagsUncoveredVerticesInsteadOfCollapsingThem)
{
  // The subject misses its "vault": everything above z = 15 mm is cut away, leaving an open border.
  auto                                     full = BumpyEllipsoid(160);
  std::vector<cf::TriangleMesh::IndexType> kept;
  const auto &                             P = full->GetPoints();
  const auto &                             T = full->GetTriangles();
  const double                             cut = 15.0;
  for (Eigen::Index f = 0; f < T.rows(); ++f)
  {
    if (P(T(f, 0), 2) < cut && P(T(f, 1), 2) < cut && P(T(f, 2), 2) < cut)
    {
      kept.push_back(f);
    }
  }
  auto partial = cf::ExtractTriangles(*full, kept);
  auto templ = Sphere(40.0, 60);
  auto filter = Filter::New();
  filter->SetMovingMesh(templ);
  filter->SetFixedMesh(partial);
  filter->SetNumberOfLevels(5);
  filter->Update();
  const auto & s = filter->GetSummary();
  const auto * out = filter->GetOutput();
  const auto & valid = out->GetPointData("Valid");
  const auto & Y = out->GetPoints();
  std::int64_t invalid = 0, invalidOnCut = 0, validBelow = 0, below = 0;
  double       highestInvalid = -1e9;
  for (Eigen::Index i = 0; i < Y.rows(); ++i)
  {
    if (valid(i, 0) == 0)
    {
      ++invalid;
      highestInvalid = std::max(highestInvalid, Y(i, 2));
      invalidOnCut += std::abs(Y(i, 2) - cut) < 0.5;
    }
    if (Y(i, 2) < cut - 5)
    {
      ++below;
      validBelow += valid(i, 0) != 0;
    }
  }
  std::cout << "partial: valid " << s.ValidVertices << " of " << Y.rows() << ", mean " << s.TemplateToSubjectMean
            << " p99 " << s.TemplateToSubjectP99 << " max " << s.TemplateToSubjectMax << " mm; highest invalid z "
            << highestInvalid << ", invalid within 0.5 mm of the cut " << invalidOnCut << "\n";
  EXPECT_GT(invalid, Y.rows() / 10);                        // the vault is flagged
  EXPECT_GT(static_cast<double>(validBelow), 0.97 * below); // the covered part is used
  EXPECT_GT(highestInvalid, cut + 10.0);                    // the vault still stands: not collapsed onto the cut
  EXPECT_LT(static_cast<double>(invalidOnCut), 0.1 * invalid);
  EXPECT_LT(s.TemplateToSubjectMean, 0.3);
  EXPECT_LT(s.TemplateToSubjectP99, 1.5);
  EXPECT_EQ(s.FlippedTriangles, 0);
}

TEST(MeshToMeshRegistrationFilter, LandmarksFixTheCorrespondenceOfASymmetricShape)
{
  // A sphere rotated by 40° about z: every rotation fits its surface, only landmarks tell which one is right.
  auto         templ = Sphere(40.0, 40);
  auto         subject = Sphere(40.0, 100);
  const double a = 40.0 * 3.14159265358979 / 180.0;
  auto         rotate = [a](const Eigen::RowVector3d & p) {
    return Eigen::RowVector3d(std::cos(a) * p[0] - std::sin(a) * p[1], std::sin(a) * p[0] + std::cos(a) * p[1], p[2]);
  };
  auto & sp = subject->GetPoints();
  for (Eigen::Index i = 0; i < sp.rows(); ++i)
    sp.row(i) = rotate(sp.row(i));
  cf::LandmarkList   moving, fixed;
  const Eigen::Index ids[4] = { 0, 100, 700, 1200 };
  for (int k = 0; k < 4; ++k)
  {
    const Eigen::RowVector3d p = templ->GetPoints().row(ids[k]), q = rotate(p);
    moving.push_back({ "L" + std::to_string(k), { p[0], p[1], p[2] } });
    fixed.push_back({ "L" + std::to_string(k), { q[0], q[1], q[2] } });
  }
  fixed.push_back({ "unpaired", { 0, 0, 0 } }); // ignored with a warning
  double error[2];
  for (int withLandmarks = 0; withLandmarks < 2; ++withLandmarks)
  {
    auto filter = Filter::New();
    filter->SetMovingMesh(templ);
    filter->SetFixedMesh(subject);
    filter->SetNumberOfLevels(3);
    filter->GlobalWarningDisplayOff();
    if (withLandmarks)
    {
      filter->SetMovingLandmarks(moving);
      filter->SetFixedLandmarks(fixed);
    }
    filter->Update();
    const auto & Y = filter->GetOutput()->GetPoints();
    double       sum = 0;
    for (Eigen::Index i = 0; i < Y.rows(); ++i)
      sum += (Y.row(i) - rotate(templ->GetPoints().row(i))).norm();
    error[withLandmarks] = sum / static_cast<double>(Y.rows());
    if (withLandmarks)
    {
      EXPECT_EQ(filter->GetSummary().MatchedLandmarks, 4u);
      EXPECT_LT(filter->GetSummary().LandmarkRMS, 0.5);
    }
  }
  std::cout << "correspondence error without landmarks " << error[0] << " mm, with " << error[1] << " mm\n";
  EXPECT_GT(error[0], 10.0);
  EXPECT_LT(error[1], 0.5);
}

TEST(MeshToMeshRegistrationFilter, BadInputGivesClearErrorsAndNoOutput)
{
  auto templ = Sphere(40.0, 30);
  auto subject = BumpyEllipsoid(60);
  auto expectError = [&](const cf::TriangleMesh::Pointer & t,
                         const cf::TriangleMesh::Pointer & s,
                         const std::string &               fragment,
                         const cf::LandmarkList &          lm = {},
                         const cf::LandmarkList &          ls = {},
                         cf::RegistrationStart             start = cf::RegistrationStart::PoseSearch) {
    auto filter = Filter::New();
    filter->SetStart(start);
    filter->SetMovingMesh(t);
    filter->SetFixedMesh(s);
    filter->SetMovingLandmarks(lm);
    filter->SetFixedLandmarks(ls);
    try
    {
      filter->Update();
      ADD_FAILURE() << "no exception; expected one mentioning '" << fragment << "'";
    }
    catch (const itk::ExceptionObject & e)
    {
      EXPECT_NE(std::string(e.GetDescription()).find(fragment), std::string::npos) << e.GetDescription();
      EXPECT_EQ(std::string(e.GetDescription()).find('\n'), std::string::npos) << "one line";
    }
    EXPECT_EQ(filter->GetOutput()->GetNumberOfPoints(), 0) << "no partial output";
  };
  expectError(cf::TriangleMesh::New(), subject, "template mesh: empty mesh");
  expectError(templ, cf::TriangleMesh::New(), "subject mesh: empty mesh");
  auto nan = cf::TriangleMesh::New();
  nan->DeepCopy(subject);
  nan->GetPoints()(5, 1) = std::nan("");
  expectError(templ, nan, "subject mesh: point 5 has a non-finite coordinate");
  auto far = cf::TriangleMesh::New();
  far->DeepCopy(subject);
  far->GetPoints().col(0).array() += 1000.0;
  // Far away, the pose search finds it; from the identity there is nothing to pair.
  expectError(templ,
              far,
              "subject mesh: no overlap with the template after the identity start",
              {},
              {},
              cf::RegistrationStart::Identity);
  expectError(templ,
              subject,
              "subject landmarks: no label matches a label of template landmarks",
              { { "nasion", { 0, 0, 40 } } },
              { { "gnathion", { 0, 0, -40 } } });
  expectError(templ,
              subject,
              "subject landmarks: label 'a' appears twice",
              { { "a", { 0, 0, 40 } } },
              { { "a", { 0, 0, 40 } }, { "a", { 0, 0, 41 } } });
  {
    auto filter = Filter::New();
    filter->SetMovingMesh(templ);
    filter->SetFixedMesh(subject);
    filter->SetMaximumNormalAngle(0.0);
    EXPECT_THROW(filter->Update(), itk::ExceptionObject);
  }
  auto missing = Filter::New();
  missing->SetMovingMesh(templ);
  EXPECT_THROW(missing->Update(), itk::ExceptionObject);
}

TEST(MeshToMeshRegistrationFilter, SameResultWithOneOrTwoThreads)
{
  auto                             templ = Sphere(40.0, 30);
  auto                             subject = BumpyEllipsoid(80);
  cf::TriangleMesh::PointArrayType result[2];
  for (unsigned int threads = 1; threads <= 2; ++threads)
  {
    auto filter = Filter::New();
    filter->SetMovingMesh(templ);
    filter->SetFixedMesh(subject);
    filter->SetNumberOfLevels(4);
    filter->SetNumberOfThreads(threads);
    filter->Update();
    result[threads - 1] = filter->GetOutput()->GetPoints();
  }
  EXPECT_EQ((result[0] - result[1]).cwiseAbs().maxCoeff(), 0.0);
}

TEST(MeshToMeshRegistrationFilter, RunsAgainOnlyWhenAParameterChanges)
{
  auto templ = Sphere(40.0, 24);
  auto subject = BumpyEllipsoid(60);
  auto filter = Filter::New();
  filter->SetMovingMesh(templ);
  filter->SetFixedMesh(subject);
  filter->SetNumberOfLevels(2);
  int  runs = 0;
  auto counter = itk::CStyleCommand::New();
  counter->SetClientData(&runs);
  counter->SetCallback([](itk::Object *, const itk::EventObject &, void * data) { ++*static_cast<int *>(data); });
  filter->AddObserver(itk::StartEvent(), counter);
  float lastProgress = 0;
  auto  progress = itk::CStyleCommand::New();
  progress->SetClientData(&lastProgress);
  progress->SetCallback([](itk::Object * o, const itk::EventObject &, void * data) {
    auto * last = static_cast<float *>(data);
    *last = std::max(*last, static_cast<itk::ProcessObject *>(o)->GetProgress());
  });
  filter->AddObserver(itk::ProgressEvent(), progress);
  filter->Update();
  filter->Update();
  EXPECT_EQ(runs, 1);
  EXPECT_FLOAT_EQ(lastProgress, 1.0f);
  filter->SetLandmarkWeight(5.0);
  filter->Update();
  EXPECT_EQ(runs, 2);
  filter->SetMaximumNormalAngle(75.0);
  filter->Update();
  EXPECT_EQ(runs, 3);
  std::ostringstream os;
  filter->Print(os);
  EXPECT_NE(os.str().find("LandmarkWeight: 5"), std::string::npos);
  EXPECT_NE(os.str().find("MaximumNormalAngle: 75"), std::string::npos);
}

namespace
{
/** Two closed shells in one mesh, like a skull vault on CT: `outer` (outward normals) and the same surface moved
 * `thickness` inward along its vertex normals with its triangles reversed, so that its normals face the centre (the
 * inner table, normals toward the brain, as the bone iso-surface has them). With `facingOut`, the inner shell keeps
 * the outer one's orientation instead: the back wall of a sinus behind the forehead, facing the same way. */
cf::TriangleMesh::Pointer
WithInnerShell(const cf::TriangleMesh & outer, double thickness, bool facingOut = false)
{
  const auto &                     P = outer.GetPoints();
  const auto &                     T = outer.GetTriangles();
  const auto                       n = cf::ComputeVertexNormals(outer);
  cf::TriangleMesh::PointArrayType points(2 * P.rows(), 3);
  points << P, P - thickness * n;
  cf::TriangleMesh::TriangleArrayType triangles(2 * T.rows(), 3);
  triangles.topRows(T.rows()) = T;
  triangles.bottomRows(T.rows()) << T.col(0).array() + P.rows(), T.col(2).array() + P.rows(),
    T.col(1).array() + P.rows();
  if (facingOut)
  {
    triangles.bottomRows(T.rows()) = T.array() + P.rows();
  }
  auto mesh = cf::TriangleMesh::New();
  mesh->SetPoints(points);
  mesh->SetTriangles(triangles);
  return mesh;
}

/** The bumpy ellipsoid at a skull's size (semi-axes about 74, 64, 54 mm). */
cf::TriangleMesh::Pointer
OuterTable(int resolution)
{
  auto mesh = BumpyEllipsoid(resolution);
  mesh->GetPoints() *= 1.6;
  return mesh;
}
} // namespace

// An outer-surface template (a dry skull's scan) onto a CT-like bone surface that also has the inner table 6 mm inside
// with inward normals. Without the normal rule the inner table is within the symmetric rejection distance: it pulls
// the template inward and vertices snap onto it. With the rule every pair joins surfaces facing the same way.
TEST(MeshToMeshRegistrationFilter, OuterTemplateStaysOnTheOuterShellOfATwoShellSubject)
{
  auto         templ = Sphere(70.0, 56); // 3026 vertices
  auto         outer = OuterTable(200);
  auto         subject = WithInnerShell(*outer, 6.0);
  double       toOuter[2];
  std::int64_t valid[2];
  for (int rule = 1; rule >= 0; --rule)
  {
    auto filter = Filter::New();
    filter->SetMovingMesh(templ);
    filter->SetFixedMesh(subject);
    filter->SetRejectOccludedSubjectPoints(false); // the normal rule alone (the occlusion rule also helps here)
    if (!rule)
    {
      filter->SetMaximumNormalAngle(180.0);
    }
    filter->Update();
    const auto & s = filter->GetSummary();
    const auto * out = filter->GetOutput();
    toOuter[rule] = MeanDistance(*out, *outer);
    valid[rule] = s.ValidVertices;
    std::cout << (rule ? "normal rule on (90 deg)" : "normal rule off") << ": mean distance to the outer shell "
              << toOuter[rule] << " mm; summary t->s mean " << s.TemplateToSubjectMean << " max "
              << s.TemplateToSubjectMax << ", s->t mean " << s.SubjectToTemplateMean << " over " << s.SubjectPointsUsed
              << " subject points; valid " << s.ValidVertices << " of " << templ->GetNumberOfPoints() << "; "
              << s.Evaluations << " evaluations, " << s.Seconds << " s\n";
    EXPECT_EQ(s.FlippedTriangles, 0);
    EXPECT_GT(cf::ComputeEnclosedVolume(*out), 0.0);
  }
  EXPECT_LT(toOuter[1], 0.3);
  EXPECT_EQ(valid[1], templ->GetNumberOfPoints());
  // Without the rule the fit is pulled between the shells (README.md, "Orientation"): the rule makes the difference.
  EXPECT_GT(toOuter[0], 1.0);
  EXPECT_GT(toOuter[0], 10.0 * toOuter[1]);
}

// The same outer-surface template onto a subject whose inner shell (8 mm inside) faces outward like the outer one: the
// back wall of a frontal sinus, turbinates and the other walls a CT shows behind the outer surface, which the normal
// rule cannot tell from the outer surface. Its points lie inside the template and are seen through the outer shell, so
// the symmetric term leaves them out (README.md, "Occluded subject points"); kept, they pull the template inward.
TEST(MeshToMeshRegistrationFilter, SubjectPointsBehindTheOuterSurfaceDoNotPullTheTemplateIn)
{
  // The template starts near the outer surface, as a generic skull template does after its start: a coarser copy of
  // it, 4 % larger.
  auto templ = OuterTable(60);
  templ->GetPoints() *= 1.04;
  auto   outer = OuterTable(200);
  auto   subject = WithInnerShell(*outer, 8.0, true);
  double toOuter[2];
  for (int rule = 1; rule >= 0; --rule)
  {
    auto filter = Filter::New();
    filter->SetMovingMesh(templ);
    filter->SetFixedMesh(subject);
    filter->SetRejectOccludedSubjectPoints(rule == 1);
    filter->Update();
    const auto & s = filter->GetSummary();
    toOuter[rule] = MeanDistance(*filter->GetOutput(), *outer);
    std::cout << (rule ? "occluded points left out" : "occluded points kept") << ": mean distance to the outer shell "
              << toOuter[rule] << " mm; valid " << s.ValidVertices << " of " << templ->GetNumberOfPoints() << "; "
              << s.Evaluations << " evaluations; subject to template " << s.SubjectToTemplateMean << " mm over "
              << s.SubjectPointsUsed << " points\n";
    EXPECT_EQ(s.FlippedTriangles, 0);
    if (rule)
    {
      EXPECT_EQ(s.ValidVertices, templ->GetNumberOfPoints());
      // The summary leaves the inner shell out as the fit does: it reports the fit, not the shell's depth.
      EXPECT_LT(s.SubjectToTemplateMean, 0.3);
    }
  }
  EXPECT_LT(toOuter[1], 0.3);
  EXPECT_GT(toOuter[0], 3.0 * toOuter[1]);
}

namespace
{
/** The triangles [first, first + count) of a mesh, as a mesh. */
cf::TriangleMesh::Pointer
Part(const cf::TriangleMesh & mesh, Eigen::Index first, Eigen::Index count)
{
  std::vector<cf::TriangleMesh::IndexType> ids(static_cast<size_t>(count));
  std::iota(ids.begin(), ids.end(), static_cast<cf::TriangleMesh::IndexType>(first));
  return cf::ExtractTriangles(mesh, ids);
}

/** Mean distance from the points [first, first + count) of `from` to `to`. */
double
MeanDistance(const cf::TriangleMesh & from, Eigen::Index first, Eigen::Index count, const cf::TriangleMesh & to)
{
  auto locator = cf::TriangleMeshPointLocator::New();
  locator->Build(to);
  std::vector<cf::TriangleMeshPointLocator::Result> res;
  locator->FindClosestPoints(from.GetPoints().middleRows(first, count), res);
  double sum = 0;
  for (const auto & r : res)
    sum += std::sqrt(r.SquaredDistance);
  return sum / static_cast<double>(res.size());
}
} // namespace

// A template that has both surfaces itself (the phantom's cranium template) onto a subject that has both: each
// template shell must land on its own subject shell, with the rule as without it.
TEST(MeshToMeshRegistrationFilter, TwoShellTemplateFitsBothShellsOfATwoShellSubject)
{
  auto               sphere = Sphere(70.0, 40);
  auto               templ = WithInnerShell(*sphere, 6.0);
  auto               outer = OuterTable(160);
  auto               subject = WithInnerShell(*outer, 6.0);
  const Eigen::Index half = sphere->GetNumberOfPoints();
  auto               subjectInner = Part(*subject, outer->GetNumberOfTriangles(), outer->GetNumberOfTriangles());
  double             outerMean[2], innerMean[2];
  for (int rule = 1; rule >= 0; --rule)
  {
    auto filter = Filter::New();
    filter->SetMovingMesh(templ);
    filter->SetFixedMesh(subject);
    if (!rule)
    {
      filter->SetMaximumNormalAngle(180.0);
    }
    filter->Update();
    const auto & s = filter->GetSummary();
    outerMean[rule] = MeanDistance(*filter->GetOutput(), 0, half, *outer);
    innerMean[rule] = MeanDistance(*filter->GetOutput(), half, half, *subjectInner);
    std::cout << (rule ? "normal rule on" : "normal rule off") << ": template outer shell -> subject outer "
              << outerMean[rule] << " mm, template inner shell -> subject inner " << innerMean[rule] << " mm; valid "
              << s.ValidVertices << " of " << templ->GetNumberOfPoints() << ", " << s.Seconds << " s\n";
    EXPECT_EQ(s.FlippedTriangles, 0);
  }
  EXPECT_LT(outerMean[1], 0.3);
  EXPECT_LT(innerMean[1], 0.3);
  EXPECT_LE(outerMean[1], 1.1 * outerMean[0] + 0.01);
  EXPECT_LE(innerMean[1], 1.1 * innerMean[0] + 0.01);
}
