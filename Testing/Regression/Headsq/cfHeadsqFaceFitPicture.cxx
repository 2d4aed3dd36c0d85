// The picture of Documentation/HeadsqFaceFit.md: headsq's skin beside the fitted face template coloured by its
// distance to the skin (grey: vertices flagged invalid, i.e. without skin in the scan). Off screen through GLX,
// so without a display run it under `xvfb-run -a`.
//   cfHeadsqFaceFitPicture <skin mesh> <fitted face mesh with Distance and Valid> <output.png>
#include "cfTriangleMesh.h"

#include "cfMeshIO.h"
#include "cfOffscreenRendering.h"

#include <iostream>
#include <string>

using namespace cf::rendering;

namespace
{
/** Frontal view of headsq: the nominal header puts the head's top at z = 0 and its chin at z ≈ 140 (LPS z
 * grows toward the feet), so the picture's up is -z. */
void
PlaceHeadsqCamera(vtkRenderer * renderer)
{
  auto * camera = renderer->GetActiveCamera();
  camera->SetFocalPoint(98.0, 40.0, 75.0);
  camera->SetPosition(98.0, -800.0, 75.0);
  camera->SetViewUp(0.0, 0.0, -1.0);
  camera->SetParallelProjection(true);
  camera->SetParallelScale(85.0);
  renderer->ResetCameraClippingRange();
}
} // namespace

int
main(int argc, char * argv[])
{
  if (argc != 4)
  {
    std::cerr << "usage: cfHeadsqFaceFitPicture <skin mesh> <fitted face mesh> <output.png>\n";
    return 2;
  }
  try
  {
    const auto skin = cf::ReadMesh(argv[1]);
    auto       fitted = cf::ReadMesh(argv[2]);
    if (!fitted->HasPointData("Distance") || !fitted->HasPointData("Valid"))
    {
      std::cerr << "cfHeadsqFaceFitPicture: " << argv[2] << ": no Distance/Valid arrays (not a fitted mesh)\n";
      return 1;
    }
    const double maximum = 5.0;
    auto         distance = fitted->GetPointData("Distance");
    const auto & valid = fitted->GetPointData("Valid");
    for (Eigen::Index i = 0; i < distance.rows(); ++i)
    {
      if (valid(i, 0) < 0.5)
      {
        distance(i, 0) = 10.0 * maximum; // above the range: the lookup table's grey
      }
    }
    fitted->SetPointData("Distance", distance);
    auto lut = ErrorLookupTable(maximum);
    lut->SetUseAboveRangeColor(true);
    lut->SetAboveRangeColor(0.6, 0.6, 0.6, 1.0);

    const int tile = 400;
    auto      window = Ptr<vtkRenderWindow>::New();
    window->SetOffScreenRendering(1);
    window->SetSize(2 * tile, tile);
    window->SetMultiSamples(8);
    for (int k = 0; k < 2; ++k)
    {
      auto renderer = Ptr<vtkRenderer>::New();
      renderer->SetViewport(0.5 * k, 0.0, 0.5 * (k + 1), 1.0);
      renderer->SetBackground(1.0, 1.0, 1.0);
      if (k == 0)
      {
        renderer->AddActor(MakeMeshActor(*skin, 0.87, 0.72, 0.62));
        AddLabel(renderer, "headsq skin (automatic threshold)");
      }
      else
      {
        renderer->AddActor(MakeMeshActor(*fitted, 1.0, 1.0, 1.0, "Distance", lut));
        auto bar = Ptr<vtkScalarBarActor>::New();
        bar->SetLookupTable(lut);
        bar->SetTitle("mm");
        bar->SetNumberOfLabels(6);
        bar->SetWidth(0.08);
        bar->SetHeight(0.5);
        bar->GetLabelTextProperty()->SetColor(0.1, 0.1, 0.1);
        bar->GetTitleTextProperty()->SetColor(0.1, 0.1, 0.1);
        bar->SetDrawAboveRangeSwatch(true);
        bar->SetAboveRangeAnnotation("invalid");
        renderer->AddViewProp(bar);
        AddLabel(renderer, "fitted face template: distance to the skin");
      }
      PlaceHeadsqCamera(renderer);
      window->AddRenderer(renderer);
    }
    WritePNG(window, argv[3]);
  }
  catch (const std::exception & e)
  {
    std::cerr << "cfHeadsqFaceFitPicture: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
