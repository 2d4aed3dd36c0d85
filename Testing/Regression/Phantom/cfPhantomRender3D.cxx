// 3D pictures of phantom subjects for Documentation/Images (run by Documentation/Scripts/phantom/make_pictures.sh):
// the ground-truth skull (cranium + mandible) and skin of several subjects side by side, rendered with VTK
// off screen. Debian's VTK 9.1 renders through GLX, so without a display run it under `xvfb-run -a`.
//   cfPhantomRender3D <output folder> [seed] [number of subjects]
// On the real head (CRANIOFACE_PHANTOM_ANATOMY=real) the picture is phantom-3d-subjects-real.png.
#include "cfTriangleMesh.h"

#include "cfHeadAnatomy.h"

#include "cfHeadPhantomGroundTruth.h"
#include "cfOffscreenRendering.h"

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

using namespace cf::rendering;

int
main(int argc, char * argv[])
{
  if (argc < 2)
  {
    std::cerr << "usage: cfPhantomRender3D <output folder> [seed] [number of subjects]\n";
    return 2;
  }
  const std::string   dir = argv[1];
  const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1;
  const int           n = argc > 3 ? std::atoi(argv[3]) : 4;
  if (n < 1 || n > 8)
  {
    std::cerr << "cfPhantomRender3D: number of subjects must be 1..8\n";
    return 2;
  }
  const int tile = 360;
  auto      window = Ptr<vtkRenderWindow>::New();
  window->SetOffScreenRendering(1);
  window->SetSize(tile * n, 2 * tile);
  window->SetMultiSamples(8);

  for (int k = 0; k < n; ++k)
  {
    const cf::HeadPhantomSubject     subject(seed, static_cast<std::uint64_t>(k));
    const cf::HeadPhantomGroundTruth gt = cf::HeadPhantomGroundTruth::Compute(subject, true);
    std::cout << "subject " << k << (subject.IsMale() ? " (male)" : " (female)") << '\n';
    for (int row = 0; row < 2; ++row)
    {
      auto renderer = Ptr<vtkRenderer>::New();
      // Row 0 (top of the picture: VTK's viewport origin is the bottom left) shows the skin.
      renderer->SetViewport(double(k) / n, row == 0 ? 0.5 : 0.0, double(k + 1) / n, row == 0 ? 1.0 : 0.5);
      renderer->SetBackground(1.0, 1.0, 1.0);
      if (row == 0)
      {
        renderer->AddActor(MakeMeshActor(*gt.Skin, 0.87, 0.72, 0.62));
      }
      else
      {
        renderer->AddActor(MakeMeshActor(*gt.Cranium, 0.93, 0.90, 0.82));
        renderer->AddActor(MakeMeshActor(*gt.Mandible, 0.88, 0.84, 0.74));
      }
      PlaceCamera(renderer, 35.0);
      if (row == 0)
      {
        char covariates[64];
        std::snprintf(
          covariates, sizeof(covariates), ", %.0f y, BMI %.0f", subject.GetAge(), subject.GetBodyMassIndex());
        AddLabel(renderer,
                 "seed " + std::to_string(seed) + ", subject " + std::to_string(k) +
                   (subject.IsMale() ? ", male" : ", female") + covariates);
      }
      window->AddRenderer(renderer);
    }
  }
  const bool real = cf::HeadAnatomy::GetDefaultKind() == cf::HeadAnatomyKind::Real;
  WritePNG(window, dir + (real ? "/phantom-3d-subjects-real.png" : "/phantom-3d-subjects.png"));
  return 0;
}
