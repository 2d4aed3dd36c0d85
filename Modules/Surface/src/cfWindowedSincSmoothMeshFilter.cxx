#include "cfWindowedSincSmoothMeshFilter.h"

#include "cfMacro.h"
#include "cfVTKMeshBridge.h"

#include <vtkPolyData.h>
#include <vtkWindowedSincPolyDataFilter.h>

#include <cmath>

namespace cf
{
void
WindowedSincSmoothMeshFilter::GenerateData()
{
  const TriangleMesh * input = this->GetValidatedInput();
  if (!(m_PassBand > 0.0 && m_PassBand < 2.0))
  {
    cfThrowMacro("smoothing pass band " << m_PassBand << ": must lie in (0, 2)");
  }
  if (m_NumberOfIterations == 0)
  {
    this->GetOutput()->Graft(input);
    return;
  }
  auto pd = TriangleMeshToPolyData(*input);
  this->UpdateProgress(0.1f);
  auto smoother = vtkSmartPointer<vtkWindowedSincPolyDataFilter>::New();
  smoother->SetInputData(pd);
  smoother->SetNumberOfIterations(static_cast<int>(m_NumberOfIterations));
  smoother->SetPassBand(m_PassBand);
  smoother->SetBoundarySmoothing(m_BoundarySmoothing);
  smoother->FeatureEdgeSmoothingOff();
  smoother->NonManifoldSmoothingOn();
  smoother->NormalizeCoordinatesOn();
  smoother->Update();
  this->UpdateProgress(0.9f);
  auto out = PolyDataToTriangleMesh(smoother->GetOutput());
  // The filter moves points only: keep the input's triangles and point data exactly.
  auto result = TriangleMesh::New();
  result->DeepCopy(input);
  result->GetPoints() = out->GetPoints();
  this->GetOutput()->Graft(result);
  this->UpdateProgress(1.0f);
}

void
WindowedSincSmoothMeshFilter::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "NumberOfIterations: " << m_NumberOfIterations << '\n';
  os << indent << "PassBand: " << m_PassBand << '\n';
  os << indent << "BoundarySmoothing: " << m_BoundarySmoothing << '\n';
}
} // namespace cf
