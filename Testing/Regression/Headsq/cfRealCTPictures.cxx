// The pictures of a real CT's path to a predicted face (Documentation/YourOwnCT.md and the demo's report): the
// surfaces CraniofacialSurfaces extracted, the templates fitted without landmarks coloured by their distance to the
// surfaces, and the face predicted from the skull beside the CT's own skin, coloured by its distance to that skin
// where the scan covers the face. Prints the prediction's figures as `key = value` lines.
//   cfRealCTPictures <templates folder> <work folder> <output folder>
// The work folder holds cranium.vtk, mandible.vtk, skin.vtk (CraniofacialSurfaces), fitted_cranium.vtk,
// fitted_mandible.vtk, fitted_face.vtk (TemplateMeshRegistration, with Distance and Valid) and, optionally,
// predicted_face.vtk (ReconstructFace). The views are placed in the subject's anatomical frame, found from the
// fitted face against the face template, so any scanner frame gives a frontal picture. Off screen through GLX:
// without a display run it under `xvfb-run -a`.
#include "cfTriangleMesh.h"

#include "cfCraniofacialTemplates.h"
#include "cfMeshIO.h"
#include "cfOffscreenRendering.h"
#include "cfSampleStatistics.h"
#include "cfTriangleMeshPointLocator.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace cf::rendering;

namespace
{
using cf::test::Quantile;
/** The subject's anatomical frame in the scan: the rotation taking the template's (LPS) axes to the subject's and a
 * centre, from the valid vertices of a fitted template against the template. */
struct AnatomicalFrame
{
  Eigen::Matrix3d Rotation{ Eigen::Matrix3d::Identity() };
  Eigen::Vector3d Centre{ Eigen::Vector3d::Zero() };
};

AnatomicalFrame
FrameFromFit(const cf::TriangleMesh & templ, const cf::TriangleMesh & fitted)
{
  if (templ.GetNumberOfPoints() != fitted.GetNumberOfPoints())
  {
    throw std::runtime_error("the fitted face has " + std::to_string(fitted.GetNumberOfPoints()) +
                             " vertices, the face template " + std::to_string(templ.GetNumberOfPoints()));
  }
  std::vector<Eigen::Index> ids;
  const bool                hasValid = fitted.HasPointData("Valid");
  for (Eigen::Index i = 0; i < fitted.GetNumberOfPoints(); ++i)
  {
    if (!hasValid || fitted.GetPointData("Valid")(i, 0) > 0.5)
    {
      ids.push_back(i);
    }
  }
  if (ids.size() < 3)
  {
    throw std::runtime_error("the fitted face has fewer than 3 valid vertices");
  }
  Eigen::Matrix3Xd from(3, ids.size()), to(3, ids.size());
  for (size_t k = 0; k < ids.size(); ++k)
  {
    from.col(k) = templ.GetPoints().row(ids[k]).transpose();
    to.col(k) = fitted.GetPoints().row(ids[k]).transpose();
  }
  const Eigen::Matrix4d T = Eigen::umeyama(from, to, false);
  AnatomicalFrame       frame;
  frame.Rotation = T.topLeftCorner<3, 3>();
  frame.Centre = to.rowwise().mean();
  return frame;
}

/** A parallel view from in front of the subject (anatomical -y), turned by `azimuthDegrees` toward its left. */
void
PlaceAnatomicalCamera(vtkRenderer * renderer, const AnatomicalFrame & frame, double azimuthDegrees, double scale)
{
  const double          a = azimuthDegrees * 3.14159265358979323846 / 180.0;
  const Eigen::Vector3d front = frame.Rotation * Eigen::Vector3d(std::sin(a), -std::cos(a), 0.0);
  const Eigen::Vector3d up = frame.Rotation * Eigen::Vector3d(0.0, 0.0, 1.0);
  const Eigen::Vector3d eye = frame.Centre + 800.0 * front;
  auto *                camera = renderer->GetActiveCamera();
  camera->SetFocalPoint(frame.Centre.data());
  camera->SetPosition(eye.data());
  camera->SetViewUp(up.data());
  camera->SetParallelProjection(true);
  camera->SetParallelScale(scale);
  renderer->ResetCameraClippingRange();
}

/** `mesh` with its Distance array set above `maximum` where Valid is 0, so the lookup table shows those grey. */
cf::TriangleMesh::Pointer
GreyWhereInvalid(cf::TriangleMesh::Pointer mesh, double maximum)
{
  if (!mesh->HasPointData("Distance") || !mesh->HasPointData("Valid"))
  {
    throw std::runtime_error("a fitted mesh without Distance/Valid arrays (not written by a template fit)");
  }
  auto         distance = mesh->GetPointData("Distance");
  const auto & valid = mesh->GetPointData("Valid");
  for (Eigen::Index i = 0; i < distance.rows(); ++i)
  {
    if (valid(i, 0) < 0.5)
    {
      distance(i, 0) = 10.0 * maximum;
    }
  }
  mesh->SetPointData("Distance", distance);
  return mesh;
}

Ptr<vtkLookupTable>
DistanceLookupTable(double maximum)
{
  auto lut = ErrorLookupTable(maximum);
  lut->SetUseAboveRangeColor(true);
  lut->SetAboveRangeColor(0.6, 0.6, 0.6, 1.0);
  return lut;
}

void
AddScalarBar(vtkRenderer * renderer, vtkLookupTable * lut, const char * title, const char * aboveRange = nullptr)
{
  auto bar = Ptr<vtkScalarBarActor>::New();
  bar->SetLookupTable(lut);
  bar->SetTitle(title);
  bar->SetNumberOfLabels(6);
  bar->SetWidth(0.08);
  bar->SetHeight(0.5);
  bar->GetLabelTextProperty()->SetColor(0.1, 0.1, 0.1);
  bar->GetTitleTextProperty()->SetColor(0.1, 0.1, 0.1);
  if (aboveRange)
  {
    bar->SetDrawAboveRangeSwatch(true);
    bar->SetAboveRangeAnnotation(aboveRange);
  }
  renderer->AddViewProp(bar);
}

/** One row of tiles, each a list of actors with a label, all seen from the same anatomical view. */
struct Tile
{
  std::vector<Ptr<vtkProp>> Props;
  std::string               Label;
  vtkLookupTable *          Bar{ nullptr }; ///< a scalar bar of this table, if set
};

void
RenderTiles(const std::vector<Tile> & tiles, const AnatomicalFrame & frame, double azimuth, double scale,
            const std::string & file)
{
  const int tile = 420;
  auto      window = Ptr<vtkRenderWindow>::New();
  window->SetOffScreenRendering(1);
  window->SetSize(static_cast<int>(tiles.size()) * tile, tile);
  window->SetMultiSamples(8);
  for (size_t k = 0; k < tiles.size(); ++k)
  {
    auto renderer = Ptr<vtkRenderer>::New();
    renderer->SetViewport(static_cast<double>(k) / tiles.size(), 0.0, static_cast<double>(k + 1) / tiles.size(), 1.0);
    renderer->SetBackground(1.0, 1.0, 1.0);
    for (const auto & p : tiles[k].Props)
    {
      renderer->AddViewProp(p);
    }
    AddLabel(renderer, tiles[k].Label, 15);
    if (tiles[k].Bar)
    {
      AddScalarBar(renderer, tiles[k].Bar, "mm", "no surface");
    }
    PlaceAnatomicalCamera(renderer, frame, azimuth, scale);
    window->AddRenderer(renderer);
  }
  WritePNG(window, file);
}


/** The predicted face's distance to the CT's skin at the vertices the scan covers, in a Distance array (Valid: 0
 * where not covered). Covered: the closest point on the fitted face template lies on a triangle of valid vertices,
 * where that fit found skin. Prints the figures. */
cf::TriangleMesh::Pointer
CompareWithSkin(cf::TriangleMesh::Pointer predicted, const cf::TriangleMesh & skin, const cf::TriangleMesh & fittedFace)
{
  auto onSkin = cf::TriangleMeshPointLocator::New();
  onSkin->Build(skin);
  auto onFit = cf::TriangleMeshPointLocator::New();
  onFit->Build(fittedFace);
  std::vector<cf::TriangleMeshPointLocator::Result> toSkin, toFit;
  onSkin->FindClosestPoints(predicted->GetPoints(), toSkin);
  onFit->FindClosestPoints(predicted->GetPoints(), toFit);
  const auto &                    valid = fittedFace.GetPointData("Valid");
  const auto &                    triangles = fittedFace.GetTriangles();
  cf::TriangleMesh::DataArrayType distance(predicted->GetNumberOfPoints(), 1);
  cf::TriangleMesh::DataArrayType covered(predicted->GetNumberOfPoints(), 1);
  std::vector<double>             d;
  for (Eigen::Index i = 0; i < predicted->GetNumberOfPoints(); ++i)
  {
    const auto t = toFit[static_cast<size_t>(i)].Triangle;
    bool       in = t >= 0;
    for (int c = 0; in && c < 3; ++c)
    {
      in = valid(triangles(t, c), 0) > 0.5;
    }
    distance(i, 0) = std::sqrt(toSkin[static_cast<size_t>(i)].SquaredDistance);
    covered(i, 0) = in ? 1.0 : 0.0;
    if (in)
    {
      d.push_back(distance(i, 0));
    }
  }
  double mean = 0.0;
  for (double x : d)
  {
    mean += x;
  }
  mean = d.empty() ? 0.0 : mean / static_cast<double>(d.size());
  std::cout << std::fixed << std::setprecision(2) << "predictedToSkinMean = " << mean << '\n'
            << "predictedToSkinMedian = " << Quantile(d, 0.5) << '\n'
            << "predictedToSkinP90 = " << Quantile(d, 0.9) << '\n'
            << "predictedToSkinP99 = " << Quantile(d, 0.99) << '\n'
            << "comparedVertices = " << d.size() << '\n'
            << "faceVertices = " << predicted->GetNumberOfPoints() << '\n'
            << std::defaultfloat;
  predicted->SetPointData("Distance", distance);
  predicted->SetPointData("Valid", covered);
  return predicted;
}
} // namespace

int
main(int argc, char * argv[])
{
  if (argc != 4)
  {
    std::cerr << "usage: cfRealCTPictures <templates folder> <work folder> <output folder>\n";
    return 2;
  }
  try
  {
    const auto     templates = cf::CraniofacialTemplates::Read(argv[1]);
    const fs::path work(argv[2]), out(argv[3]);
    fs::create_directories(out);
    auto         read = [&](const char * name) { return cf::ReadMesh((work / name).string()); };
    const auto   cranium = read("cranium.vtk");
    const auto   skin = read("skin.vtk");
    const auto   fittedFace = read("fitted_face.vtk");
    const auto   frame = FrameFromFit(*templates.GetMesh(cf::CraniofacialPart::Face), *fittedFace);
    const bool   hasMandible = fs::exists(work / "mandible.vtk");
    const double azimuth = 30.0, scale = 125.0, maximum = 5.0;
    const double ivory[3] = { 0.93, 0.90, 0.80 }, jaw[3] = { 0.72, 0.80, 0.93 }, flesh[3] = { 0.87, 0.72, 0.62 };

    // 1. The surfaces.
    Tile bone{ { MakeMeshActor(*cranium, ivory[0], ivory[1], ivory[2]) }, "bone: cranium" };
    if (hasMandible)
    {
      bone.Props.push_back(MakeMeshActor(*read("mandible.vtk"), jaw[0], jaw[1], jaw[2]));
      bone.Label = "bone: cranium and mandible (blue)";
    }
    RenderTiles({ bone, { { MakeMeshActor(*skin, flesh[0], flesh[1], flesh[2]) }, "skin" } },
                frame,
                azimuth,
                scale,
                (out / "surfaces.png").string());

    // 2. The fits, coloured by distance to the surfaces (grey: flagged, no surface there).
    auto lut = DistanceLookupTable(maximum);
    Tile fittedBone{ { MakeMeshActor(
                       *GreyWhereInvalid(read("fitted_cranium.vtk"), maximum), 1, 1, 1, "Distance", lut) },
                     "fitted cranium" };
    if (fs::exists(work / "fitted_mandible.vtk"))
    {
      fittedBone.Props.push_back(
        MakeMeshActor(*GreyWhereInvalid(read("fitted_mandible.vtk"), maximum), 1, 1, 1, "Distance", lut));
      fittedBone.Label = "fitted cranium and mandible";
    }
    auto fittedFaceShown = read("fitted_face.vtk");
    Tile face{ { MakeMeshActor(*GreyWhereInvalid(fittedFaceShown, maximum), 1, 1, 1, "Distance", lut) },
               "fitted face template" };
    face.Bar = lut;
    RenderTiles({ fittedBone, face }, frame, azimuth, scale, (out / "fits.png").string());

    // 3. The prediction beside the CT's skin.
    if (fs::exists(work / "predicted_face.vtk"))
    {
      auto predicted = GreyWhereInvalid(CompareWithSkin(read("predicted_face.vtk"), *skin, *fittedFace), maximum);
      Tile truth{ { MakeMeshActor(*skin, flesh[0], flesh[1], flesh[2]) }, "the CT's skin" };
      Tile prediction{ { MakeMeshActor(*read("predicted_face.vtk"), flesh[0], flesh[1], flesh[2]) },
                       "face predicted from the skull" };
      Tile error{ { MakeMeshActor(*predicted, 1, 1, 1, "Distance", lut) }, "prediction: distance to the skin", lut };
      RenderTiles({ truth, prediction, error }, frame, 0.0, scale, (out / "prediction.png").string());
    }
  }
  catch (const std::exception & e)
  {
    std::cerr << "cfRealCTPictures: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
