#include "cfMeshConnectivityFilter.h"

#include "cfMeshMeasures.h"

#include <algorithm>
#include <numeric>

namespace cf
{
namespace
{
using IndexType = TriangleMesh::IndexType;

IndexType
Find(std::vector<IndexType> & parent, IndexType i)
{
  while (parent[i] != i)
  {
    parent[i] = parent[parent[i]]; // path halving
    i = parent[i];
  }
  return i;
}
} // namespace

void
MeshConnectivityFilter::GenerateData()
{
  const TriangleMesh * input = this->GetValidatedInput();
  const auto &         tri = input->GetTriangles();
  const IndexType      n = input->GetNumberOfPoints();
  const IndexType      f = input->GetNumberOfTriangles();

  // Union-find on vertices: a component is a set of triangles sharing vertices. Union by smaller index
  // keeps every root the smallest vertex of its set, so the result is independent of processing order.
  std::vector<IndexType> parent(static_cast<size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  for (IndexType t = 0; t < f; ++t)
  {
    for (int k = 1; k < 3; ++k)
    {
      IndexType a = Find(parent, tri(t, 0)), b = Find(parent, tri(t, k));
      if (a != b)
      {
        parent[std::max(a, b)] = std::min(a, b);
      }
    }
  }
  this->UpdateProgress(0.4f);

  std::vector<IndexType> componentOfRoot(static_cast<size_t>(n), -1);
  std::vector<IndexType> triangleComponent(static_cast<size_t>(f));
  std::vector<IndexType> size;
  for (IndexType t = 0; t < f; ++t)
  {
    const IndexType root = Find(parent, tri(t, 0));
    if (componentOfRoot[root] < 0)
    {
      componentOfRoot[root] = static_cast<IndexType>(size.size());
      size.push_back(0);
    }
    triangleComponent[t] = componentOfRoot[root];
    ++size[componentOfRoot[root]];
  }
  m_NumberOfComponents = static_cast<IndexType>(size.size());

  std::vector<bool> keep(size.size(), false);
  if (m_Mode == ModeType::LargestComponent)
  {
    // Ties go to the component met first in triangle order.
    keep[std::max_element(size.begin(), size.end()) - size.begin()] = true;
  }
  else
  {
    for (size_t c = 0; c < size.size(); ++c)
    {
      keep[c] = size[c] >= m_MinimumNumberOfTriangles;
    }
  }
  std::vector<IndexType> kept;
  kept.reserve(static_cast<size_t>(f));
  for (IndexType t = 0; t < f; ++t)
  {
    if (keep[triangleComponent[t]])
    {
      kept.push_back(t);
    }
  }
  this->UpdateProgress(0.7f);
  this->GetOutput()->Graft(ExtractTriangles(*input, kept));
  this->UpdateProgress(1.0f);
}

void
MeshConnectivityFilter::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Mode: " << (m_Mode == ModeType::LargestComponent ? "LargestComponent" : "ComponentsAboveSize")
     << '\n';
  os << indent << "MinimumNumberOfTriangles: " << m_MinimumNumberOfTriangles << '\n';
  os << indent << "NumberOfComponents: " << m_NumberOfComponents << '\n';
}
} // namespace cf
