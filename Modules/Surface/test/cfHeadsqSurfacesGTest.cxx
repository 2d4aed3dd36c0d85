// ITK's reader pulls in ITK's bundled Eigen, which must come before the system Eigen of cfTriangleMesh.h.
#include "itkImageFileReader.h"

#include "cfCraniofacialSurfacesFilter.h"
#include "cfMeshMeasures.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

// Real data: VTK's quarter-resolution head CT (64×64×93, 3.2×3.2×1.5 mm, uncalibrated uint16).
TEST(HeadsqSurfaces, AutomaticThresholdsGiveSkinAndBoneInsideTheHead)
{
  const std::string dir = CRANIOFACE_DATA_DIR;
  const std::string path = dir + "/headsq/headsq.nhdr";
  if (dir.empty() || !std::ifstream(path).good())
  {
    GTEST_SKIP() << "headsq not available (CRANIOFACE_DATA_DIR='" << dir << "')";
  }
  using ImageType = itk::Image<unsigned short, 3>;
  auto reader = itk::ImageFileReader<ImageType>::New();
  reader->SetFileName(path);
  auto f = cf::CraniofacialSurfacesFilter<ImageType>::New();
  f->SetInput(reader->GetOutput());
  f->Update();
  std::cout << "headsq: Otsu " << f->GetUsedOtsu() << ", skin threshold " << f->GetChosenSkinThreshold()
            << ", bone threshold " << f->GetChosenBoneThreshold() << ", mandible: "
            << cf::MandibleSeparationImageFilter<ImageType>::SeparationTypeName(f->GetSeparationMethod()) << '\n';
  const char * names[3] = { "cranium", "mandible", "skin" };
  for (unsigned i = 0; i < 3; ++i)
  {
    const auto * m = f->GetOutput(i);
    const auto   b = m->GetBounds();
    std::cout << "  " << names[i] << ": " << m->GetNumberOfPoints() << " vertices, bounds [" << b[0] << ", " << b[1]
              << "] [" << b[2] << ", " << b[3] << "] [" << b[4] << ", " << b[5] << "]\n";
  }
  EXPECT_TRUE(f->GetUsedOtsu());
  // The documented tissue values of headsq: air ≈ 0, skin ≈ 500, bone ≈ 1150.
  EXPECT_GT(f->GetChosenSkinThreshold(), 200.0);
  EXPECT_LT(f->GetChosenSkinThreshold(), 700.0);
  EXPECT_GT(f->GetChosenBoneThreshold(), 800.0);
  EXPECT_LT(f->GetChosenBoneThreshold(), 1500.0);
  EXPECT_NEAR(f->GetChosenSkinThreshold(), 590.0, 60.0) << "peak calibration: -500 HU";
  EXPECT_NEAR(f->GetChosenBoneThreshold(), 1370.0, 100.0) << "peak calibration: 300 HU";
  const auto skin = f->GetSkinOutput()->GetBounds();
  const auto cranium = f->GetCraniumOutput()->GetBounds();
  // Bone lies inside the skin (within a voxel).
  for (int a = 0; a < 3; ++a)
  {
    EXPECT_GE(cranium[2 * a], skin[2 * a] - 3.2) << "axis " << a;
    EXPECT_LE(cranium[2 * a + 1], skin[2 * a + 1] + 3.2) << "axis " << a;
  }
  EXPECT_GT(f->GetSkinOutput()->GetNumberOfPoints(), 5000);
  EXPECT_GT(f->GetCraniumOutput()->GetNumberOfPoints(), 5000);
}
