#include "cfVoxelConnectivity.h"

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
} // namespace cf
