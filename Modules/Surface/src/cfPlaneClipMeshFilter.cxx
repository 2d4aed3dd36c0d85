#include "cfPlaneClipMeshFilter.h"

#include "cfMacro.h"
#include "cfVTKMeshBridge.h"

#include <vtkClipPolyData.h>
#include <vtkPlane.h>
#include <vtkPolyData.h>

namespace cf
{
PlaneClipMeshFilter::PlaneClipMeshFilter()
{
  m_PlaneOrigin.Fill(0.0);
  m_PlaneNormal.Fill(0.0);
  m_PlaneNormal[2] = 1.0;
}

void
PlaneClipMeshFilter::GenerateData()
{
  const TriangleMesh * input = this->GetValidatedInput();
  const double         len = m_PlaneNormal.GetNorm();
  if (!(len > 0.0) || !std::isfinite(len))
  {
    cfThrowMacro("clipping plane: the normal " << m_PlaneNormal << " has no direction");
  }
  auto plane = vtkSmartPointer<vtkPlane>::New();
  plane->SetOrigin(m_PlaneOrigin[0], m_PlaneOrigin[1], m_PlaneOrigin[2]);
  plane->SetNormal(m_PlaneNormal[0] / len, m_PlaneNormal[1] / len, m_PlaneNormal[2] / len);
  auto clip = vtkSmartPointer<vtkClipPolyData>::New();
  clip->SetInputData(TriangleMeshToPolyData(*input));
  clip->SetClipFunction(plane);
  clip->InsideOutOff(); // keep where the plane function is positive, i.e. the side the normal points to
  clip->Update();
  this->UpdateProgress(0.8f);
  this->GetOutput()->Graft(PolyDataToTriangleMesh(clip->GetOutput()));
  this->UpdateProgress(1.0f);
}

void
PlaneClipMeshFilter::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "PlaneOrigin: " << m_PlaneOrigin << '\n';
  os << indent << "PlaneNormal: " << m_PlaneNormal << '\n';
}
} // namespace cf
