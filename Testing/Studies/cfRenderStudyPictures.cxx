// Pictures of a phantom study (cfPhantomStudy) for the demo report, rendered off screen with VTK:
//   loo_subjects.png  one row per left-out subject: fitted skull, true face, predicted face coloured by its error
//   mean_loo_error.png the mean leave-one-out error per vertex on the template face (paper Fig. 8), front and side
//   cfRenderStudyPictures <study folder> <output folder> [subjects (1-3)]
// Debian's VTK 9.1 renders through GLX: without a display run it under `xvfb-run -a`.
#include "cfTriangleMesh.h"

#include "cfMeshIO.h"
#include "cfOffscreenRendering.h"

#include <vtkScalarBarActor.h>

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace
{
namespace fs = std::filesystem;
using namespace cf::rendering;

constexpr double kErrorRange = 6.0; // mm: the colour scale of every error picture

std::string
SubjectName(int i)
{
  std::ostringstream s;
  s << "subject_" << std::setw(5) << std::setfill('0') << i;
  return s.str();
}

void
AddScalarBar(vtkRenderer * renderer, vtkLookupTable * lut, const std::string & title)
{
  auto bar = Ptr<vtkScalarBarActor>::New();
  bar->SetLookupTable(lut);
  bar->SetTitle(title.c_str());
  bar->SetNumberOfLabels(4);
  bar->SetWidth(0.12);
  bar->SetHeight(0.6);
  bar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  bar->GetPositionCoordinate()->SetValue(0.85, 0.2);
  bar->GetTitleTextProperty()->SetColor(0.1, 0.1, 0.1);
  bar->GetLabelTextProperty()->SetColor(0.1, 0.1, 0.1);
  renderer->AddViewProp(bar);
}
} // namespace

int
main(int argc, char * argv[])
{
  if (argc < 3)
  {
    std::cerr << "usage: cfRenderStudyPictures <study folder> <output folder> [subjects (1-3)]\n";
    return 2;
  }
  const fs::path study = argv[1], out = argv[2];
  const int      n = argc > 3 ? std::atoi(argv[3]) : 3;
  if (n < 1 || n > 3)
  {
    std::cerr << "cfRenderStudyPictures: subjects must be 1..3\n";
    return 2;
  }
  try
  {
    fs::create_directories(out);
    auto lut = ErrorLookupTable(kErrorRange);
    {
      const int tile = 330;
      auto      window = Ptr<vtkRenderWindow>::New();
      window->SetOffScreenRendering(1);
      window->SetSize(3 * tile, n * tile);
      window->SetMultiSamples(8);
      for (int k = 0; k < n; ++k)
      {
        const fs::path fit = study / "fits-landmarks" / SubjectName(k);
        const fs::path prediction = study / "predictions";
        const auto     cranium = cf::ReadMesh((fit / "cranium.vtk").string());
        const auto     mandible = cf::ReadMesh((fit / "mandible.vtk").string());
        const auto     truth = cf::ReadMesh((prediction / (SubjectName(k) + "_true_face.vtk")).string());
        const auto     predicted = cf::ReadMesh((prediction / (SubjectName(k) + "_predicted_face.vtk")).string());
        double         mean = 0.0;
        const auto &   e = predicted->GetPointData("Error");
        mean = e.mean();
        const double y0 = 1.0 - double(k + 1) / n, y1 = 1.0 - double(k) / n; // row 0 at the top
        for (int c = 0; c < 3; ++c)
        {
          auto renderer = Ptr<vtkRenderer>::New();
          renderer->SetViewport(c / 3.0, y0, (c + 1) / 3.0, y1);
          renderer->SetBackground(1.0, 1.0, 1.0);
          if (c == 0)
          {
            renderer->AddActor(MakeMeshActor(*cranium, 0.93, 0.90, 0.82));
            renderer->AddActor(MakeMeshActor(*mandible, 0.88, 0.84, 0.74));
            AddLabel(renderer, SubjectName(k) + ": fitted skull", 14);
          }
          else if (c == 1)
          {
            renderer->AddActor(MakeMeshActor(*truth, 0.87, 0.72, 0.62));
            AddLabel(renderer, "true face", 14);
          }
          else
          {
            renderer->AddActor(MakeMeshActor(*predicted, 0.87, 0.72, 0.62, "Error", lut));
            std::ostringstream label;
            label << "predicted (left out), mean error " << std::fixed << std::setprecision(1) << mean << " mm";
            AddLabel(renderer, label.str(), 14);
            AddScalarBar(renderer, lut, "mm");
          }
          PlaceCamera(renderer, 35.0, 135.0);
          window->AddRenderer(renderer);
        }
      }
      WritePNG(window, (out / "loo_subjects.png").string());
    }
    {
      const auto errorMesh = cf::ReadMesh((study / "mean_loo_error.vtk").string());
      auto       window = Ptr<vtkRenderWindow>::New();
      window->SetOffScreenRendering(1);
      window->SetSize(800, 420);
      window->SetMultiSamples(8);
      const double azimuth[2] = { 0.0, 75.0 };
      for (int c = 0; c < 2; ++c)
      {
        auto renderer = Ptr<vtkRenderer>::New();
        renderer->SetViewport(c / 2.0, 0.0, (c + 1) / 2.0, 1.0);
        renderer->SetBackground(1.0, 1.0, 1.0);
        renderer->AddActor(MakeMeshActor(*errorMesh, 0.8, 0.8, 0.8, "MeanError", lut));
        PlaceCamera(renderer, azimuth[c], 125.0);
        if (c == 0)
        {
          std::ostringstream label;
          label << "mean leave-one-out error (mean " << std::fixed << std::setprecision(2)
                << errorMesh->GetPointData("MeanError").mean() << " mm)";
          AddLabel(renderer, label.str(), 14);
        }
        else
        {
          AddScalarBar(renderer, lut, "mm");
        }
        window->AddRenderer(renderer);
      }
      WritePNG(window, (out / "mean_loo_error.png").string());
    }
  }
  catch (const std::exception & e)
  {
    std::cerr << "cfRenderStudyPictures: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
