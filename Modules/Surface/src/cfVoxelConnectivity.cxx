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
OuterSkinMaskInPlace(VoxelVolume & vol, const std::array<unsigned int, 3> & openingRadius, bool fillCavities,
                     const std::function<void(float)> & progress, const ThinPartRule & thinParts)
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
  if (openingRadius[0] > 0 || openingRadius[1] > 0 || openingRadius[2] > 0)
  {
    using MaskImageType = itk::Image<unsigned char, 3>;
    using BallType = itk::BinaryBallStructuringElement<unsigned char, 3>;
    // Fine grids (a 0.45 mm scan) are opened on blocks of voxels, each tissue when half of it is: the opening only has
    // to tell thin parts from the head, and its cost grows with the ball's size in voxels.
    std::array<std::int64_t, 3> factor, coarseSize;
    BallType::SizeType          radius;
    for (unsigned a = 0; a < 3; ++a)
    {
      factor[a] = std::max<std::int64_t>(1, openingRadius[a] / 2);
      radius[a] = static_cast<itk::SizeValueType>(
        std::lround(static_cast<double>(openingRadius[a]) / static_cast<double>(factor[a])));
      coarseSize[a] = (vol.Size[a] + factor[a] - 1) / factor[a];
    }
    const bool              blocks = factor[0] > 1 || factor[1] > 1 || factor[2] > 1;
    auto                    mask = MaskImageType::New();
    MaskImageType::SizeType size;
    for (unsigned a = 0; a < 3; ++a)
    {
      size[a] = static_cast<itk::SizeValueType>(coarseSize[a]);
    }
    mask->SetRegions(MaskImageType::RegionType(size));
    const std::int64_t cn = coarseSize[0] * coarseSize[1] * coarseSize[2];
    auto               cellOf = [&](std::int64_t i) {
      const std::int64_t x = i % vol.Size[0], y = (i / vol.Size[0]) % vol.Size[1], z = i / (vol.Size[0] * vol.Size[1]);
      return x / factor[0] + coarseSize[0] * (y / factor[1] + coarseSize[1] * (z / factor[2]));
    };
    if (blocks)
    {
      mask->Allocate();
      std::vector<std::uint32_t> tissue(static_cast<size_t>(cn), 0), total(static_cast<size_t>(cn), 0);
      for (std::int64_t i = 0; i < n; ++i)
      {
        const auto c = static_cast<size_t>(cellOf(i));
        tissue[c] += d[i] == 1;
        ++total[c];
      }
      for (std::int64_t c = 0; c < cn; ++c)
      {
        mask->GetBufferPointer()[c] = 2 * tissue[static_cast<size_t>(c)] >= total[static_cast<size_t>(c)] ? 1 : 0;
      }
    }
    else
    {
      // The caller's buffer seen as an ITK image, not copied and not owned.
      mask->GetPixelContainer()->SetImportPointer(d, static_cast<itk::SizeValueType>(n), false);
    }
    BallType ball;
    ball.SetRadius(radius);
    ball.CreateStructuringElement();
    auto opening = itk::BinaryMorphologicalOpeningImageFilter<MaskImageType, MaskImageType, BallType>::New();
    opening->SetInput(mask);
    opening->SetKernel(ball);
    opening->SetForegroundValue(1);
    opening->SetBackgroundValue(0);
    opening->Update();
    auto        opened = opening->GetOutput();
    VoxelVolume ov{ opened->GetBufferPointer(), coarseSize };
    auto        parts = FindComponents(ov, 1, 4, VoxelConnectivity::Full);
    if (!parts.empty())
    {
      FloodFill(ov, { parts.front().Seed }, 4, 1, VoxelConnectivity::Full);
      for (std::int64_t i = 0; i < cn; ++i)
      {
        ov.Data[i] = ov.Data[i] == 1 ? 1 : 0;
      }
      // Put back what the opening shaved off within its radius of the kept part.
      auto dilate = itk::BinaryDilateImageFilter<MaskImageType, MaskImageType, BallType>::New();
      dilate->SetInput(opened);
      dilate->SetKernel(ball);
      dilate->SetForegroundValue(1);
      dilate->Update();
      const std::uint8_t * grownCells = dilate->GetOutput()->GetBufferPointer();
      auto                 grown = [&](std::int64_t i) { return grownCells[blocks ? cellOf(i) : i]; };
      if (!thinParts.FarFromHead && !thinParts.TooLarge)
      {
        for (std::int64_t i = 0; i < n; ++i)
        {
          d[i] = (d[i] == 1 && grown(i) == 1) ? 1 : 0;
        }
      }
      else
      {
        // Of the thin parts (tissue the opening took away, beyond its radius of the kept part) only those that reach
        // far from the head or are too large to be an ear go: a head-rest, a tube, a wire; ears and nostril rims stay.
        // States: 5 thin part, 6 being sized, 7 put-back rim (within the radius of the kept part, not in it), 8 gone.
        const auto *              keptCells = ov.Data;
        std::vector<std::int64_t> seeds;
        for (std::int64_t i = 0; i < n; ++i)
        {
          if (d[i] != 1)
          {
            continue;
          }
          if (grown(i) == 0)
          {
            d[i] = 5;
            if (thinParts.FarFromHead && thinParts.FarFromHead(i))
            {
              seeds.push_back(i);
            }
          }
          else if (keptCells[blocks ? cellOf(i) : i] != 1)
          {
            d[i] = 7;
          }
        }
        if (thinParts.TooLarge)
        {
          for (const auto & part : FindComponents(vol, 5, 6, VoxelConnectivity::Full))
          {
            FloodFill(vol, { part.Seed }, 6, thinParts.TooLarge(part) ? 8 : 5, VoxelConnectivity::Full);
          }
        }
        FloodFill(vol, seeds, 5, 8, VoxelConnectivity::Full);
        // The rim a removed part leaves where it met the head (the head-rest's foot) goes with it, as far as the rim
        // reaches: the opening's radius.
        std::vector<std::int64_t> front;
        for (std::int64_t i = 0; i < n; ++i)
        {
          if (d[i] == 8)
          {
            front.push_back(i);
          }
        }
        const unsigned int steps = *std::max_element(openingRadius.begin(), openingRadius.end());
        for (unsigned int step = 0; step < steps && !front.empty(); ++step)
        {
          std::vector<std::int64_t> next;
          for (const std::int64_t i : front)
          {
            ForEachNeighbour(vol, i, VoxelConnectivity::Full, [&](std::int64_t m) {
              if (d[m] == 7)
              {
                d[m] = 8;
                next.push_back(m);
              }
            });
          }
          front.swap(next);
        }
        for (std::int64_t i = 0; i < n; ++i)
        {
          d[i] = d[i] == 8 ? 0 : (d[i] == 5 || d[i] == 7 ? 1 : d[i]);
        }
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
