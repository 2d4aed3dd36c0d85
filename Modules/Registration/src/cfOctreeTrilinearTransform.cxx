#include "cfOctreeTrilinearTransform.h"

#include "cfCapturedStderr.h"
#include "cfHDF5FileChecks.h"
#include "cfMacro.h"
#include "cfResourceLimits.h"
#include "cfStringUtilities.h"

#include "itkMultiThreaderBase.h"
#include "itkTransformFactory.h"
#include "itkTransformFileReader.h"
#include "vnl/vnl_det.h"
#include "vnl/vnl_inverse.h"

#include <hdf5.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>

namespace cf
{
namespace
{
// Cell and local coordinate of x along one axis of a level: clamped to the box so that D extends
// continuously (constant) outside it; `inside` is false where clamped (the derivative is then zero).
inline void
AxisCoordinate(double x, double origin, double cellSize, unsigned int cells, unsigned int & cell, double & t,
               bool & inside)
{
  double u = (x - origin) / cellSize;
  inside = true;
  if (!(u > 0.0))
  {
    u = 0.0;
    inside = false;
  }
  else if (u >= cells)
  {
    u = cells;
    inside = false;
  }
  unsigned int c = static_cast<unsigned int>(u);
  if (c >= cells)
  {
    c = cells - 1;
  }
  cell = c;
  t = u - c;
}

using DisplacementFieldType = OctreeTrilinearTransform::DisplacementFieldType;

DisplacementFieldType::Pointer
NewDisplacementField(const itk::Point<double, 3> & origin, const itk::Vector<double, 3> & spacing,
                     const itk::Size<3> & size)
{
  auto field = DisplacementFieldType::New();
  field->SetRegions(DisplacementFieldType::RegionType(size));
  field->SetOrigin(origin);
  field->SetSpacing(spacing);
  field->Allocate();
  return field;
}

/** Sets each voxel of slice k of `field` to displacement(x), x the voxel's point (the field's direction is the
 * identity). */
template <typename TDisplacement>
void
FillDisplacementSlice(DisplacementFieldType & field, itk::SizeValueType k, const TDisplacement & displacement)
{
  const auto               size = field.GetLargestPossibleRegion().GetSize();
  const auto &             origin = field.GetOrigin();
  const auto &             spacing = field.GetSpacing();
  const itk::SizeValueType nx = size[0], ny = size[1];
  auto *                   buffer = field.GetBufferPointer();
  for (itk::SizeValueType j = 0; j < ny; ++j)
  {
    for (itk::SizeValueType i = 0; i < nx; ++i)
    {
      itk::Point<double, 3> x;
      x[0] = origin[0] + spacing[0] * i;
      x[1] = origin[1] + spacing[1] * j;
      x[2] = origin[2] + spacing[2] * k;
      buffer[i + nx * (j + ny * k)] = displacement(x);
    }
  }
}
} // namespace

OctreeTrilinearTransform::OctreeTrilinearTransform()
  : Superclass(0)
{
  m_Similarity = SimilarityTransformType::New();
  m_Origin.Fill(0.0);
  this->SetGrid(m_Origin, 1.0, 1);
}

void
OctreeTrilinearTransform::SetGrid(const InputPointType & origin, double side, unsigned int numberOfLevels)
{
  if (!(side > 0.0) || !std::isfinite(side))
  {
    cfThrowMacro("OctreeTrilinearTransform grid: side must be positive and finite, got " << side);
  }
  if (numberOfLevels < 1 || numberOfLevels > MaximumNumberOfLevels)
  {
    cfThrowMacro("OctreeTrilinearTransform grid: number of levels must be in [1, " << MaximumNumberOfLevels << "], got "
                                                                                   << numberOfLevels);
  }
  for (unsigned int i = 0; i < 3; ++i)
  {
    if (!std::isfinite(origin[i]))
    {
      cfThrowMacro("OctreeTrilinearTransform grid: origin is not finite");
    }
  }
  m_Origin = origin;
  m_Side = side;
  m_Levels.assign(numberOfLevels, Level{});
  for (unsigned int l = 0; l < numberOfLevels; ++l)
  {
    m_Levels[l].Cells = 1u << l;
    m_Levels[l].CellSize = side / m_Levels[l].Cells;
  }
  this->RebuildLayout(std::vector<std::vector<double>>(numberOfLevels));
}

void
OctreeTrilinearTransform::SetGridFromBounds(const std::array<double, 6> & bounds, double margin,
                                            unsigned int numberOfLevels)
{
  double side = 0.0;
  for (unsigned int i = 0; i < 3; ++i)
  {
    side = std::max(side, bounds[2 * i + 1] - bounds[2 * i]);
  }
  side = std::max(side, 1e-6) * (1.0 + 2.0 * margin);
  InputPointType origin;
  for (unsigned int i = 0; i < 3; ++i)
  {
    origin[i] = 0.5 * (bounds[2 * i] + bounds[2 * i + 1]) - 0.5 * side;
  }
  this->SetGrid(origin, side, numberOfLevels);
}

double
OctreeTrilinearTransform::GetCellSize(unsigned int level) const
{
  return m_Levels.at(level).CellSize;
}

unsigned int
OctreeTrilinearTransform::GetNodesPerAxis(unsigned int level) const
{
  return m_Levels.at(level).Cells + 1;
}

const std::vector<OctreeTrilinearTransform::LinearNodeIndex> &
OctreeTrilinearTransform::GetActiveNodes(unsigned int level) const
{
  return m_Levels.at(level).ActiveNodes;
}

std::int64_t
OctreeTrilinearTransform::GetLevelParameterOffset(unsigned int level) const
{
  return m_Levels.at(level).Offset;
}

OctreeTrilinearTransform::LinearNodeIndex
OctreeTrilinearTransform::GetCellIndex(unsigned int level, const InputPointType & x) const
{
  const Level & L = m_Levels.at(level);
  unsigned int  c[3];
  double        t;
  bool          inside;
  for (unsigned int a = 0; a < 3; ++a)
  {
    AxisCoordinate(x[a], m_Origin[a], L.CellSize, L.Cells, c[a], t, inside);
  }
  return c[0] + static_cast<LinearNodeIndex>(L.Cells) * (c[1] + static_cast<LinearNodeIndex>(L.Cells) * c[2]);
}

std::vector<std::vector<double>>
OctreeTrilinearTransform::CollectNodeValues() const
{
  std::vector<std::vector<double>> values(m_Levels.size());
  for (size_t l = 0; l < m_Levels.size(); ++l)
  {
    const Level & L = m_Levels[l];
    values[l].assign(this->m_Parameters.data_block() + L.Offset,
                     this->m_Parameters.data_block() + L.Offset + 3 * L.ActiveNodes.size());
  }
  return values;
}

void
OctreeTrilinearTransform::SetActiveNodes(unsigned int level, std::vector<LinearNodeIndex> nodes)
{
  if (level >= m_Levels.size())
  {
    cfThrowMacro("OctreeTrilinearTransform: level " << level << " does not exist (" << m_Levels.size() << " levels)");
  }
  Level &               L = m_Levels[level];
  const LinearNodeIndex n = L.Cells + 1;
  const LinearNodeIndex total = n * n * n;
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  if (!nodes.empty() && (nodes.front() < 0 || nodes.back() >= total))
  {
    cfThrowMacro("OctreeTrilinearTransform: node index out of range at level " << level);
  }
  auto values = this->CollectNodeValues();
  // Re-map the kept values of this level onto the new node list.
  std::vector<double> newValues(3 * nodes.size(), 0.0);
  for (size_t r = 0; r < nodes.size(); ++r)
  {
    const auto it = std::lower_bound(L.ActiveNodes.begin(), L.ActiveNodes.end(), nodes[r]);
    if (it != L.ActiveNodes.end() && *it == nodes[r])
    {
      const size_t old = static_cast<size_t>(it - L.ActiveNodes.begin());
      for (int a = 0; a < 3; ++a)
      {
        newValues[3 * r + a] = values[level][3 * old + a];
      }
    }
  }
  values[level] = std::move(newValues);
  L.ActiveNodes = std::move(nodes);
  this->RebuildLayout(values);
}

void
OctreeTrilinearTransform::ActivateCells(unsigned int level, const std::vector<LinearNodeIndex> & cells)
{
  if (level >= m_Levels.size())
  {
    cfThrowMacro("OctreeTrilinearTransform: level " << level << " does not exist (" << m_Levels.size() << " levels)");
  }
  const Level &                L = m_Levels[level];
  const LinearNodeIndex        c = L.Cells, n = L.Cells + 1;
  std::vector<LinearNodeIndex> nodes = L.ActiveNodes;
  for (const LinearNodeIndex cell : cells)
  {
    if (cell < 0 || cell >= c * c * c)
    {
      cfThrowMacro("OctreeTrilinearTransform: cell index out of range at level " << level);
    }
    const LinearNodeIndex i = cell % c, j = (cell / c) % c, k = cell / (c * c);
    for (int corner = 0; corner < 8; ++corner)
    {
      nodes.push_back((i + (corner & 1)) + n * ((j + ((corner >> 1) & 1)) + n * (k + ((corner >> 2) & 1))));
    }
  }
  this->SetActiveNodes(level, std::move(nodes));
}

void
OctreeTrilinearTransform::RebuildLayout(const std::vector<std::vector<double>> & keptValues)
{
  const ParametersType old = this->m_Parameters;
  std::int64_t         offset = NumberOfSimilarityParameters;
  for (auto & L : m_Levels)
  {
    const LinearNodeIndex n = L.Cells + 1;
    L.Lookup.assign(static_cast<size_t>(n * n * n), -1);
    for (size_t r = 0; r < L.ActiveNodes.size(); ++r)
    {
      L.Lookup[static_cast<size_t>(L.ActiveNodes[r])] = static_cast<std::int32_t>(r);
    }
    L.Offset = offset;
    offset += 3 * static_cast<std::int64_t>(L.ActiveNodes.size());
  }
  this->m_Parameters.SetSize(static_cast<itk::SizeValueType>(offset));
  this->m_Parameters.Fill(0.0);
  const ParametersType sim = m_Similarity->GetParameters();
  for (unsigned int i = 0; i < NumberOfSimilarityParameters; ++i)
  {
    this->m_Parameters[i] = sim[i];
  }
  for (size_t l = 0; l < m_Levels.size(); ++l)
  {
    if (keptValues[l].size() == 3 * m_Levels[l].ActiveNodes.size())
    {
      std::copy(keptValues[l].begin(), keptValues[l].end(), this->m_Parameters.data_block() + m_Levels[l].Offset);
    }
  }
  this->UpdateFixedParameters();
  this->Modified();
}

void
OctreeTrilinearTransform::UpdateFixedParameters()
{
  size_t count = 8;
  for (const auto & L : m_Levels)
  {
    count += 1 + L.ActiveNodes.size();
  }
  this->m_FixedParameters.SetSize(static_cast<itk::SizeValueType>(count));
  size_t i = 0;
  for (unsigned int a = 0; a < 3; ++a)
  {
    this->m_FixedParameters[i++] = m_Similarity->GetCenter()[a];
  }
  for (unsigned int a = 0; a < 3; ++a)
  {
    this->m_FixedParameters[i++] = m_Origin[a];
  }
  this->m_FixedParameters[i++] = m_Side;
  this->m_FixedParameters[i++] = static_cast<double>(m_Levels.size());
  for (const auto & L : m_Levels)
  {
    this->m_FixedParameters[i++] = static_cast<double>(L.ActiveNodes.size());
    for (const auto node : L.ActiveNodes)
    {
      this->m_FixedParameters[i++] = static_cast<double>(node);
    }
  }
}

void
OctreeTrilinearTransform::SetFixedParameters(const FixedParametersType & fp)
{
  const size_t size = fp.Size();
  if (size < 8)
  {
    cfThrowMacro("OctreeTrilinearTransform fixed parameters: " << size << " values, at least 8 expected");
  }
  // A transform file's values reach here as read: a NaN or a huge count must not be cast to an integer (undefined
  // behaviour) nor size a vector.
  for (size_t k = 0; k < size; ++k)
  {
    if (!std::isfinite(fp[k]))
    {
      cfThrowMacro("OctreeTrilinearTransform fixed parameters: value " << k << " is not finite (" << fp[k] << ")");
    }
  }
  InputPointType center, origin;
  for (unsigned int a = 0; a < 3; ++a)
  {
    center[a] = fp[a];
    origin[a] = fp[3 + a];
  }
  const double levels = fp[7];
  if (!(levels >= 1 && levels <= MaximumNumberOfLevels) || levels != std::floor(levels))
  {
    cfThrowMacro("OctreeTrilinearTransform fixed parameters: invalid number of levels " << levels);
  }
  m_Similarity->SetCenter(center);
  this->SetGrid(origin, fp[6], static_cast<unsigned int>(levels));
  size_t i = 8;
  for (auto & L : m_Levels)
  {
    if (i >= size)
    {
      cfThrowMacro("OctreeTrilinearTransform fixed parameters: truncated node list");
    }
    const double declared = fp[i++];
    if (!(declared >= 0.0) || declared != std::floor(declared) || declared > static_cast<double>(size - i))
    {
      cfThrowMacro("OctreeTrilinearTransform fixed parameters: node count "
                   << declared << " of level " << (&L - m_Levels.data()) << " is not a count of the values left");
    }
    const auto count = static_cast<size_t>(declared);
    L.ActiveNodes.resize(count);
    const LinearNodeIndex n = L.Cells + 1;
    for (size_t r = 0; r < count; ++r)
    {
      const double index = fp[i++];
      if (!(index >= 0.0 && index < static_cast<double>(n * n * n)) || index != std::floor(index))
      {
        cfThrowMacro("OctreeTrilinearTransform fixed parameters: node indices must be increasing and in range");
      }
      L.ActiveNodes[r] = static_cast<LinearNodeIndex>(index);
      if (r > 0 && L.ActiveNodes[r] <= L.ActiveNodes[r - 1])
      {
        cfThrowMacro("OctreeTrilinearTransform fixed parameters: node indices must be increasing and in range");
      }
    }
  }
  if (i != size)
  {
    cfThrowMacro("OctreeTrilinearTransform fixed parameters: " << size - i << " unexpected trailing values");
  }
  this->RebuildLayout(std::vector<std::vector<double>>(m_Levels.size()));
}

void
OctreeTrilinearTransform::SetCenter(const InputPointType & center)
{
  m_Similarity->SetCenter(center);
  this->UpdateFixedParameters();
  this->Modified();
}

void
OctreeTrilinearTransform::SetSimilarityParameters(const SimilarityTransformType::ParametersType & p)
{
  m_Similarity->SetParameters(p);
  const ParametersType sim = m_Similarity->GetParameters();
  for (unsigned int i = 0; i < NumberOfSimilarityParameters; ++i)
  {
    this->m_Parameters[i] = sim[i];
  }
  this->Modified();
}

void
OctreeTrilinearTransform::SetParameters(const ParametersType & parameters)
{
  if (parameters.Size() != this->m_Parameters.Size())
  {
    cfThrowMacro("OctreeTrilinearTransform parameters: " << parameters.Size() << " values, "
                                                         << this->m_Parameters.Size()
                                                         << " expected for the current octree");
  }
  for (unsigned int k = 0; k < parameters.Size(); ++k)
  {
    if (!std::isfinite(parameters[k]))
    {
      cfThrowMacro("OctreeTrilinearTransform parameters: value " << k << " is not finite (" << parameters[k] << ")");
    }
  }
  if (&parameters != &this->m_Parameters)
  {
    this->m_Parameters = parameters;
  }
  SimilarityTransformType::ParametersType sim(NumberOfSimilarityParameters);
  for (unsigned int i = 0; i < NumberOfSimilarityParameters; ++i)
  {
    sim[i] = parameters[i];
  }
  m_Similarity->SetParameters(sim);
  this->Modified();
}

void
OctreeTrilinearTransform::SetIdentity()
{
  m_Similarity->SetIdentity();
  const ParametersType sim = m_Similarity->GetParameters();
  this->m_Parameters.Fill(0.0);
  for (unsigned int i = 0; i < NumberOfSimilarityParameters; ++i)
  {
    this->m_Parameters[i] = sim[i];
  }
  this->Modified();
}

void
OctreeTrilinearTransform::ComputeDeformationAndGradient(const double x[3], double d[3], double gradient[9],
                                                        unsigned int firstLevel, unsigned int lastLevel) const
{
  this->EvaluateDeformation(x, d, gradient, firstLevel, lastLevel);
}

void
OctreeTrilinearTransform::EvaluateDeformation(const double x[3], double d[3], double * gradient,
                                              unsigned int firstLevel, unsigned int lastLevel) const
{
  d[0] = d[1] = d[2] = 0.0;
  if (gradient)
  {
    std::fill(gradient, gradient + 9, 0.0);
  }
  const double *     values = this->m_Parameters.data_block();
  const unsigned int end = std::min<unsigned int>(lastLevel + 1, static_cast<unsigned int>(m_Levels.size()));
  for (unsigned int l = firstLevel; l < end; ++l)
  {
    const Level & L = m_Levels[l];
    if (L.ActiveNodes.empty())
    {
      continue;
    }
    unsigned int c[3];
    double       t[3];
    bool         inside[3];
    for (unsigned int a = 0; a < 3; ++a)
    {
      AxisCoordinate(x[a], m_Origin[a], L.CellSize, L.Cells, c[a], t[a], inside[a]);
    }
    const LinearNodeIndex n = L.Cells + 1;
    const LinearNodeIndex base = c[0] + n * (c[1] + n * static_cast<LinearNodeIndex>(c[2]));
    for (int corner = 0; corner < 8; ++corner)
    {
      const int             bx = corner & 1, by = (corner >> 1) & 1, bz = (corner >> 2) & 1;
      const LinearNodeIndex node = base + bx + n * (by + n * bz);
      const std::int32_t    rank = L.Lookup[static_cast<size_t>(node)];
      if (rank < 0)
      {
        continue;
      }
      const double   wx = bx ? t[0] : 1.0 - t[0], wy = by ? t[1] : 1.0 - t[1], wz = bz ? t[2] : 1.0 - t[2];
      const double   w = wx * wy * wz;
      const double * v = values + L.Offset + 3 * static_cast<std::int64_t>(rank);
      d[0] += w * v[0];
      d[1] += w * v[1];
      d[2] += w * v[2];
      if (gradient)
      {
        const double inv = 1.0 / L.CellSize;
        const double g[3] = { inside[0] ? (bx ? 1.0 : -1.0) * wy * wz * inv : 0.0,
                              inside[1] ? (by ? 1.0 : -1.0) * wx * wz * inv : 0.0,
                              inside[2] ? (bz ? 1.0 : -1.0) * wx * wy * inv : 0.0 };
        for (int r = 0; r < 3; ++r)
        {
          for (int col = 0; col < 3; ++col)
          {
            gradient[3 * r + col] += v[r] * g[col];
          }
        }
      }
    }
  }
}

void
OctreeTrilinearTransform::ComputeNodeWeights(const InputPointType & x, NodeWeights & weights, unsigned int firstLevel,
                                             unsigned int lastLevel) const
{
  weights.Count = 0;
  const unsigned int last = std::min<unsigned int>(lastLevel, static_cast<unsigned int>(m_Levels.size()) - 1);
  for (unsigned int l = firstLevel; l <= last; ++l)
  {
    const Level & L = m_Levels[l];
    if (L.ActiveNodes.empty())
    {
      continue;
    }
    unsigned int c[3];
    double       t[3];
    bool         inside;
    for (unsigned int a = 0; a < 3; ++a)
    {
      AxisCoordinate(x[a], m_Origin[a], L.CellSize, L.Cells, c[a], t[a], inside);
    }
    const LinearNodeIndex n = L.Cells + 1;
    const LinearNodeIndex base = c[0] + n * (c[1] + n * static_cast<LinearNodeIndex>(c[2]));
    for (int corner = 0; corner < 8; ++corner)
    {
      const int          bx = corner & 1, by = (corner >> 1) & 1, bz = (corner >> 2) & 1;
      const std::int32_t rank = L.Lookup[static_cast<size_t>(base + bx + n * (by + n * bz))];
      const double       w = (bx ? t[0] : 1.0 - t[0]) * (by ? t[1] : 1.0 - t[1]) * (bz ? t[2] : 1.0 - t[2]);
      if (rank < 0 || w == 0.0)
      {
        continue;
      }
      weights.Parameter[weights.Count] = L.Offset + 3 * static_cast<std::int64_t>(rank);
      weights.Weight[weights.Count] = w;
      ++weights.Count;
    }
  }
}

itk::Vector<double, 3>
OctreeTrilinearTransform::ComputeDeformation(const InputPointType & x) const
{
  itk::Vector<double, 3> d;
  this->EvaluateDeformation(x.GetDataPointer(), d.GetDataPointer(), nullptr);
  return d;
}

OctreeTrilinearTransform::OutputPointType
OctreeTrilinearTransform::TransformPoint(const InputPointType & x) const
{
  double d[3];
  this->EvaluateDeformation(x.GetDataPointer(), d, nullptr);
  InputPointType p;
  for (unsigned int a = 0; a < 3; ++a)
  {
    p[a] = x[a] + d[a];
  }
  return m_Similarity->TransformPoint(p);
}

void
OctreeTrilinearTransform::ComputeJacobianWithRespectToPosition(const InputPointType & x,
                                                               JacobianPositionType & jacobian) const
{
  double d[3], g[9];
  this->EvaluateDeformation(x.GetDataPointer(), d, g);
  const auto & M = m_Similarity->GetMatrix();
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      double s = 0.0;
      for (int k = 0; k < 3; ++k)
      {
        s += M(r, k) * ((k == c ? 1.0 : 0.0) + g[3 * k + c]);
      }
      jacobian(r, c) = s;
    }
  }
}

double
OctreeTrilinearTransform::ComputeJacobianDeterminant(const InputPointType & x) const
{
  JacobianPositionType j;
  this->ComputeJacobianWithRespectToPosition(x, j);
  return vnl_det(j);
}

OctreeTrilinearTransform::OutputVectorType
OctreeTrilinearTransform::TransformVector(const InputVectorType & v, const InputPointType & x) const
{
  JacobianPositionType j;
  this->ComputeJacobianWithRespectToPosition(x, j);
  OutputVectorType out;
  for (int r = 0; r < 3; ++r)
  {
    out[r] = j(r, 0) * v[0] + j(r, 1) * v[1] + j(r, 2) * v[2];
  }
  return out;
}

OctreeTrilinearTransform::OutputVnlVectorType
OctreeTrilinearTransform::TransformVector(const InputVnlVectorType & v, const InputPointType & x) const
{
  JacobianPositionType j;
  this->ComputeJacobianWithRespectToPosition(x, j);
  return j * v;
}

OctreeTrilinearTransform::OutputCovariantVectorType
OctreeTrilinearTransform::TransformCovariantVector(const InputCovariantVectorType & v, const InputPointType & x) const
{
  // Normals transform with the inverse transpose of the spatial Jacobian.
  JacobianPositionType j;
  this->ComputeJacobianWithRespectToPosition(x, j);
  const vnl_matrix_fixed<double, 3, 3> invT = vnl_inverse(j).transpose();
  OutputCovariantVectorType            out;
  for (int r = 0; r < 3; ++r)
  {
    out[r] = invT(r, 0) * v[0] + invT(r, 1) * v[1] + invT(r, 2) * v[2];
  }
  return out;
}

void
OctreeTrilinearTransform::ComputeJacobianWithRespectToParameters(const InputPointType & x,
                                                                 JacobianType &         jacobian) const
{
  jacobian.SetSize(3, this->GetNumberOfParameters());
  jacobian.Fill(0.0);
  double d[3];
  this->EvaluateDeformation(x.GetDataPointer(), d, nullptr);
  InputPointType p;
  for (unsigned int a = 0; a < 3; ++a)
  {
    p[a] = x[a] + d[a];
  }
  JacobianType js;
  m_Similarity->ComputeJacobianWithRespectToParameters(p, js);
  for (unsigned int r = 0; r < 3; ++r)
  {
    for (unsigned int c = 0; c < NumberOfSimilarityParameters; ++c)
    {
      jacobian(r, c) = js(r, c);
    }
  }
  NodeWeights w;
  this->ComputeNodeWeights(x, w);
  const auto & M = m_Similarity->GetMatrix();
  for (unsigned int i = 0; i < w.Count; ++i)
  {
    for (unsigned int a = 0; a < 3; ++a)
    {
      for (unsigned int r = 0; r < 3; ++r)
      {
        jacobian(r, static_cast<unsigned int>(w.Parameter[i]) + a) = w.Weight[i] * M(r, a);
      }
    }
  }
}

OctreeTrilinearTransform::InputPointType
OctreeTrilinearTransform::TransformPointInverse(const OutputPointType & y, double tolerance,
                                                unsigned int maximumIterations) const
{
  InputPointType x;
  if (!this->TransformPointInverse(y, x, tolerance, maximumIterations))
  {
    cfThrowMacro("OctreeTrilinearTransform inverse: Newton iteration did not converge at (" << y[0] << ", " << y[1]
                                                                                            << ", " << y[2] << ")");
  }
  return x;
}

bool
OctreeTrilinearTransform::TransformPointInverse(const OutputPointType & y, InputPointType & out, double tolerance,
                                                unsigned int maximumIterations) const
{
  // S is invertible in closed form; only x + D(x) = z needs Newton.
  const auto &             M = m_Similarity->GetMatrix();
  const vnl_matrix<double> Minv = vnl_inverse(M.GetVnlMatrix().as_matrix());
  const auto               c = m_Similarity->GetCenter();
  const auto               t = m_Similarity->GetTranslation();
  double                   z[3];
  for (int r = 0; r < 3; ++r)
  {
    z[r] = 0.0;
    for (int k = 0; k < 3; ++k)
    {
      z[r] += Minv(r, k) * (y[k] - c[k] - t[k]);
    }
    z[r] += c[r];
  }
  double x[3], d[3], g[9];
  this->EvaluateDeformation(z, d, nullptr);
  for (int a = 0; a < 3; ++a)
  {
    x[a] = z[a] - d[a];
  }
  double best = std::numeric_limits<double>::infinity();
  for (unsigned int it = 0; it <= maximumIterations; ++it)
  {
    this->EvaluateDeformation(x, d, g);
    const double f[3] = { x[0] + d[0] - z[0], x[1] + d[1] - z[1], x[2] + d[2] - z[2] };
    const double residual = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    if (residual < best)
    {
      best = residual;
      out[0] = x[0];
      out[1] = x[1];
      out[2] = x[2];
    }
    if (residual < tolerance)
    {
      return true;
    }
    if (it == maximumIterations)
    {
      break;
    }
    vnl_matrix_fixed<double, 3, 3> J;
    for (int r = 0; r < 3; ++r)
    {
      for (int col = 0; col < 3; ++col)
      {
        J(r, col) = (r == col ? 1.0 : 0.0) + g[3 * r + col];
      }
    }
    const double det = vnl_det(J);
    if (!(det > 0.0))
    {
      break;
    }
    const vnl_matrix_fixed<double, 3, 3> Ji = vnl_inverse(J);
    for (int r = 0; r < 3; ++r)
    {
      x[r] -= Ji(r, 0) * f[0] + Ji(r, 1) * f[1] + Ji(r, 2) * f[2];
    }
  }
  return false;
}

OctreeTrilinearTransform::DisplacementFieldTransformType::Pointer
OctreeTrilinearTransform::ComputeInverseDisplacementFieldTransform(const std::array<double, 6> & bounds, double spacing,
                                                                   unsigned int   threads,
                                                                   std::int64_t * unconverged) const
{
  if (!(spacing > 0.0))
  {
    cfThrowMacro("displacement field spacing " << spacing << " mm: must be positive");
  }
  InputPointType         origin;
  itk::Vector<double, 3> step;
  itk::Size<3>           size;
  double                 voxels = 1;
  for (unsigned int a = 0; a < 3; ++a)
  {
    const double extent = bounds[2 * a + 1] - bounds[2 * a];
    const double margin = std::max(10.0, 0.1 * extent);
    origin[a] = bounds[2 * a] - margin;
    step[a] = spacing;
    size[a] = static_cast<itk::SizeValueType>(std::ceil((extent + 2 * margin) / spacing)) + 1;
    voxels *= static_cast<double>(size[a]);
  }
  if (voxels > MaximumDisplacementFieldVoxels)
  {
    cfThrowMacro("displacement field spacing "
                 << spacing << " mm: the field would have " << voxels << " voxels (more than "
                 << static_cast<long long>(MaximumDisplacementFieldVoxels) << "); give a larger spacing");
  }
  return this->ComputeInverseDisplacementFieldTransform(origin, step, size, threads, unconverged);
}

OctreeTrilinearTransform::DisplacementFieldTransformType::Pointer
OctreeTrilinearTransform::ComputeInverseDisplacementFieldTransform(const InputPointType &         origin,
                                                                   const itk::Vector<double, 3> & spacing,
                                                                   const itk::Size<3> & size, unsigned int threads,
                                                                   std::int64_t * unconverged) const
{
  auto                     field = NewDisplacementField(origin, spacing, size);
  const itk::SizeValueType nz = size[2];
  // One slice per work item, each voxel written once: the result does not depend on the thread count.
  std::vector<std::int64_t> failures(nz, 0);
  auto                      threader = itk::MultiThreaderBase::New();
  if (threads > 0)
  {
    threader->SetMaximumNumberOfThreads(threads);
    threader->SetNumberOfWorkUnits(threads);
  }
  threader->ParallelizeArray(
    0,
    nz,
    [&](itk::SizeValueType k) {
      FillDisplacementSlice(*field, k, [&](const OutputPointType & y) {
        InputPointType x;
        // 1e-6 mm: far below any voxel; 50 iterations: Newton on a fold-free map converges in a handful.
        if (!this->TransformPointInverse(y, x, 1e-6, 50))
        {
          ++failures[k];
        }
        return x - y;
      });
    },
    nullptr);
  if (unconverged)
  {
    *unconverged = std::accumulate(failures.begin(), failures.end(), std::int64_t{ 0 });
  }
  auto transform = DisplacementFieldTransformType::New();
  transform->SetDisplacementField(field);
  return transform;
}

OctreeTrilinearTransform::DisplacementFieldTransformType::Pointer
OctreeTrilinearTransform::ComputeDisplacementFieldTransform(const InputPointType &         origin,
                                                            const itk::Vector<double, 3> & spacing,
                                                            const itk::Size<3> &           size) const
{
  auto field = NewDisplacementField(origin, spacing, size);
  for (itk::SizeValueType k = 0; k < size[2]; ++k)
  {
    FillDisplacementSlice(*field, k, [this](const InputPointType & x) { return this->TransformPoint(x) - x; });
  }
  auto transform = DisplacementFieldTransformType::New();
  transform->SetDisplacementField(field);
  return transform;
}

void
OctreeTrilinearTransform::RegisterWithTransformFactory()
{
  static std::once_flag once;
  std::call_once(once, [] { itk::TransformFactory<OctreeTrilinearTransform>::RegisterTransform(); });
}

namespace
{
/** Whether `name` (as a transform file stores it) is `expected` for ITK's double reader, which swaps "_float_"
 * for "_double_". */
bool
IsTransformType(const std::string & name, const std::string & expected)
{
  std::string asDouble = name;
  const auto  precision = asDouble.find("_float_");
  if (precision != std::string::npos)
  {
    asDouble.replace(precision, 7, "_double_");
  }
  return asDouble == expected;
}

[[noreturn]] void
ThrowNotOurTransform(const std::string & fileName, const std::string & stored, const std::string & expected)
{
  cfThrowMacro(fileName << ": holds a \"" << QuoteInputBytes(stored)
                        << "\" transform, not a cf::OctreeTrilinearTransform (" << expected << ")");
}

[[noreturn]] void
ThrowTransformCount(const std::string & fileName, std::uint64_t count)
{
  cfThrowMacro(fileName << ": holds " << count << " transforms; one OctreeTrilinearTransform was expected");
}

/** Refuses a text transform file (.tfm, .txt) naming a transform type other than `expected` (ours, which
 * ReadFromFile would refuse after ITK read it anyway), before ITK parses it. ITK 5.2's
 * TransformIOBaseTemplate::CreateTransform asks the object factories for any class name and, when the object they
 * make is not a transform (a name such as "itkTransformIOBaseTemplate" makes a transform IO), throws without
 * releasing the extra reference CreateInstance gives it: the object leaks. And ITK's own transforms trust the
 * file's parameter count (QuaternionRigidTransform::SetParameters reads 7 parameters of an empty list). ITK reads
 * the name up to its first NUL. */
void
CheckTextTransformTypes(const std::string & fileName, const std::string & expected)
{
  const auto extension = std::filesystem::path(fileName).extension().string();
  if (extension != ".tfm" && extension != ".txt")
  {
    return;
  }
  std::ifstream in(fileName, std::ios::binary);
  std::string   line;
  const auto    trim = [](const std::string & text) {
    const auto first = text.find_first_not_of(" \t\r\n");
    const auto last = text.find_last_not_of(" \t\r\n");
    return first == std::string::npos ? std::string() : text.substr(first, last - first + 1);
  };
  while (std::getline(in, line))
  {
    line = trim(line);
    const auto colon = line.find(':');
    if (line.empty() || line[0] == '#' || colon == std::string::npos || trim(line.substr(0, colon)) != "Transform")
    {
      continue;
    }
    const std::string value = trim(line.substr(colon + 1));
    const std::string name = value.substr(0, value.find('\0')); // what ITK passes to the factories
    if (name.size() != value.size() || !IsTransformType(name, expected))
    {
      ThrowNotOurTransform(fileName, value, expected);
    }
  }
}

/** What ITK 5.2's HDF5TransformIO reads, checked through HDF5's C API before ITK opens the file: ITK's HDF5 C++
 * layer trusts it. It reads /TransformGroup/<i>/TransformType for each of the group's links as a variable-length
 * string and passes what HDF5 returns to strlen: NULL for a damaged global heap entry (SEGV); it sizes `new
 * double[n]` by a parameter dataset's declared dimension. Each failure throws one line naming the file. */
class HDF5TransformFileCheck
{
public:
  HDF5TransformFileCheck(const std::string & fileName, const std::string & expected)
    : m_FileName(fileName)
    , m_File(H5Fopen(fileName.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose)
  {
    if (!m_File.ok())
    {
      cfThrowMacro(fileName << ": cannot be read as HDF5 (truncated or corrupt file)");
    }
    std::error_code ec;
    m_FileSize = std::filesystem::file_size(fileName, ec);
    const std::string group = "/TransformGroup";
    if (H5Lexists(m_File.get(), group.c_str(), H5P_DEFAULT) <= 0)
    {
      cfThrowMacro(fileName << ": not an ITK transform file (no " << group << " group)");
    }
    HDF5Handle g(H5Gopen2(m_File.get(), group.c_str(), H5P_DEFAULT), H5Gclose);
    H5G_info_t info;
    if (!g.ok() || H5Gget_info(g.get(), &info) < 0)
    {
      this->Fail(group, "not a readable group");
    }
    if (info.nlinks != 1)
    {
      ThrowTransformCount(fileName, info.nlinks);
    }
    const std::string transform = group + "/0";
    const std::string type = this->TransformType(transform + "/TransformType");
    if (!IsTransformType(type, expected))
    {
      ThrowNotOurTransform(fileName, type, expected);
    }
    const auto fixed = this->Parameters(transform + "/TransformFixedParameters");
    const auto parameters = this->Parameters(transform + "/TransformParameters");
    // The counts the fixed parameters imply (the grid and its active nodes), before ITK allocates for them.
    auto check = OctreeTrilinearTransform::New();
    try
    {
      check->SetFixedParameters(this->Read(transform + "/TransformFixedParameters", fixed));
    }
    catch (const itk::ExceptionObject & e)
    {
      this->Fail(transform + "/TransformFixedParameters", e.GetDescription());
    }
    if (parameters != check->GetNumberOfParameters())
    {
      this->Fail(transform + "/TransformParameters",
                 std::to_string(parameters) + " values, " + std::to_string(check->GetNumberOfParameters()) +
                   " expected by the transform's fixed parameters");
    }
  }

private:
  [[noreturn]] void
  Fail(const std::string & path, const std::string & problem) const
  {
    cfThrowMacro(m_FileName << ": " << path << ": " << problem);
  }

  HDF5Id
  Open(const std::string & path) const
  {
    if (H5Lexists(m_File.get(), path.c_str(), H5P_DEFAULT) <= 0)
    {
      this->Fail(path, "missing");
    }
    const HDF5Id d = H5Dopen2(m_File.get(), path.c_str(), H5P_DEFAULT);
    if (d < 0)
    {
      this->Fail(path, "not a dataset");
    }
    return d;
  }

  std::uint64_t
  Count(const std::string & path, HDF5Id dataset) const
  {
    try
    {
      return CheckedHDF5ValueCount(dataset, m_FileSize);
    }
    catch (const std::runtime_error & e)
    {
      this->Fail(path, e.what());
    }
  }

  std::string
  TransformType(const std::string & path) const
  {
    HDF5Handle d(this->Open(path), H5Dclose);
    HDF5Handle type(H5Dget_type(d.get()), H5Tclose);
    // ITK reads one string: the whole dataset into one element.
    const std::uint64_t count = this->Count(path, d.get());
    if (count != 1)
    {
      this->Fail(path, std::to_string(count) + " values, one string expected");
    }
    if (H5Tis_variable_str(type.get()) > 0)
    {
      // The string lies in HDF5's global heap, which HDF5 trusts: checked before HDF5 (ours, then ITK's) reads it.
      const haddr_t offset = H5Dget_offset(d.get());
      if (offset == HADDR_UNDEF)
      {
        this->Fail(path, "a variable-length string without contiguous storage (ITK writes one)");
      }
      const std::string damage = CheckHDF5VariableLengthData(m_FileName, offset, count);
      if (!damage.empty())
      {
        cfThrowMacro(m_FileName << ": damaged HDF5 file (" << path << ": " << damage << ")");
      }
    }
    HDF5String value;
    try
    {
      value = ReadHDF5String(type.get(), m_FileSize, [&](HDF5Id mem, void * buffer) {
        return H5Dread(d.get(), mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer);
      });
    }
    catch (const std::runtime_error & e)
    {
      this->Fail(path, e.what());
    }
    if (value.Null)
    {
      this->Fail(path, "a variable-length string stored as null (damaged file)");
    }
    return value.Value;
  }

  /** The number of values of a parameter dataset: floating point, one dimension, backed by the file's bytes. */
  std::uint64_t
  Parameters(const std::string & path) const
  {
    HDF5Handle d(this->Open(path), H5Dclose);
    HDF5Handle type(H5Dget_type(d.get()), H5Tclose);
    HDF5Handle space(H5Dget_space(d.get()), H5Sclose);
    if (H5Tget_class(type.get()) != H5T_FLOAT)
    {
      this->Fail(path, "not a floating-point dataset");
    }
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank != 1)
    {
      this->Fail(path, std::to_string(rank) + " dimensions, one expected");
    }
    const std::uint64_t count = this->Count(path, d.get());
    try
    {
      ResourceLimits::CheckAllocation(ResourceLimits::SaturatingBytes({ count }, sizeof(double)),
                                      m_FileName + ": " + path);
    }
    catch (const std::length_error & e)
    {
      cfThrowMacro(e.what());
    }
    return count;
  }

  OctreeTrilinearTransform::FixedParametersType
  Read(const std::string & path, std::uint64_t count) const
  {
    HDF5Handle                                    d(this->Open(path), H5Dclose);
    OctreeTrilinearTransform::FixedParametersType values(static_cast<unsigned int>(count));
    if (count > 0 && H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data_block()) < 0)
    {
      this->Fail(path, "cannot be read (truncated or corrupt file)");
    }
    return values;
  }

  std::string   m_FileName;
  HDF5Handle    m_File;
  std::uint64_t m_FileSize{ 0 };
};

/** The HDF5 structure (CheckHDF5File), then what ITK will read (HDF5TransformFileCheck), for a file HDF5 reads: a
 * .h5 or .hdf5 name, or HDF5's signature under any name (ITK's HDF5 transform IO takes a file by its content). */
void
CheckHDF5TransformFile(const std::string & fileName, const std::string & expected)
{
  const auto extension = std::filesystem::path(fileName).extension().string();
  const bool hdf5 = H5Fis_hdf5(fileName.c_str()) > 0;
  if (!hdf5 && extension != ".h5" && extension != ".hdf5")
  {
    return;
  }
  if (!hdf5)
  {
    cfThrowMacro(fileName << ": not an HDF5 file");
  }
  const std::string damage = CheckHDF5File(fileName);
  if (!damage.empty())
  {
    cfThrowMacro(fileName << ": damaged HDF5 file (" << damage << ")");
  }
  const HDF5TransformFileCheck check(fileName, expected);
}
} // namespace

OctreeTrilinearTransform::Pointer
OctreeTrilinearTransform::ReadFromFile(const std::string & fileName)
{
  RegisterWithTransformFactory();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(fileName, ec))
  {
    cfThrowMacro(fileName << ": no such transform file");
  }
  const std::string expected = Self::New()->GetTransformTypeAsString();
  CheckTextTransformTypes(fileName, expected);
  // Off for ITK's read too: its HDF5 C++ layer would print HDF5's error stack before throwing.
  HDF5ErrorSilencer silence;
  CheckHDF5TransformFile(fileName, expected);
  auto           reader = itk::TransformFileReaderTemplate<double>::New();
  CapturedStderr capture;
  reader->SetFileName(fileName);
  try
  {
    reader->Update();
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string printed = capture.Take();
    // ITK's text spans lines ("Could not create Transform IO object ... Tried to create one of the following:")
    // and the transform's own checks do not know the file.
    std::string cause = OneLine(e.GetDescription());
    const auto  prefix = cause.find("): ");
    if (cause.rfind("ITK ERROR: ", 0) == 0 && prefix != std::string::npos)
    {
      cause = cause.substr(prefix + 3);
    }
    cfThrowMacro(fileName << ": cannot read the transform (" << cause
                          << (printed.empty() ? std::string() : "; the reader printed: " + printed) << ")");
  }
  catch (const std::exception & e)
  {
    const std::string printed = capture.Take();
    cfThrowMacro(fileName << ": cannot read the transform (" << OneLine(e.what())
                          << (printed.empty() ? std::string() : "; the reader printed: " + printed) << ")");
  }
  const std::string printed = capture.Take();
  if (!printed.empty())
  {
    // The file was read, but HDF5 or ITK complained on the way: do not trust it.
    cfThrowMacro(fileName << ": the transform reader reported an error (" << printed << ")");
  }
  const auto list = reader->GetTransformList();
  if (list == nullptr || list->size() != 1)
  {
    cfThrowMacro(fileName << ": holds " << (list == nullptr ? 0 : list->size())
                          << " transforms; one OctreeTrilinearTransform was expected");
  }
  Pointer transform = dynamic_cast<Self *>(list->front().GetPointer());
  if (transform.IsNull())
  {
    cfThrowMacro(fileName << ": holds a " << list->front()->GetNameOfClass() << ", not a cf::OctreeTrilinearTransform");
  }
  return transform;
}

void
OctreeTrilinearTransform::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "GridOrigin: " << m_Origin << '\n';
  os << indent << "GridSide: " << m_Side << '\n';
  os << indent << "NumberOfLevels: " << m_Levels.size() << '\n';
  for (size_t l = 0; l < m_Levels.size(); ++l)
  {
    os << indent << "Level " << l << ": " << m_Levels[l].Cells << " cells per axis of " << m_Levels[l].CellSize
       << " mm, " << m_Levels[l].ActiveNodes.size() << " active nodes\n";
  }
  os << indent << "Similarity:\n";
  m_Similarity->Print(os, indent.GetNextIndent());
}
} // namespace cf
