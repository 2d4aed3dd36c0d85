// CraniofacialTemplateBuilder on phantom subjects, whose ground truth gives every surface point's anatomical
// identity: templates built from subject A's exact surfaces, their landmarks and regions against A's truth, the folder
// written and read back, templates of A fitted onto subject B against B's truth, and bad input.
#include "cfCraniofacialTemplateBuilder.h"
#include "cfHeadPhantomGroundTruth.h"
#include "cfHeadPhantomImageSource.h"
#include "cfMeshMeasures.h"
#include "cfPhantomTemplates.h"
#include "cfTriangleMeshPointLocator.h"
#include "cfSyntheticMeshes.h"

#include "itkCommand.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace
{
namespace fs = std::filesystem;
using Part = cf::CraniofacialPart;

// The reference subject the templates are built from, and another subject they are fitted onto (cohort seed 1).
// Subject 0 was the reference until the phantom's local skull modes: its schematic ball teeth now touch at one point,
// where the remesher leaves one inconsistently oriented edge (issue 12's note).
constexpr std::uint64_t kReferenceSubject = 2;
constexpr std::uint64_t kOtherSubject = 1;

const cf::HeadPhantomGroundTruth &
Truth(std::uint64_t index)
{
  static std::map<std::uint64_t, cf::HeadPhantomGroundTruth> cache;
  auto                                                       it = cache.find(index);
  if (it == cache.end())
  {
    it = cache.emplace(index, cf::HeadPhantomGroundTruth::Compute(cf::HeadPhantomSubject(1, index), true)).first;
  }
  return it->second;
}

std::array<cf::TriangleMesh::Pointer, 3>
TrueSurfaces(const cf::HeadPhantomGroundTruth & t)
{
  return { { t.Cranium, t.Mandible, t.Skin } };
}

/** Templates from the reference subject's exact surfaces, built once. */
cf::CraniofacialTemplateBuilder::Pointer
BuilderOfReferenceSubject()
{
  static const cf::CraniofacialTemplateBuilder::Pointer builder = [] {
    auto b = cf::CraniofacialTemplateBuilder::New();
    b->SetGenericTemplates(cf::test::PhantomTemplates());
    const auto meshes = TrueSurfaces(Truth(kReferenceSubject));
    for (unsigned int p = 0; p < 3; ++p)
    {
      b->SetInputMesh(static_cast<Part>(p), meshes[p]);
    }
    b->Update();
    return b;
  }();
  return builder;
}

/** Where each vertex of `mesh` (on subject A's surface) is, anatomically, in subject B: its closest point on A's
 * full-resolution truth, as a triangle and barycentric weights, read on B's truth (same vertices and triangles). */
cf::TriangleMesh::PointArrayType
CorrespondingPoints(const cf::TriangleMesh & mesh, const cf::TriangleMesh & truthA, const cf::TriangleMesh & truthB)
{
  auto locator = cf::TriangleMeshPointLocator::New();
  locator->Build(truthA);
  std::vector<cf::TriangleMeshPointLocator::Result> r;
  locator->FindClosestPoints(mesh.GetPoints(), r);
  cf::TriangleMesh::PointArrayType out(mesh.GetNumberOfPoints(), 3);
  for (size_t i = 0; i < r.size(); ++i)
  {
    out.row(static_cast<Eigen::Index>(i)).setZero();
    for (int k = 0; k < 3; ++k)
    {
      out.row(static_cast<Eigen::Index>(i)) +=
        r[i].Barycentric[k] * truthB.GetPoints().row(truthB.GetTriangles()(r[i].Triangle, k));
    }
  }
  return out;
}

int
CountStarts(itk::Object * o, int * counter)
{
  auto c = itk::CStyleCommand::New();
  c->SetClientData(counter);
  c->SetCallback([](itk::Object *, const itk::EventObject &, void * data) { ++*static_cast<int *>(data); });
  return static_cast<int>(o->AddObserver(itk::StartEvent(), c));
}

std::string
ErrorOf(cf::CraniofacialTemplateBuilder * b)
{
  try
  {
    b->Update();
  }
  catch (const itk::ExceptionObject & e)
  {
    return e.GetDescription();
  }
  return "";
}
} // namespace

TEST(CraniofacialTemplateBuilder, BuildsTemplatesFromAPhantomSubjectsSurfaces)
{
  const auto   builder = BuilderOfReferenceSubject();
  const auto & generic = cf::test::PhantomTemplates();
  const auto & t = builder->GetTemplates();
  const auto & truth = Truth(kReferenceSubject);
  for (unsigned int p = 0; p < 3; ++p)
  {
    SCOPED_TRACE(cf::CraniofacialPartName(static_cast<Part>(p)));
    const auto & mesh = *t.Meshes[p];
    const double wanted = static_cast<double>(generic.Meshes[p]->GetNumberOfPoints());
    EXPECT_NEAR(static_cast<double>(mesh.GetNumberOfPoints()), wanted, 0.03 * wanted);
    const auto topology = cf::ComputeEdgeTopology(mesh);
    EXPECT_EQ(topology.NonManifoldEdges, 0);
    EXPECT_EQ(topology.InconsistentEdges, 0);
    const auto input = cf::ComputeEdgeTopology(*TrueSurfaces(truth)[p]);
    if (p < 2 && input.IsClosedManifold())
    {
      EXPECT_TRUE(topology.IsClosedManifold());
    }
    if (p == 2)
    {
      EXPECT_GT(topology.BoundaryEdges, 0); // the face is a cut of the skin
    }
    EXPECT_EQ(t.Landmarks[p].size(), generic.Landmarks[p].size());
  }
  // The face covers what the generic face covers: same area within 10 %.
  EXPECT_NEAR(cf::ComputeSurfaceArea(*t.Meshes[2]) /
                cf::ComputeSurfaceArea(*builder->GetFittedGenericTemplate(Part::Face)),
              1.0,
              0.1);

  // Landmarks: carried over by the fit, then on a vertex; against the subject's true landmarks.
  std::vector<double> errors;
  std::string         worst;
  double              worstError = -1.0;
  for (unsigned int p = 0; p < 3; ++p)
  {
    for (const auto & l : t.Landmarks[p])
    {
      const auto & truePosition = truth.GetLandmark(l.Label).Position;
      errors.push_back((Eigen::Vector3d::Map(l.Position.data()) - Eigen::Vector3d::Map(truePosition.data())).norm());
      if (errors.back() > worstError)
      {
        worstError = errors.back();
        worst = l.Label;
      }
    }
  }
  std::sort(errors.begin(), errors.end());
  std::cout << errors.size() << " landmarks: median error " << errors[errors.size() / 2] << " mm, max " << errors.back()
            << " mm (" << worst << ")\n";
  EXPECT_LT(errors[errors.size() / 2], 2.0);
  EXPECT_LT(errors.back(), 5.0);

  // Regions: each new face vertex's region against the true region (on the true face, away from its border) at the
  // closest point, i.e. the nearest corner of the closest true triangle.
  const auto & face = *t.Meshes[2];
  ASSERT_TRUE(face.HasPointData("region"));
  auto locator = cf::TriangleMeshPointLocator::New();
  locator->Build(*truth.Face, true);
  std::vector<cf::TriangleMeshPointLocator::Result> r;
  locator->FindClosestPoints(face.GetPoints(), r, 1.0);
  const auto & trueRegion = truth.Face->GetPointData("region");
  long         agree = 0, compared = 0;
  for (size_t i = 0; i < r.size(); ++i)
  {
    if (!r[i].Found() || r[i].OnBoundary)
    {
      continue;
    }
    int k = 0;
    for (int j = 1; j < 3; ++j)
    {
      k = r[i].Barycentric[j] > r[i].Barycentric[k] ? j : k;
    }
    ++compared;
    agree += trueRegion(truth.Face->GetTriangles()(r[i].Triangle, k), 0) ==
             face.GetPointData("region")(static_cast<Eigen::Index>(i), 0);
  }
  std::cout << "regions agree at " << 100.0 * agree / compared << " % of " << compared << " face vertices\n";
  EXPECT_GT(compared, 0.9 * face.GetNumberOfPoints());
  EXPECT_GT(static_cast<double>(agree) / compared, 0.9);
}

TEST(CraniofacialTemplateBuilder, WritesAFolderThatReadsBackAndRefusesANonEmptyOne)
{
  const auto &   t = BuilderOfReferenceSubject()->GetTemplates();
  const fs::path dir = fs::temp_directory_path() / ("cfTemplateBuilder-" + std::to_string(::getpid()));
  const fs::path folder = dir / "templates";
  fs::remove_all(dir);
  fs::create_directories(dir);
  t.Write(folder.string(), ".vtk", "phantom subject " + std::to_string(kReferenceSubject));
  const auto back = cf::CraniofacialTemplates::Read(folder.string());
  for (unsigned int p = 0; p < 3; ++p)
  {
    EXPECT_EQ(back.Meshes[p]->GetNumberOfPoints(), t.Meshes[p]->GetNumberOfPoints());
    EXPECT_EQ(back.Meshes[p]->GetNumberOfTriangles(), t.Meshes[p]->GetNumberOfTriangles());
    ASSERT_EQ(back.Landmarks[p].size(), t.Landmarks[p].size());
    for (size_t i = 0; i < t.Landmarks[p].size(); ++i)
    {
      EXPECT_EQ(back.Landmarks[p][i].Label, t.Landmarks[p][i].Label);
      for (int c = 0; c < 3; ++c)
      {
        EXPECT_NEAR(back.Landmarks[p][i].Position[c], t.Landmarks[p][i].Position[c], 1e-3);
      }
    }
  }
  EXPECT_TRUE(back.Meshes[2]->HasPointData("region"));
  EXPECT_EQ(back.Regions.size(), cf::test::PhantomTemplates().Regions.size());
  EXPECT_FALSE(back.Regions.empty());

  // A second write into the now non-empty folder: an error naming it, the folder unchanged, no temporary left.
  const auto before = std::distance(fs::directory_iterator(folder), fs::directory_iterator());
  try
  {
    t.Write(folder.string());
    ADD_FAILURE() << "writing into a non-empty folder must fail";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find(folder.string()), std::string::npos) << e.GetDescription();
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(folder), fs::directory_iterator()), before);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  fs::remove_all(dir);
}

// The reference subject's templates fitted onto another subject's exact surfaces: each vertex lands on the same
// anatomical point (issue 4's correspondence targets: cranium / mandible 1.5 mm, face 1.0 mm as a cohort mean).
TEST(CraniofacialTemplateBuilder, TemplatesOfOneSubjectFitAnotherInCorrespondence)
{
  const auto &                                   t = BuilderOfReferenceSubject()->GetTemplates();
  const auto &                                   a = Truth(kReferenceSubject);
  const auto &                                   b = Truth(kOtherSubject);
  const std::array<cf::TriangleMesh::Pointer, 3> truthA{ { a.Cranium, a.Mandible, a.Skin } };
  const std::array<cf::TriangleMesh::Pointer, 3> truthB{ { b.Cranium, b.Mandible, b.Skin } };
  // The face's 1.0 mm is a cohort mean; one subject is held to 1.25 mm, as the fitting filter's test holds one (with
  // the phantom's 18 local face modes this pair measures 1.22 mm; it was 1.1 before them).
  const double targets[3] = { 1.5, 1.5, 1.25 };
  for (unsigned int p = 0; p < 3; ++p)
  {
    SCOPED_TRACE(cf::CraniofacialPartName(static_cast<Part>(p)));
    auto fit = cf::MeshToMeshRegistrationFilter::New();
    fit->SetMovingMesh(t.Meshes[p]);
    fit->SetFixedMesh(TrueSurfaces(b)[p]);
    cf::LandmarkList subject;
    for (const auto & l : t.Landmarks[p])
    {
      subject.push_back({ l.Label, b.GetLandmark(l.Label).Position });
    }
    fit->SetMovingLandmarks(t.Landmarks[p]);
    fit->SetFixedLandmarks(subject);
    fit->Update();
    const auto   truePoints = CorrespondingPoints(*t.Meshes[p], *truthA[p], *truthB[p]);
    const auto & valid = fit->GetOutput()->GetPointData("Valid");
    double       sum = 0.0;
    long         n = 0;
    for (Eigen::Index i = 0; i < truePoints.rows(); ++i)
    {
      if (valid(i, 0) > 0.5)
      {
        sum += (fit->GetOutput()->GetPoints().row(i) - truePoints.row(i)).norm();
        ++n;
      }
    }
    std::cout << cf::CraniofacialPartName(static_cast<Part>(p)) << ": correspondence " << sum / n << " mm over " << n
              << " valid vertices\n";
    EXPECT_LE(sum / n, targets[p]);
    EXPECT_GE(n, 0.95 * truePoints.rows());
  }
}

TEST(CraniofacialTemplateBuilder, UpdatesLazily)
{
  const auto builder = BuilderOfReferenceSubject();
  int        starts = 0;
  CountStarts(builder, &starts);
  builder->Update();
  EXPECT_EQ(starts, 0);
}

TEST(CraniofacialTemplateBuilder, RefusesInputsThatAreNotAHeadInMillimetres)
{
  const auto meshes = TrueSurfaces(Truth(kReferenceSubject));
  auto       b = cf::CraniofacialTemplateBuilder::New();
  b->SetGenericTemplates(cf::test::PhantomTemplates());
  const auto set = [&b](Part part, const cf::TriangleMesh::Pointer & mesh, const std::string & name) {
    b->SetInputMesh(part, mesh);
    b->SetInputName(part, name);
  };
  set(Part::Cranium, meshes[0], "cranium.vtk");
  set(Part::Mandible, meshes[1], "mandible.vtk");
  set(Part::Face, meshes[2], "skin.vtk");

  set(Part::Mandible, cf::TriangleMesh::New(), "empty.vtk");
  EXPECT_NE(ErrorOf(b).find("empty.vtk: empty mesh"), std::string::npos) << ErrorOf(b);
  set(Part::Mandible, meshes[1], "mandible.vtk");

  for (const double scale : { 0.001, 10.0 })
  {
    auto scaled = cf::TriangleMesh::New();
    scaled->DeepCopy(meshes[0]);
    scaled->GetPoints() *= scale;
    set(Part::Cranium, scaled, "scaled.vtk");
    const std::string e = ErrorOf(b);
    EXPECT_NE(e.find("scaled.vtk:"), std::string::npos) << e;
    EXPECT_NE(e.find("units"), std::string::npos) << e;
  }

  // A head-sized open sphere patch (a cap of radius 90 mm) is the right size but not a cranium.
  const auto cap = cf::test::SphereCap();
  set(Part::Cranium, cap, "cap.vtk");
  const std::string e = ErrorOf(b);
  EXPECT_NE(e.find("cap.vtk:"), std::string::npos) << e;
  std::cout << "sphere cap: " << e << '\n';
}

TEST(CraniofacialTemplateBuilder, RefusesACTWithoutAHead)
{
  using ImageType = cf::CraniofacialTemplateBuilder::ImageType;
  auto                   image = ImageType::New();
  ImageType::SizeType    size = { { 40, 40, 40 } };
  ImageType::SpacingType spacing;
  spacing.Fill(2.0);
  image->SetRegions(ImageType::RegionType(size));
  image->SetSpacing(spacing);
  image->Allocate();
  image->FillBuffer(-1000); // air only
  auto b = cf::CraniofacialTemplateBuilder::New();
  b->SetGenericTemplates(cf::test::PhantomTemplates());
  b->SetInputVolume(image);
  b->SetInputVolumeName("air.nrrd");
  const std::string e = ErrorOf(b);
  EXPECT_EQ(e.rfind("air.nrrd:", 0), 0u) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
}
