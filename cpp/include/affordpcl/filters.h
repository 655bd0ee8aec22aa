// Point filters that run before segmentation: voxel-grid down-sampling.
#pragma once

#include <vector>

#include "affordpcl/cloud.h"

namespace affordpcl {

/// A voxel grid over a subset of a cloud: one centroid per occupied voxel, and
/// for every input point the voxel it fell into, so results computed on the
/// centroids can be mapped back to the full-resolution points.
struct VoxelGrid {
  std::vector<float> centroids;        ///< float[voxels][3]
  std::vector<std::uint8_t> colors;    ///< uint8[voxels][3] mean colour (empty without colours)
  std::vector<int> voxel_of;           ///< voxel number of indices[k], for each k
  std::size_t voxels() const { return centroids.size() / 3; }
};

/// The input points each voxel holds, to map results on centroids back to them.
class VoxelMembers {
 public:
  /// `indices` are those the grid was built from.
  VoxelMembers(const VoxelGrid& grid, const Indices& indices);
  /// The input points of the given voxels, ascending.
  Indices expand(const Indices& voxels) const;

 private:
  std::vector<Indices> members_;
};

/// Buckets points[indices] into cubes of side leaf_size (metres).
/// Requires leaf_size > 0 and finite points at the given indices.
VoxelGrid voxel_grid(const PointsView& points, const ColorsView& colors, const Indices& indices,
                     float leaf_size);

}  // namespace affordpcl
