#include "cfDecimateMeshFilter.h"

#include "cfMacro.h"
#include "cfVTKMeshBridge.h"

#include <vtkPolyData.h>
#include <vtkQuadricDecimation.h>

#include <algorithm>
#include <cmath>

namespace cf
{
namespace
{
vtkSmartPointer<vtkPolyData>
Decimate(vtkPolyData * input, double reduction)
{
  auto d = vtkSmartPointer<vtkQuadricDecimation>::New();
  d->SetInputData(input);
  d->SetTargetReduction(std::clamp(reduction, 0.0, 0.999));
  d->VolumePreservationOn();
  d->Update();
  return d->GetOutput();
}
} // namespace

void
DecimateMeshFilter::GenerateData()
{
  const TriangleMesh * input = this->GetValidatedInput();
  const auto           n = input->GetNumberOfPoints();
  if (m_TargetNumberOfPoints < 0)
  {
    cfThrowMacro("target vertex count " << m_TargetNumberOfPoints << ": must not be negative");
  }
  if (m_TargetNumberOfPoints == 0 || m_TargetNumberOfPoints >= n)
  {
    this->GetOutput()->Graft(input);
    return;
  }
  if (m_TargetNumberOfPoints < 4)
  {
    cfThrowMacro("target vertex count " << m_TargetNumberOfPoints << ": a surface needs at least 4 vertices");
  }
  auto pd = TriangleMeshToPolyData(*input);
  // For a closed surface F ≈ 2V, so the vertex fraction is also the triangle fraction VTK targets.
  const double wanted = static_cast<double>(m_TargetNumberOfPoints) / static_cast<double>(n);
  auto         out = Decimate(pd, 1.0 - wanted);
  this->UpdateProgress(0.5f);
  const double got = static_cast<double>(out->GetNumberOfPoints()) / static_cast<double>(n);
  if (got > 0 && std::abs(got - wanted) > 0.02 * wanted)
  {
    // One corrected pass: scale the triangle fraction by the observed vertex/triangle ratio.
    out = Decimate(pd, 1.0 - wanted * wanted / got);
  }
  this->GetOutput()->Graft(PolyDataToTriangleMesh(out));
  this->UpdateProgress(1.0f);
}

void
DecimateMeshFilter::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "TargetNumberOfPoints: " << m_TargetNumberOfPoints << '\n';
}
} // namespace cf
