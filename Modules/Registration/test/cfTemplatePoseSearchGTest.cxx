#include "cfTemplatePoseSearch.h"
#include "cfMeshMeasures.h"
#include "cfSyntheticMeshes.h"
#include "cfVTKMeshBridge.h"

#include <vtkAppendPolyData.h>
#include <vtkCubeSource.h>
#include <vtkTriangleFilter.h>

#include <gtest/gtest.h>

#include <cmath>

namespace
{
constexpr double Pi = 3.14159265358979323846;

/** A head-sized shape with no symmetry: a sphere's points moved radially by low-order harmonics and by a few bumps
 * of the size of a nose, a chin or an ear. */
cf::TriangleMesh::Pointer
Potato(int resolution)
{
  auto   mesh = cf::test::Sphere(0.5, resolution); // vtkSphereSource's default radius; only the directions are used
  auto & p = mesh->GetPoints();
  for (Eigen::Index i = 0; i < p.rows(); ++i)
  {
    const Eigen::Vector3d u = p.row(i).transpose().normalized();
    double                bump =
      1.0 + 0.12 * u.x() * u.y() + 0.10 * std::sin(2.5 * u.z() + 0.7) * u.x() + 0.08 * std::cos(3 * u.y() - 0.4);
    const double features[4][4] = {
      { 0.1, -1, 0.1, 0.25 }, { 0.2, -0.8, -0.6, 0.18 }, { 1, 0.2, 0.1, 0.12 }, { -0.6, 0.5, 0.6, 0.1 }
    }; // direction, height
    for (const auto & f : features)
    {
      const double c = u.dot(Eigen::Vector3d(f[0], f[1], f[2]).normalized());
      bump += f[3] * std::exp(-(1 - c) / 0.02);
    }
    p.row(i) = (Eigen::Vector3d(95, 75, 70).cwiseProduct(u) * bump + Eigen::Vector3d(3, -40, 20)).transpose();
  }
  mesh->Modified();
  return mesh;
}

/** The triangles of `mesh` whose centroid satisfies `keep` (a patch of it). */
template <typename Predicate>
cf::TriangleMesh::Pointer
Patch(const cf::TriangleMesh & mesh, Predicate keep)
{
  std::vector<cf::TriangleMesh::IndexType> ids;
  const auto &                             p = mesh.GetPoints();
  const auto &                             t = mesh.GetTriangles();
  for (Eigen::Index f = 0; f < t.rows(); ++f)
  {
    const Eigen::Vector3d c = (p.row(t(f, 0)) + p.row(t(f, 1)) + p.row(t(f, 2))).transpose() / 3.0;
    if (keep(c))
      ids.push_back(f);
  }
  return cf::ExtractTriangles(mesh, ids);
}

Eigen::Matrix3d
Rotation(double ax, double ay, double az)
{
  return (Eigen::AngleAxisd(az * Pi / 180, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(ay * Pi / 180, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(ax * Pi / 180, Eigen::Vector3d::UnitX()))
    .toRotationMatrix();
}

cf::TriangleMesh::Pointer
Moved(const cf::TriangleMesh & mesh, const Eigen::Matrix3d & R, const Eigen::Vector3d & t)
{
  auto out = cf::TriangleMesh::New();
  out->SetTriangles(mesh.GetTriangles());
  cf::TriangleMesh::PointArrayType p = mesh.GetPoints();
  for (Eigen::Index i = 0; i < p.rows(); ++i)
    p.row(i) = (R * p.row(i).transpose() + t).transpose();
  out->SetPoints(p);
  return out;
}

/** Mean distance (mm) between the template's vertices under the found pose and under the true one. */
double
PoseError(const cf::TriangleMesh & templ, const cf::TemplatePose & pose, const Eigen::Matrix3d & R,
          const Eigen::Vector3d & t)
{
  double       sum = 0;
  const auto & p = templ.GetPoints();
  for (Eigen::Index i = 0; i < p.rows(); ++i)
  {
    const Eigen::Vector3d x = p.row(i).transpose();
    sum += ((pose.Matrix * x + pose.Offset) - (R * x + t)).norm();
  }
  return sum / static_cast<double>(p.rows());
}

struct Case
{
  double ax, ay, az, tx, ty, tz;
};
// Within ±45° of the template's frame, head-first / feet-first / prone (180° turns) and beyond, far from the origin.
const Case Cases[] = { { 0, 0, 0, 0, 0, 0 },
                       { 40, -30, 25, 120, -80, 60 },
                       { -45, 45, -45, -150, 150, -150 },
                       { 180, 10, -20, 30, 140, -90 },
                       { 15, 180, 35, -120, -20, 75 },
                       { 90, -60, 120, 400, 0, -250 },
                       { -160, -35, 170, 60, -300, 10 } };
/** Searches `templ` on `surface` moved by case `c`; the pose error (mm) against the true pose, and the search. */
double
SearchMoved(const cf::TriangleMesh::Pointer & templ, const cf::TriangleMesh & surface, const Case & c,
            cf::TemplatePose & pose)
{
  const Eigen::Matrix3d R = Rotation(c.ax, c.ay, c.az);
  const Eigen::Vector3d t(c.tx, c.ty, c.tz);
  auto                  search = cf::TemplatePoseSearch::New();
  search->SetTemplate(templ);
  search->SetSubject(Moved(surface, R, t));
  search->Compute();
  pose = search->GetPose();
  return PoseError(*templ, pose, R, t);
}
} // namespace

TEST(TemplatePoseSearch, FindsTheShapeFromAnyOrientationAndPosition)
{
  const auto templ = Potato(48);    // the template: coarser and tessellated differently from the subject
  const auto surface = Potato(130); // the subject's surface before it is moved
  for (const auto & c : Cases)
  {
    cf::TemplatePose pose;
    const double     error = SearchMoved(templ, *surface, c, pose);
    std::cout << "rotation " << c.ax << ", " << c.ay << ", " << c.az << ": pose error " << error << " mm, score "
              << pose.Score << "\n";
    EXPECT_LT(error, 1.0) << c.ax << " " << c.ay << " " << c.az;
    EXPECT_GT(pose.Score, 0.95);
  }
}

TEST(TemplatePoseSearch, PlacesAPatchOnAWholeSurfaceWithClutterAndACutField)
{
  // A face-like patch (one side of the shape) onto the whole moved surface, which also has a plate under it (a
  // head-rest) and is cut by the field of view: the patch must land where it belongs, not on the largest area.
  const auto surface = Potato(130);
  const auto patch = Patch(*Potato(60), [](const Eigen::Vector3d & c) { return c.y() < -70; });
  ASSERT_GT(patch->GetNumberOfTriangles(), 200);
  auto plate = vtkSmartPointer<vtkCubeSource>::New();
  plate->SetBounds(-150, 150, 40, 48, -120, 160);
  auto triangles = vtkSmartPointer<vtkTriangleFilter>::New();
  triangles->SetInputConnection(plate->GetOutputPort());
  triangles->Update();
  const auto clutter = cf::PolyDataToTriangleMesh(triangles->GetOutput());
  const auto cut = Patch(*surface, [](const Eigen::Vector3d & c) { return c.z() < 75; });
  auto       append = vtkSmartPointer<vtkAppendPolyData>::New();
  append->AddInputData(cf::TriangleMeshToPolyData(*cut));
  append->AddInputData(cf::TriangleMeshToPolyData(*clutter));
  append->Update();
  const auto scene = cf::PolyDataToTriangleMesh(append->GetOutput());
  for (const auto & c : { Cases[1], Cases[3], Cases[6] })
  {
    cf::TemplatePose pose;
    const double     error = SearchMoved(patch, *scene, c, pose);
    std::cout << "patch, rotation " << c.ax << ", " << c.ay << ", " << c.az << ": pose error " << error << " mm\n";
    EXPECT_LT(error, 1.5) << c.ax << " " << c.ay << " " << c.az;
  }
}

TEST(TemplatePoseSearch, JudgesAPoseByWhatTheScanSawInAnyScannerFrame)
{
  // A scan without the top of the shape (a CT without the vault), once along the shape's axes and once turned in the
  // scanner: given the scan's field of view, the search judges a pose by the same samples in both frames. The
  // bounding box of the turned scan along the physical axes holds corners the scan never saw (the vault among them),
  // which would count against the right pose.
  const auto            templ = Potato(48);
  const auto            cut = Patch(*Potato(130), [](const Eigen::Vector3d & c) { return c.z() < 40; });
  const cf::FieldOfView axial = cf::FieldOfView::OfPoints(cut->GetPoints());
  const Case &          c = Cases[2];
  const Eigen::Matrix3d R = Rotation(c.ax, c.ay, c.az);
  const Eigen::Vector3d t(c.tx, c.ty, c.tz);
  cf::FieldOfView       turned = axial;
  turned.Axes = R;
  turned.Minimum += R.transpose() * t;
  turned.Maximum += R.transpose() * t;
  const auto search = [&](const cf::TriangleMesh::Pointer & subject, const cf::FieldOfView * field) {
    auto s = cf::TemplatePoseSearch::New();
    s->SetTemplate(templ);
    s->SetSubject(subject);
    if (field)
      s->SetFieldOfView(*field);
    s->Compute();
    return s->GetPose();
  };
  const cf::TemplatePose inAxes = search(cut, &axial);
  const cf::TemplatePose inTurned = search(Moved(*cut, R, t), &turned);
  const cf::TemplatePose inTurnedBox = search(Moved(*cut, R, t), nullptr);
  std::cout << "score along the axes " << inAxes.Score << ", turned with the field of view " << inTurned.Score
            << ", turned with the subject's bounding box " << inTurnedBox.Score << "\n";
  EXPECT_LT(PoseError(*templ, inAxes, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()), 1.0);
  EXPECT_LT(PoseError(*templ, inTurned, R, t), 1.0);
  EXPECT_NEAR(inTurned.Score, inAxes.Score, 0.02);
  EXPECT_LT(inTurnedBox.Score, inAxes.Score - 0.05) << "the bounding box of a turned scan counts what it never saw";
}

TEST(TemplatePoseSearch, SameResultWhateverTheThreads)
{
  const auto            templ = Potato(40);
  const Eigen::Matrix3d R = Rotation(170, 20, -30);
  const auto            subject = Moved(*Potato(90), R, Eigen::Vector3d(50, 60, -70));
  cf::TemplatePose      first;
  for (const unsigned threads : { 1u, 2u, 3u })
  {
    auto search = cf::TemplatePoseSearch::New();
    search->SetTemplate(templ);
    search->SetSubject(subject);
    search->SetNumberOfThreads(threads);
    search->Compute();
    if (threads == 1)
      first = search->GetPose();
    else
    {
      EXPECT_EQ(search->GetPose().Matrix, first.Matrix) << threads << " threads";
      EXPECT_EQ(search->GetPose().Offset, first.Offset) << threads << " threads";
    }
  }
}

TEST(TemplatePoseSearch, EmptySubjectIsAnErrorNamingIt)
{
  auto search = cf::TemplatePoseSearch::New();
  search->SetTemplate(Potato(20));
  search->SetSubject(cf::TriangleMesh::New());
  search->SetSubjectName("empty.vtk");
  try
  {
    search->Compute();
    FAIL() << "no exception";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("empty.vtk"), std::string::npos) << e.GetDescription();
  }
}
