// The surfaces a HeadPhantom cohort's CTs give the fitting pipeline, against the phantom's truth: issue 13's
// "mandible split agrees with the truth" and "skin within 1 mm of the true skin (no head-rest left)".
//
//   cfEvaluateCohortSurfaces <HeadPhantom cohort folder> <templates folder> <output.csv> [skin threshold, -400]
//
// For each subject_* folder (ct.nrrd, cranium.vtk, mandible.vtk, skin.vtk, subject.json; meshes in the volume's
// frame): CraniofacialTemplateFittingFilter with the defaults, then
//  - the mandible the fits used (the image's, or the closed-bite split's): mean distance of its vertices to the true
//    mandible, and how many of its vertices lie on the true cranium and not on the true mandible (within 0.5 mm of
//    one, farther than 1.5 mm from the other), and the same for the cranium's vertices on the true mandible (bone
//    on the wrong side of the split; contact vertices at the occlusal surfaces count a handful);
//  - the skin: distance of its vertices to the true skin, mean, p99, p99.9 and maximum, over the vertices above the
//    anatomical plane z = -30 mm (the truth's skin ends above the neck, the scan's goes on).
// Writes one CSV row per subject and prints a summary by closed bite / fillings (subject.json's scanningConditions).
#include "cfTriangleMesh.h" // first: the system Eigen before any ITK header

#include "cfCraniofacialTemplateFittingFilter.h"
#include "cfImageIO.h"
#include "cfMeshIO.h"
#include "cfSampleStatistics.h"
#include "cfTriangleMeshPointLocator.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>

namespace
{
using cf::test::Mean;
using cf::test::Quantile;
namespace fs = std::filesystem;
using ImageType = itk::Image<short, 3>;

std::vector<double>
Distances(const cf::TriangleMesh::PointArrayType & points, const cf::TriangleMesh & to)
{
  auto locator = cf::TriangleMeshPointLocator::New();
  locator->Build(to);
  std::vector<cf::TriangleMeshPointLocator::Result> r;
  locator->FindClosestPoints(points, r);
  std::vector<double> d(r.size());
  std::transform(r.begin(), r.end(), d.begin(), [](const auto & x) { return std::sqrt(x.SquaredDistance); });
  return d;
}


/** Vertices of `mesh` within 0.5 mm of `near` and farther than 1.5 mm from `far`. */
long
OnTheWrongSide(const cf::TriangleMesh & mesh, const cf::TriangleMesh & near, const cf::TriangleMesh & far)
{
  const auto a = Distances(mesh.GetPoints(), near), b = Distances(mesh.GetPoints(), far);
  long       n = 0;
  for (size_t i = 0; i < a.size(); ++i)
    n += a[i] < 0.5 && b[i] > 1.5;
  return n;
}
} // namespace

int
main(int argc, char * argv[])
{
  if (argc < 4 || argc > 5)
  {
    std::cerr << "usage: cfEvaluateCohortSurfaces <cohort folder> <templates folder> <output.csv> [skin threshold]\n";
    return 2;
  }
  try
  {
    const auto            templates = cf::CraniofacialTemplates::Read(argv[2]);
    const double          skinThreshold = argc == 5 ? std::stod(argv[4]) : -400.0;
    std::vector<fs::path> subjects;
    for (const auto & e : fs::directory_iterator(argv[1]))
      if (e.is_directory() && e.path().filename().string().rfind("subject_", 0) == 0)
        subjects.push_back(e.path());
    std::sort(subjects.begin(), subjects.end());
    std::ofstream csv(argv[3]);
    csv << "subject,closed_bite,fillings,split_by_templates,jaw_to_true_mandible_mean,jaw_vertices_on_cranium,"
           "cranium_vertices_on_mandible,skin_mean,skin_p99,skin_p999,skin_max\n";
    std::map<std::string, std::vector<std::vector<double>>> groups;
    for (const auto & dir : subjects)
    {
      std::ifstream  in(dir / "subject.json");
      nlohmann::json j;
      in >> j;
      const auto &    sc = j.at("scanningConditions");
      const bool      closed = sc.at("closedBite").get<bool>(), fillings = sc.at("fillings").get<bool>();
      Eigen::Matrix3d R;
      Eigen::Vector3d t;
      for (int r = 0; r < 3; ++r)
      {
        for (int c = 0; c < 3; ++c)
          R(r, c) = sc.at("anatomicalToScanner")[r][c].get<double>();
        t[r] = sc.at("anatomicalToScanner")[r][3].get<double>();
      }
      auto fitter = cf::CraniofacialTemplateFittingFilter<ImageType>::New();
      fitter->SetInput(cf::ReadImage<ImageType>((dir / "ct.nrrd").string()));
      fitter->SetInputName((dir / "ct.nrrd").string());
      fitter->SetTemplates(templates);
      fitter->GetSurfacesFilter()->SetSkinThreshold(skinThreshold);
      fitter->Update();
      const bool split = fitter->GetMandibleSplitByTemplates();
      // The surfaces the fits used: the image's or the closed-bite split's, the jaw possibly found among other bone.
      const cf::TriangleMesh & jaw = *fitter->GetRegistrationFilter(cf::CraniofacialPart::Mandible)->GetFixedMesh();
      const cf::TriangleMesh & cranium = *fitter->GetRegistrationFilter(cf::CraniofacialPart::Cranium)->GetFixedMesh();
      auto *                   surfaces = fitter->GetSurfacesFilter();
      const auto               trueMandible = cf::ReadMesh((dir / "mandible.vtk").string());
      const auto               trueCranium = cf::ReadMesh((dir / "cranium.vtk").string());
      const auto               trueSkin = cf::ReadMesh((dir / "skin.vtk").string());
      const double             jawMean = Mean(Distances(jaw.GetPoints(), *trueMandible));
      const long               jawWrong = OnTheWrongSide(jaw, *trueCranium, *trueMandible);
      const long               craniumWrong = OnTheWrongSide(cranium, *trueMandible, *trueCranium);
      const auto &             skin = *surfaces->GetSkinOutput();
      cf::TriangleMesh::PointArrayType above(skin.GetNumberOfPoints(), 3);
      Eigen::Index                     n = 0;
      for (Eigen::Index i = 0; i < skin.GetNumberOfPoints(); ++i)
      {
        const Eigen::Vector3d p = skin.GetPoints().row(i).transpose();
        if ((R.transpose() * (p - t)).z() > -30.0)
          above.row(n++) = p.transpose();
      }
      above.conservativeResize(n, 3);
      const auto                skinDistance = Distances(above, *trueSkin);
      const std::vector<double> row{ jawMean,
                                     static_cast<double>(jawWrong),
                                     static_cast<double>(craniumWrong),
                                     Mean(skinDistance),
                                     Quantile(skinDistance, 0.99),
                                     Quantile(skinDistance, 0.999),
                                     skinDistance.empty()
                                       ? 0.0
                                       : *std::max_element(skinDistance.begin(), skinDistance.end()) };
      csv << dir.filename().string() << "," << closed << "," << fillings << "," << split;
      for (double x : row)
        csv << "," << x;
      csv << "\n";
      std::cout << dir.filename().string() << (closed ? " closed" : " open") << (fillings ? "+fillings" : "")
                << ": jaw " << std::fixed << std::setprecision(2) << jawMean << " mm from the true mandible, "
                << jawWrong << " / " << craniumWrong << " vertices on the wrong side; skin p99.9 " << row[5] << " mm\n"
                << std::defaultfloat;
      groups[std::string(closed ? "closed" : "open") + (fillings ? "+fillings" : "")].push_back(row);
      groups["all"].push_back(row);
    }
    std::cout
      << "\n| group | n | jaw → true mandible (mm) | jaw / cranium vertices on the wrong side (max) | skin mean | "
         "p99 | p99.9 (max over subjects) |\n|---|---|---|---|---|---|---|\n"
      << std::fixed << std::setprecision(2);
    for (const auto & [name, rows] : groups)
    {
      auto column = [&rows](size_t c) {
        std::vector<double> v;
        for (const auto & r : rows)
          v.push_back(r[c]);
        return v;
      };
      const auto w1 = column(1), w2 = column(2), p999 = column(5);
      std::cout << "| " << name << " | " << rows.size() << " | " << Mean(column(0)) << " | "
                << *std::max_element(w1.begin(), w1.end()) << " / " << *std::max_element(w2.begin(), w2.end()) << " | "
                << Mean(column(3)) << " | " << Mean(column(4)) << " | " << Mean(p999) << " ("
                << *std::max_element(p999.begin(), p999.end()) << ") |\n";
    }
  }
  catch (const std::exception & e)
  {
    std::cerr << "cfEvaluateCohortSurfaces: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
