#include "cfVoxelConnectivity.h"

#include "itkBinaryBallStructuringElement.h"
#include "itkBinaryDilateImageFilter.h"
#include "itkBinaryMorphologicalOpeningImageFilter.h"
#include "itkImage.h"

#include <algorithm>
#include <deque>

namespace cf
{
namespace
{
// Calls f(neighbourIndex) for the in-volume neighbours of voxel `idx`.
template <typename F>
inline void
ForEachNeighbour(const VoxelVolume & v, std::int64_t idx, VoxelConnectivity c, F && f)
{
  const std::int64_t nx = v.Size[0], ny = v.Size[1], nz = v.Size[2];
  const std::int64_t i = idx % nx, j = (idx / nx) % ny, k = idx / (nx * ny);
  if (c == VoxelConnectivity::Face)
  {
    if (i > 0)
      f(idx - 1);
    if (i + 1 < nx)
      f(idx + 1);
    if (j > 0)
      f(idx - nx);
    if (j + 1 < ny)
      f(idx + nx);
    if (k > 0)
      f(idx - nx * ny);
    if (k + 1 < nz)
      f(idx + nx * ny);
    return;
  }
  for (std::int64_t dk = -1; dk <= 1; ++dk)
  {
    if (k + dk < 0 || k + dk >= nz)
      continue;
    for (std::int64_t dj = -1; dj <= 1; ++dj)
    {
      if (j + dj < 0 || j + dj >= ny)
        continue;
      for (std::int64_t di = -1; di <= 1; ++di)
      {
        if ((di | dj | dk) == 0 || i + di < 0 || i + di >= nx)
          continue;
        f(idx + di + nx * (dj + ny * dk));
      }
    }
  }
}

template <typename Visit>
std::int64_t
Fill(VoxelVolume & volume, const std::vector<std::int64_t> & seeds, std::uint8_t from, std::uint8_t to,
     VoxelConnectivity connectivity, Visit && visit)
{
  if (from == to)
  {
    return 0;
  }
  // Breadth-first: the queue holds only the advancing front (about a slice), where a depth-first stack can
  // grow to most of the region (hundreds of MB for the background of a 512×512×300 CT).
  std::uint8_t *           d = volume.Data;
  std::deque<std::int64_t> queue;
  std::int64_t             count = 0;
  for (std::int64_t s : seeds)
  {
    if (d[s] == from)
    {
      d[s] = to;
      ++count;
      visit(s);
      queue.push_back(s);
    }
  }
  while (!queue.empty())
  {
    const std::int64_t idx = queue.front();
    queue.pop_front();
    ForEachNeighbour(volume, idx, connectivity, [&](std::int64_t n) {
      if (d[n] == from)
      {
        d[n] = to;
        ++count;
        visit(n);
        queue.push_back(n);
      }
    });
  }
  return count;
}
} // namespace

std::int64_t
FloodFill(VoxelVolume & volume, const std::vector<std::int64_t> & seeds, std::uint8_t from, std::uint8_t to,
          VoxelConnectivity connectivity)
{
  return Fill(volume, seeds, from, to, connectivity, [](std::int64_t) {});
}

std::vector<VoxelComponent>
FindComponents(VoxelVolume & volume, std::uint8_t value, std::uint8_t visited, VoxelConnectivity connectivity)
{
  std::vector<VoxelComponent> components;
  const std::int64_t          n = volume.NumberOfVoxels();
  for (std::int64_t idx = 0; idx < n; ++idx)
  {
    if (volume.Data[idx] == value)
    {
      VoxelComponent        c;
      std::array<double, 3> sum{ { 0.0, 0.0, 0.0 } };
      const std::int64_t    nx = volume.Size[0], ny = volume.Size[1];
      c.Seed = idx;
      c.Bounds = { { nx, -1, ny, -1, volume.Size[2], -1 } };
      c.Size = Fill(volume, { idx }, value, visited, connectivity, [&](std::int64_t m) {
        const std::int64_t ijk[3] = { m % nx, (m / nx) % ny, m / (nx * ny) };
        for (int a = 0; a < 3; ++a)
        {
          sum[a] += static_cast<double>(ijk[a]);
          c.Bounds[2 * a] = std::min(c.Bounds[2 * a], ijk[a]);
          c.Bounds[2 * a + 1] = std::max(c.Bounds[2 * a + 1], ijk[a]);
        }
      });
      for (int a = 0; a < 3; ++a)
      {
        c.Centroid[a] = sum[a] / static_cast<double>(c.Size);
      }
      components.push_back(c);
    }
  }
  std::stable_sort(components.begin(), components.end(), [](const VoxelComponent & a, const VoxelComponent & b) {
    return a.Size > b.Size;
  });
  return components;
}

std::int64_t
GrowLabels(VoxelVolume & volume, const std::vector<std::uint8_t> & labels, std::uint8_t unassigned,
           VoxelConnectivity connectivity)
{
  std::uint8_t *           d = volume.Data;
  const std::int64_t       n = volume.NumberOfVoxels();
  std::vector<bool>        isLabel(256, false);
  std::deque<std::int64_t> queue;
  for (auto l : labels)
  {
    isLabel[l] = true;
  }
  for (std::int64_t idx = 0; idx < n; ++idx)
  {
    if (isLabel[d[idx]])
    {
      // Only voxels on the front need to be queued.
      bool front = false;
      ForEachNeighbour(volume, idx, connectivity, [&](std::int64_t m) { front = front || d[m] == unassigned; });
      if (front)
      {
        queue.push_back(idx);
      }
    }
  }
  std::int64_t count = 0;
  while (!queue.empty())
  {
    const std::int64_t idx = queue.front();
    queue.pop_front();
    const std::uint8_t label = d[idx];
    ForEachNeighbour(volume, idx, connectivity, [&](std::int64_t m) {
      if (d[m] == unassigned)
      {
        d[m] = label;
        ++count;
        queue.push_back(m);
      }
    });
  }
  return count;
}

std::int64_t
OuterSkinMaskInPlace(VoxelVolume & vol, unsigned int openingRadius, bool fillCavities,
                     const std::function<void(float)> & progress)
{
  auto report = [&progress](float f) {
    if (progress)
    {
      progress(f);
    }
  };
  const std::int64_t n = vol.NumberOfVoxels();
  std::uint8_t *     d = vol.Data;
  // States: 0 background, 1 tissue, 2 kept component, 3 reached from outside, 4 other tissue.
  if (openingRadius > 0)
  {
    using MaskImageType = itk::Image<unsigned char, 3>;
    using BallType = itk::BinaryBallStructuringElement<unsigned char, 3>;
    // The caller's buffer seen as an ITK image, not copied and not owned.
    auto                    mask = MaskImageType::New();
    MaskImageType::SizeType size;
    for (unsigned a = 0; a < 3; ++a)
    {
      size[a] = static_cast<itk::SizeValueType>(vol.Size[a]);
    }
    mask->SetRegions(MaskImageType::RegionType(size));
    mask->GetPixelContainer()->SetImportPointer(d, static_cast<itk::SizeValueType>(n), false);
    BallType ball;
    ball.SetRadius(openingRadius);
    ball.CreateStructuringElement();
    auto opening = itk::BinaryMorphologicalOpeningImageFilter<MaskImageType, MaskImageType, BallType>::New();
    opening->SetInput(mask);
    opening->SetKernel(ball);
    opening->SetForegroundValue(1);
    opening->SetBackgroundValue(0);
    opening->Update();
    auto        opened = opening->GetOutput();
    VoxelVolume ov{ opened->GetBufferPointer(), vol.Size };
    auto        parts = FindComponents(ov, 1, 4, VoxelConnectivity::Full);
    if (!parts.empty())
    {
      FloodFill(ov, { parts.front().Seed }, 4, 1, VoxelConnectivity::Full);
      for (std::int64_t i = 0; i < n; ++i)
      {
        ov.Data[i] = ov.Data[i] == 1 ? 1 : 0;
      }
      // Put back what the opening shaved off within its radius of the kept part.
      auto dilate = itk::BinaryDilateImageFilter<MaskImageType, MaskImageType, BallType>::New();
      dilate->SetInput(opened);
      dilate->SetKernel(ball);
      dilate->SetForegroundValue(1);
      dilate->Update();
      const std::uint8_t * grown = dilate->GetOutput()->GetBufferPointer();
      for (std::int64_t i = 0; i < n; ++i)
      {
        d[i] = (d[i] == 1 && grown[i] == 1) ? 1 : 0;
      }
    }
  }
  report(0.3f);
  auto components = FindComponents(vol, 1, 4, VoxelConnectivity::Full);
  report(0.5f);
  const std::int64_t kept = components.empty() ? 0 : components.front().Size;
  if (!components.empty())
  {
    FloodFill(vol, { components.front().Seed }, 4, 2, VoxelConnectivity::Full);
  }
  for (std::int64_t i = 0; i < n; ++i)
  {
    d[i] = d[i] == 4 ? 0 : d[i];
  }
  if (fillCavities)
  {
    // Face connectivity for the background is the complement of the component's full connectivity: the
    // background cannot leak between two diagonally touching tissue voxels.
    std::vector<std::int64_t> border;
    const auto                nx = vol.Size[0], ny = vol.Size[1], nz = vol.Size[2];
    for (std::int64_t k = 0; k < nz; ++k)
    {
      for (std::int64_t j = 0; j < ny; ++j)
      {
        for (std::int64_t i = 0; i < nx; ++i)
        {
          if (i == 0 || j == 0 || k == 0 || i == nx - 1 || j == ny - 1 || k == nz - 1)
          {
            border.push_back(VoxelIndex(vol, i, j, k));
          }
          else if (i == 1 && nx > 2)
          {
            i = nx - 2; // skip the interior of the row
          }
        }
      }
    }
    FloodFill(vol, border, 0, 3, VoxelConnectivity::Face);
    report(0.9f);
    for (std::int64_t i = 0; i < n; ++i)
    {
      d[i] = d[i] == 3 ? 0 : 1;
    }
  }
  else
  {
    for (std::int64_t i = 0; i < n; ++i)
    {
      d[i] = d[i] == 2 ? 1 : 0;
    }
  }
  report(1.0f);
  return kept;
}
} // namespace cf
