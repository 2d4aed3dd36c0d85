#ifndef cfRegistrationTestData_h
#define cfRegistrationTestData_h

// Inputs of the TemplateMeshRegistration regression tests, written by cfRegistrationTestData (the fixture of the
// Slicer-style run) and by the GoogleTest program itself. A small closed template and a subject made by a known
// smooth deformation Phi of a finer version of the same shape: Phi(template vertex) is where a perfect fit puts it,
// which makes correspondence, not only surface distance, checkable.
#include "cfLandmarkIO.h"
#include "cfMeshIO.h"
#include "cfVTKMeshBridge.h"

#include <vtkCubeSource.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataWriter.h>
#include <vtkSphereSource.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

namespace cf
{
namespace regtest
{
inline TriangleMesh::Pointer
Ellipsoid(int resolution)
{
  auto sphere = vtkSmartPointer<vtkSphereSource>::New();
  sphere->SetRadius(1.0);
  sphere->SetThetaResolution(resolution);
  sphere->SetPhiResolution(resolution);
  sphere->Update();
  auto   mesh = PolyDataToTriangleMesh(sphere->GetOutput());
  auto & p = mesh->GetPoints();
  for (Eigen::Index i = 0; i < p.rows(); ++i)
  {
    p.row(i) = Eigen::RowVector3d(45 * p(i, 0), 38 * p(i, 1), 32 * p(i, 2));
  }
  mesh->Modified();
  return mesh;
}

/** The known deformation: a similarity (5° about z, scale 1.06, shift) of a smoothly bumped shape. Bumps up to
 * about 3 mm, so the octree levels have real work after the similarity start. */
inline Eigen::RowVector3d
Phi(const Eigen::RowVector3d & x)
{
  const Eigen::RowVector3d n(x[0] / 45, x[1] / 38, x[2] / 32);
  const double             bump = 3.0 * std::sin(2.0 * n[0] + 0.5) * std::cos(1.5 * n[1]) + 2.0 * std::sin(2.5 * n[2]);
  const Eigen::RowVector3d b = x + bump * n.normalized();
  const double             a = 5.0 * 3.14159265358979 / 180.0, s = 1.06;
  return Eigen::RowVector3d(s * (std::cos(a) * b[0] - std::sin(a) * b[1]) + 4.0,
                            s * (std::sin(a) * b[0] + std::cos(a) * b[1]) - 3.0,
                            s * b[2] + 2.0);
}

/** ≈1.2k-vertex template. */
inline TriangleMesh::Pointer
MakeTemplate()
{
  return Ellipsoid(34);
}

/** ≈14k-vertex subject: Phi of a finer ellipsoid. */
inline TriangleMesh::Pointer
MakeSubject()
{
  auto   mesh = Ellipsoid(120);
  auto & p = mesh->GetPoints();
  for (Eigen::Index i = 0; i < p.rows(); ++i)
  {
    p.row(i) = Phi(p.row(i));
  }
  mesh->Modified();
  return mesh;
}

/** Template vertices carrying the landmarks L0..L5: the six extremal points of the axes. */
inline LandmarkSet
TemplateLandmarks(const TriangleMesh & templ, bool deformed, const std::string & prefix = "L")
{
  LandmarkSet  set;
  const auto & p = templ.GetPoints();
  for (int axis = 0; axis < 3; ++axis)
  {
    Eigen::Index lo = 0, hi = 0;
    p.col(axis).minCoeff(&lo);
    p.col(axis).maxCoeff(&hi);
    for (const Eigen::Index v : { lo, hi })
    {
      const Eigen::RowVector3d q = deformed ? Phi(p.row(v)) : Eigen::RowVector3d(p.row(v));
      set.Add(prefix + std::to_string(set.Size()), { q[0], q[1], q[2] });
    }
  }
  return set;
}

inline void
WriteLegacyVTK(vtkPolyData * poly, const std::string & path)
{
  auto writer = vtkSmartPointer<vtkPolyDataWriter>::New();
  writer->SetInputData(poly);
  writer->SetFileName(path.c_str());
  writer->SetFileVersion(42);
  writer->SetFileTypeToBinary();
  writer->Write();
}

/** Writes every input of the tests into `dir`:
 *   template.vtk, template.mrk.json, subject.vtp, subject.fcsv (RAS, as old Slicer files), other.mrk.json
 *   (labels X0..X5: none matches), empty.vtk (no points), quads.vtk (a cube of quadrilaterals), nan.vtk (a
 *   subject with one NaN coordinate), far.vtp (the subject moved 1000 mm away). */
inline void
WriteRegistrationTestData(const std::filesystem::path & dir)
{
  std::filesystem::create_directories(dir);
  const auto templ = MakeTemplate();
  const auto subject = MakeSubject();
  WriteMesh(templ, (dir / "template.vtk").string());
  WriteMesh(subject, (dir / "subject.vtp").string());
  WriteLandmarks(TemplateLandmarks(*templ, false), (dir / "template.mrk.json").string());
  WriteLandmarks(TemplateLandmarks(*templ, true), (dir / "subject.fcsv").string(), CoordinateSystem::RAS);
  WriteLandmarks(TemplateLandmarks(*templ, true, "X"), (dir / "other.mrk.json").string());

  std::ofstream((dir / "empty.vtk").string()) << "# vtk DataFile Version 4.2\nempty\nASCII\nDATASET POLYDATA\n"
                                                 "POINTS 0 float\n";
  auto cube = vtkSmartPointer<vtkCubeSource>::New();
  cube->SetXLength(60);
  cube->SetYLength(60);
  cube->SetZLength(60);
  cube->Update();
  WriteLegacyVTK(cube->GetOutput(), (dir / "quads.vtk").string());

  auto nan = TriangleMeshToPolyData(*subject);
  nan->GetPoints()->SetPoint(5, std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0);
  WriteLegacyVTK(nan, (dir / "nan.vtk").string());

  auto far = TriangleMesh::New();
  far->DeepCopy(subject);
  far->GetPoints().col(0).array() += 1000.0;
  WriteMesh(far, (dir / "far.vtp").string());
}
} // namespace regtest
} // namespace cf

#endif
