// Pictures of a model's first three modes for Documentation/ExploreShapeModel.md (run by make_mode_pictures.sh): one
// row per mode, mean − kσ, mean, mean + kσ, from the front and the side. For a skull-face model the bone is drawn
// opaque and the face translucent over it, and a second picture shows the skull's own modes with the face predicted
// for each (SkullFaceModes). A line-mesh model (statismo's hand contours) is drawn as its lines, seen along its
// flattest axis. Shapes come from the same library calls as ExploreShapeModel's outputs. The camera is placed from the
// mean's bounds, so any model's frame works. VTK renders through GLX on Debian: run under
// `xvfb-run -a` without a display.
//   cfShapeModelModesPictures <model.h5> <output.png> [<skull-modes output.png>] [k]
#include "cfFacePredictionCalibrationHDF5IO.h"
#include "cfOffscreenRendering.h"
#include "cfShapeModelModes.h"
#include "cfSkullFaceModes.h"

#include <vtkCamera.h>

#include <functional>
#include <iostream>
#include <sstream>
#include <string>

using namespace cf::rendering;

namespace
{
/** Frontal (LPS: the camera at −y) or lateral (from the subject's left, +x) view of the box `bounds`; a flat box
 * (a 2-D contour model) is seen along its thin axis in both. */
void
PlaceCameraOnBounds(vtkRenderer * renderer, const std::array<double, 6> & bounds, bool lateral)
{
  const double c[3] = { 0.5 * (bounds[0] + bounds[1]), 0.5 * (bounds[2] + bounds[3]), 0.5 * (bounds[4] + bounds[5]) };
  const double extent[3] = { bounds[1] - bounds[0], bounds[3] - bounds[2], bounds[5] - bounds[4] };
  const double size = std::max({ extent[0], extent[1], extent[2] });
  const int    thin = static_cast<int>(std::min_element(extent, extent + 3) - extent);
  const bool   flat = extent[thin] < 1e-3 * size;
  double       direction[3] = { lateral ? 1.0 : 0.0, lateral ? 0.0 : -1.0, 0.0 }, up[3] = { 0.0, 0.0, 1.0 };
  if (flat)
  {
    for (int a = 0; a < 3; ++a)
    {
      direction[a] = a == thin ? 1.0 : 0.0;
      up[a] = a == (thin + 2) % 3 ? 1.0 : 0.0;
    }
  }
  auto * camera = renderer->GetActiveCamera();
  camera->SetFocalPoint(c);
  camera->SetPosition(
    c[0] + 4.0 * size * direction[0], c[1] + 4.0 * size * direction[1], c[2] + 4.0 * size * direction[2]);
  camera->SetViewUp(up);
  camera->SetParallelProjection(true);
  camera->SetParallelScale(0.62 * size);
  renderer->ResetCameraClippingRange();
}

/** A line-mesh model's shape: its points with the model's 2-point cells. */
vtkSmartPointer<vtkActor>
MakeLineActor(const cf::TriangleMesh & points, const cf::LineCellArray & lines)
{
  vtkSmartPointer<vtkPolyData> poly = cf::LineMeshToPolyData(points, lines);
  auto                         mapper = Ptr<vtkPolyDataMapper>::New();
  mapper->SetInputData(poly);
  mapper->ScalarVisibilityOff();
  auto actor = Ptr<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(0.15, 0.25, 0.55);
  actor->GetProperty()->SetLineWidth(2.0);
  return actor;
}

std::string
Sigma(double k)
{
  std::ostringstream s;
  s << k;
  return s.str();
}

using ShapeFunction = std::function<void(vtkRenderer *, unsigned mode, double k)>;

/** Rows: modes 1–3; columns: −k, mean, +k, each from the front and from the side. */
void
RenderGrid(unsigned modes, double k, const std::array<double, 6> & bounds, const std::string & title,
           const ShapeFunction & draw, const std::string & file)
{
  const int tile = 155;
  auto      window = Ptr<vtkRenderWindow>::New();
  window->SetOffScreenRendering(1);
  window->SetSize(6 * tile, static_cast<int>(modes) * tile);
  window->SetMultiSamples(4);
  for (unsigned row = 0; row < modes; ++row)
  {
    for (int column = 0; column < 6; ++column)
    {
      const double side = column / 2 == 0 ? -k : column / 2 == 1 ? 0.0 : k;
      auto         renderer = Ptr<vtkRenderer>::New();
      const double top = 1.0 - row / static_cast<double>(modes);
      renderer->SetViewport(column / 6.0, top - 1.0 / modes, (column + 1) / 6.0, top);
      renderer->SetBackground(1.0, 1.0, 1.0);
      draw(renderer, row + 1, side);
      PlaceCameraOnBounds(renderer, bounds, column % 2 == 1);
      if (column % 2 == 0)
      {
        AddLabel(renderer,
                 title + " " + std::to_string(row + 1) + ": " +
                   (side == 0.0 ? std::string("mean") : (side < 0 ? "-" : "+") + Sigma(k) + " sd"),
                 11);
      }
      window->AddRenderer(renderer);
    }
  }
  WritePNG(window, file);
}
} // namespace

int
main(int argc, char * argv[])
{
  if (argc < 3)
  {
    std::cerr << "usage: cfShapeModelModesPictures <model.h5> <output.png> [<skull-modes output.png>] [k]\n";
    return 2;
  }
  try
  {
    const std::string                            modelFile = argv[1];
    std::optional<cf::FacePredictionCalibration> calibration;
    auto         model = cf::FacePredictionCalibrationHDF5IO::ReadAnyModel(modelFile, calibration);
    auto         modes = cf::ShapeModelModes::New();
    const double k = argc > 4 ? std::stod(argv[4]) : modes->GetStandardDeviations();
    modes->SetModel(model, modelFile);
    const unsigned           rows = std::min<unsigned>(3, static_cast<unsigned>(model->GetNumberOfModes()));
    const auto               bounds = modes->MakeMesh(model->GetMean())->GetBounds();
    const auto *             rep = model->GetRepresenter();
    const bool               skullFace = rep->GetSegmentIndex("face") >= 0 && rep->GetNumberOfSegments() > 1;
    std::vector<std::string> bones;
    for (const auto & s : rep->GetSegmentNames())
    {
      if (s != "face")
      {
        bones.push_back(s);
      }
    }
    const auto addSkull = [&](vtkRenderer * renderer, const cf::TriangleMesh & skull) {
      renderer->AddActor(MakeMeshActor(skull, 0.93, 0.90, 0.82));
    };
    const auto addFace = [&](vtkRenderer * renderer, const cf::TriangleMesh & face) {
      auto actor = MakeMeshActor(face, 0.87, 0.68, 0.58);
      actor->GetProperty()->SetOpacity(0.45);
      renderer->AddActor(actor);
    };
    RenderGrid(
      rows,
      k,
      bounds,
      "mode",
      [&](vtkRenderer * renderer, unsigned mode, double side) {
        const auto x = modes->GetModeShape(mode, side);
        if (rep->GetCellSize() == 2)
        {
          renderer->AddActor(MakeLineActor(*modes->MakeMesh(x), modes->MakeLines({})));
        }
        else if (skullFace)
        {
          addSkull(renderer, *modes->MakeMesh(x, bones));
          addFace(renderer, *modes->MakeMesh(x, { "face" }));
        }
        else
        {
          addSkull(renderer, *modes->MakeMesh(x));
        }
      },
      argv[2]);
    if (argc > 3 && skullFace)
    {
      auto skull = cf::SkullFaceModes::New();
      skull->SetModel(model, modelFile, calibration);
      RenderGrid(
        std::min(rows, skull->GetNumberOfSkullModes()),
        k,
        bounds,
        "skull mode",
        [&](vtkRenderer * renderer, unsigned mode, double side) {
          const auto x = skull->GetSkullModeShape(mode, side);
          addSkull(renderer, *modes->MakeMesh(x, skull->GetKnownSegments()));
          addFace(renderer, *skull->MakeFaceMesh(skull->PredictFace(x)));
        },
        argv[3]);
    }
  }
  catch (const std::exception & e)
  {
    std::cerr << "cfShapeModelModesPictures: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
