// 3D pictures of phantom subjects for Documentation/Images (run by Documentation/Scripts/phantom/make_pictures.sh):
// the ground-truth skull (cranium + mandible) and skin of several subjects side by side, rendered with VTK
// off screen. Debian's VTK 9.1 renders through GLX, so without a display run it under `xvfb-run -a`.
//   cfPhantomRender3D <output folder> [seed] [number of subjects]
#include "cfHeadPhantomGroundTruth.h"
#include "cfVTKMeshBridge.h"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCoordinate.h>
#include <vtkLight.h>
#include <vtkPNGWriter.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

namespace
{
template <typename T>
using Ptr = vtkSmartPointer<T>;

Ptr<vtkActor>
MakeActor(const cf::TriangleMesh & mesh, double r, double g, double b)
{
  auto normals = Ptr<vtkPolyDataNormals>::New();
  normals->SetInputData(cf::TriangleMeshToPolyData(mesh));
  normals->SplittingOff();
  // The meshes are oriented outward already; VTK's consistency pass would flip patches at the few
  // non-manifold edges and show them as dark specks.
  normals->ConsistencyOff();
  normals->AutoOrientNormalsOff();
  auto mapper = Ptr<vtkPolyDataMapper>::New();
  mapper->SetInputConnection(normals->GetOutputPort());
  mapper->ScalarVisibilityOff();
  auto actor = Ptr<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(r, g, b);
  actor->GetProperty()->SetSpecular(0.2);
  actor->GetProperty()->SetSpecularPower(20.0);
  return actor;
}

/** Three-quarter frontal view in LPS: the camera in front (-y) and to the subject's right (-x). */
void
PlaceCamera(vtkRenderer * renderer, double azimuthDegrees)
{
  auto * camera = renderer->GetActiveCamera();
  camera->SetFocalPoint(0.0, 0.0, 0.0);
  camera->SetPosition(0.0, -800.0, 0.0);
  camera->SetViewUp(0.0, 0.0, 1.0);
  camera->Azimuth(azimuthDegrees);
  camera->SetParallelProjection(true);
  camera->SetParallelScale(150.0);
  camera->SetFocalPoint(0.0, -10.0, -15.0);
  renderer->ResetCameraClippingRange();
}

void
Write(vtkRenderWindow * window, const std::string & file)
{
  window->Render();
  auto grab = Ptr<vtkWindowToImageFilter>::New();
  grab->SetInput(window);
  grab->ReadFrontBufferOff();
  grab->Update();
  auto png = Ptr<vtkPNGWriter>::New();
  png->SetInputConnection(grab->GetOutputPort());
  png->SetFileName(file.c_str());
  png->Write();
  std::cout << "wrote " << file << '\n';
}
} // namespace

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
        renderer->AddActor(MakeActor(*gt.Skin, 0.87, 0.72, 0.62));
      }
      else
      {
        renderer->AddActor(MakeActor(*gt.Cranium, 0.93, 0.90, 0.82));
        renderer->AddActor(MakeActor(*gt.Mandible, 0.88, 0.84, 0.74));
      }
      PlaceCamera(renderer, 35.0);
      if (row == 0)
      {
        auto label = Ptr<vtkTextActor>::New();
        label->SetInput(("seed " + std::to_string(seed) + ", subject " + std::to_string(k) +
                         (subject.IsMale() ? ", male" : ", female"))
                          .c_str());
        label->GetTextProperty()->SetColor(0.1, 0.1, 0.1);
        label->GetTextProperty()->SetFontSize(16);
        label->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
        label->GetPositionCoordinate()->SetValue(0.03, 0.93);
        renderer->AddViewProp(label);
      }
      window->AddRenderer(renderer);
    }
  }
  Write(window, dir + "/phantom-3d-subjects.png");
  return 0;
}
