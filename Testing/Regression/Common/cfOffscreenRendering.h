#ifndef cfOffscreenRendering_h
#define cfOffscreenRendering_h
// Off-screen VTK rendering shared by the picture programs (Testing/Regression/Phantom/cfPhantomRender3D,
// Testing/Studies/cfRenderStudyPictures): shaded mesh actors, optionally colour-mapped by a point array, a
// three-quarter frontal camera in LPS, and PNG output. Debian's VTK 9.1 renders through GLX: without a display run
// the programs under `xvfb-run -a`.
#include "cfTriangleMesh.h"
#include "cfVTKMeshBridge.h"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkDoubleArray.h>
#include <vtkLookupTable.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>

#include <iostream>
#include <string>

namespace cf
{
namespace rendering
{
template <typename T>
using Ptr = vtkSmartPointer<T>;

/** A blue (0) → white → red (maximum) lookup table for error maps in mm. */
inline Ptr<vtkLookupTable>
ErrorLookupTable(double maximum)
{
  auto lut = Ptr<vtkLookupTable>::New();
  lut->SetNumberOfTableValues(256);
  lut->SetRange(0.0, maximum);
  for (int i = 0; i < 256; ++i)
  {
    const double t = i / 255.0;
    const double r = t < 0.5 ? 2 * t : 1.0, g = t < 0.5 ? 2 * t : 2 * (1 - t), b = t < 0.5 ? 1.0 : 2 * (1 - t);
    lut->SetTableValue(i, 0.15 + 0.85 * r, 0.15 + 0.85 * g, 0.15 + 0.85 * b, 1.0);
  }
  lut->Build();
  return lut;
}

/** A shaded actor of a mesh in one colour, or coloured by the point array `scalars` through `lut`. */
inline Ptr<vtkActor>
MakeMeshActor(const TriangleMesh & mesh, double r, double g, double b, const std::string & scalars = "",
              vtkLookupTable * lut = nullptr)
{
  vtkSmartPointer<vtkPolyData> poly = TriangleMeshToPolyData(mesh);
  auto                         normals = Ptr<vtkPolyDataNormals>::New();
  normals->SetInputData(poly);
  normals->SplittingOff();
  // The meshes are oriented outward already; VTK's consistency pass would flip patches at the few
  // non-manifold edges and show them as dark specks.
  normals->ConsistencyOff();
  normals->AutoOrientNormalsOff();
  auto mapper = Ptr<vtkPolyDataMapper>::New();
  mapper->SetInputConnection(normals->GetOutputPort());
  mapper->ScalarVisibilityOff();
  if (!scalars.empty() && mesh.HasPointData(scalars) && lut)
  {
    poly->GetPointData()->SetActiveScalars(scalars.c_str());
    mapper->ScalarVisibilityOn();
    mapper->SetScalarModeToUsePointData();
    mapper->SetLookupTable(lut);
    mapper->UseLookupTableScalarRangeOn();
  }
  auto actor = Ptr<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(r, g, b);
  actor->GetProperty()->SetSpecular(0.2);
  actor->GetProperty()->SetSpecularPower(20.0);
  return actor;
}

/** Frontal view in LPS (the camera in front, -y), turned by `azimuthDegrees` toward the subject's right. */
inline void
PlaceCamera(vtkRenderer * renderer, double azimuthDegrees, double parallelScale = 150.0, double focusZ = -15.0)
{
  auto * camera = renderer->GetActiveCamera();
  camera->SetFocalPoint(0.0, 0.0, 0.0);
  camera->SetPosition(0.0, -800.0, 0.0);
  camera->SetViewUp(0.0, 0.0, 1.0);
  camera->Azimuth(azimuthDegrees);
  camera->SetParallelProjection(true);
  camera->SetParallelScale(parallelScale);
  camera->SetFocalPoint(0.0, -10.0, focusZ);
  renderer->ResetCameraClippingRange();
}

/** A label in the top left corner of a renderer. */
inline void
AddLabel(vtkRenderer * renderer, const std::string & text, int fontSize = 16)
{
  auto label = Ptr<vtkTextActor>::New();
  label->SetInput(text.c_str());
  label->GetTextProperty()->SetColor(0.1, 0.1, 0.1);
  label->GetTextProperty()->SetFontSize(fontSize);
  label->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  label->GetPositionCoordinate()->SetValue(0.03, 0.92);
  renderer->AddViewProp(label);
}

/** Renders the window and writes it as PNG. */
inline void
WritePNG(vtkRenderWindow * window, const std::string & file)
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
} // namespace rendering
} // namespace cf

#endif
