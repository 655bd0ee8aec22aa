#include "affordpcl/filters.h"

#include <algorithm>

#include "affordpcl/voxel_hash.h"

namespace affordpcl {

VoxelGrid voxel_grid(const PointsView& points, const ColorsView& colors, const Indices& indices,
                     float leaf_size) {
  require(leaf_size > 0.0f, "leaf_size must be positive");
  VoxelGrid grid;
  if (indices.empty()) return grid;

  VoxelHash hash(points[indices.front()], leaf_size, indices.size() / 4);
  grid.voxel_of.resize(indices.size());
  std::vector<double> sums;        // x, y, z, r, g, b, count per voxel
  for (std::size_t k = 0; k < indices.size(); ++k) {
    const int v = hash.cell_of(points[indices[k]]);
    grid.voxel_of[k] = v;
    if (static_cast<std::size_t>(v) * 7 >= sums.size()) sums.resize(sums.size() + 7, 0.0);
    double* s = &sums[7 * v];
    const float* p = points.data + 3 * indices[k];
    s[0] += p[0];
    s[1] += p[1];
    s[2] += p[2];
    if (!colors.empty()) {
      const std::uint8_t* c = colors[indices[k]];
      s[3] += c[0];
      s[4] += c[1];
      s[5] += c[2];
    }
    s[6] += 1.0;
  }
  const std::size_t n = hash.size();
  grid.centroids.resize(3 * n);
  if (!colors.empty()) grid.colors.resize(3 * n);
  for (std::size_t v = 0; v < n; ++v) {
    const double* s = &sums[7 * v];
    for (int a = 0; a < 3; ++a) {
      grid.centroids[3 * v + a] = static_cast<float>(s[a] / s[6]);
      if (!colors.empty())
        grid.colors[3 * v + a] = static_cast<std::uint8_t>(std::lround(s[3 + a] / s[6]));
    }
  }
  return grid;
}

VoxelMembers::VoxelMembers(const VoxelGrid& grid, const Indices& indices)
    : members_(grid.voxels()) {
  for (std::size_t k = 0; k < indices.size(); ++k) members_[grid.voxel_of[k]].push_back(indices[k]);
}

Indices VoxelMembers::expand(const Indices& voxels) const {
  Indices out;
  for (int v : voxels) out.insert(out.end(), members_[v].begin(), members_[v].end());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace affordpcl
