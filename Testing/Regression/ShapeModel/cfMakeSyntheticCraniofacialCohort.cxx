// Writes a small synthetic cohort for the ShapeModel CLI tests: one folder per subject with cranium.vtk,
// mandible.vtk and face.vtk drawn from a known linear Gaussian model (the ShapeModel test data), so the
// skull predicts the face. A defect can be planted to test the CLIs' bad-input handling.
//   cfMakeSyntheticCraniofacialCohort <folder> <subjects> [nan|mismatch|missing|distorted]
#include "cfMeshIO.h"
#include "cfShapeModelTestData.h"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <limits>
#include <string>

int
main(int argc, char * argv[])
{
  if (argc < 3)
  {
    std::cerr << "usage: " << argv[0] << " folder subjects [nan|mismatch|missing|distorted]" << std::endl;
    return 2;
  }
  namespace fs = std::filesystem;
  const fs::path    folder = argv[1];
  const int         n = std::stoi(argv[2]);
  const std::string defect = argc > 3 ? argv[3] : "";
  try
  {
    fs::remove_all(folder);
    fs::create_directories(folder);
    auto               representer = cf::test::MakeCraniofacialRepresenter(8);
    auto               truth = cf::test::MakeGaussianShapeModel(representer, 6, 0.05, 7);
    std::mt19937_64    generator(11);
    auto               samples = truth.DrawSamples(n, generator);
    const char * const names[] = { "cranium", "mandible", "face" };
    for (int i = 0; i < n; ++i)
    {
      const fs::path subject = folder / ("subject_" + std::to_string(100 + i).substr(1));
      fs::create_directories(subject);
      auto meshes = samples->GetSubjectMeshes(i);
      for (int s = 0; s < 3; ++s)
      {
        cf::TriangleMesh::Pointer mesh = meshes[s];
        const bool                last = i == n - 1;
        if (last && defect == "missing" && s == 2)
        {
          continue;
        }
        if (last && defect == "mismatch" && s == 0)
        {
          mesh = cf::test::MakeSpherePatch(5, 5, 80.0, Eigen::Vector3d::Zero(), -0.5, 1.4);
        }
        if (defect == "distorted" && s < 2)
        {
          // Same vertex count and triangles as the templates (which are sphere patches here, so a sphere
          // would be a plausible skull): a stretch that no similarity transform or mode explains.
          mesh->GetPoints().col(0) *= 2.5;
          mesh->GetPoints().col(2) *= 0.4;
        }
        const std::string file = (subject / (std::string(names[s]) + ".vtk")).string();
        if (last && defect == "nan" && s == 0)
        {
          // Our writer refuses NaNs, so the NaN is planted in the binary file: the first coordinate after the
          // POINTS line (big-endian double) becomes a quiet NaN.
          cf::WriteMesh(mesh, file);
          std::ifstream     in(file, std::ios::binary);
          std::stringstream bytes;
          bytes << in.rdbuf();
          in.close();
          std::string  content = bytes.str();
          const size_t first = content.find('\n', content.find("POINTS")) + 1;
          const char   nan[8] = { '\x7f', '\xf8', 0, 0, 0, 0, 0, 0 };
          content.replace(first, 8, nan, 8);
          std::ofstream(file, std::ios::binary) << content;
          continue;
        }
        cf::WriteMesh(mesh, file);
      }
    }
  }
  catch (const std::exception & e)
  {
    std::cerr << argv[0] << ": " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
