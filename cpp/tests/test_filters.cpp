// The voxel grid: partition of the points into cubes, centroids and mean colours.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <tuple>

#include "affordpcl/filters.h"
#include "synthetic.h"

namespace affordpcl::synthetic {
namespace {

using Cell = std::tuple<long, long, long>;

// The cell of p in a grid of side leaf anchored at origin, computed independently
// (in double) from the implementation.
Cell cell_of(const Eigen::Vector3f& p, const Eigen::Vector3f& origin, float leaf) {
  const Eigen::Vector3d q = (p.cast<double>() - origin.cast<double>()) / leaf;
  return {std::lround(std::floor(q.x())), std::lround(std::floor(q.y())), std::lround(std::floor(q.z()))};
}

// A colourful blob: random points, every colour channel varying.
Cloud colourful_blob(int n, unsigned seed) {
  Cloud cloud = gaussian_blob({0.1f, -0.05f, 0.9f}, 0.05f, n, seed);
  std::mt19937 rng(seed + 1);
  std::uniform_int_distribution<int> channel(0, 255);
  for (auto& c : cloud.colors) c = static_cast<std::uint8_t>(channel(rng));
  return cloud;
}

TEST(VoxelGrid, PartitionMatchesTheCubicCells) {
  const Cloud cloud = colourful_blob(5000, 1);
  const Indices all = finite_indices(cloud.view());
  const float leaf = 0.01f;
  const VoxelGrid grid = voxel_grid(cloud.view(), cloud.color_view(), all, leaf);
  ASSERT_EQ(grid.voxel_of.size(), all.size());
  // The grid is anchored at the first point: two points share a voxel exactly
  // when they share a cell of that grid.
  std::map<Cell, int> voxel_of_cell;
  for (std::size_t k = 0; k < all.size(); ++k) {
    const Cell cell = cell_of(cloud.point(all[k]), cloud.point(all[0]), leaf);
    const auto [it, inserted] = voxel_of_cell.emplace(cell, grid.voxel_of[k]);
    EXPECT_EQ(it->second, grid.voxel_of[k]) << "point " << k << " split from its cell";
  }
  EXPECT_EQ(grid.voxels(), voxel_of_cell.size()) << "one voxel per occupied cell";
}

TEST(VoxelGrid, CentroidsAndColoursAreMeans) {
  const Cloud cloud = colourful_blob(3000, 2);
  const Indices all = finite_indices(cloud.view());
  const VoxelGrid grid = voxel_grid(cloud.view(), cloud.color_view(), all, 0.02f);
  std::vector<Eigen::Vector3d> sum(grid.voxels(), Eigen::Vector3d::Zero()), rgb = sum;
  std::vector<int> count(grid.voxels(), 0);
  for (std::size_t k = 0; k < all.size(); ++k) {
    const int v = grid.voxel_of[k];
    ASSERT_GE(v, 0);
    ASSERT_LT(static_cast<std::size_t>(v), grid.voxels());
    sum[v] += cloud.point(all[k]).cast<double>();
    const std::uint8_t* c = &cloud.colors[3 * all[k]];
    rgb[v] += Eigen::Vector3d(c[0], c[1], c[2]);
    ++count[v];
  }
  ASSERT_EQ(grid.colors.size(), 3 * grid.voxels());
  for (std::size_t v = 0; v < grid.voxels(); ++v) {
    ASSERT_GT(count[v], 0) << "voxel " << v << " holds no point";
    const Eigen::Vector3f centroid = Eigen::Vector3f::Map(&grid.centroids[3 * v]);
    EXPECT_LT((centroid.cast<double>() - sum[v] / count[v]).norm(), 1e-6);
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR(grid.colors[3 * v + a], rgb[v][a] / count[v], 0.5 + 1e-9) << "voxel " << v;
  }
}

TEST(VoxelGrid, OnlyTheGivenIndicesAndNoColoursWhenAbsent) {
  const Cloud cloud = colourful_blob(2000, 3);
  Indices even;
  for (std::size_t i = 0; i < cloud.size(); i += 2) even.push_back(static_cast<int>(i));
  const VoxelGrid grid = voxel_grid(cloud.view(), {}, even, 0.01f);
  EXPECT_EQ(grid.voxel_of.size(), even.size());
  EXPECT_TRUE(grid.colors.empty());
  // Coarser than the blob: everything in a handful of voxels.
  EXPECT_LE(voxel_grid(cloud.view(), {}, even, 1.0f).voxels(), 8u);
  EXPECT_EQ(voxel_grid(cloud.view(), {}, {}, 0.01f).voxels(), 0u);
}

TEST(VoxelGrid, FullSceneShrinksToAboutOnePointPerVoxel) {
  // A 5 mm grid over 5 mm samples: close to one point per voxel.
  const Cloud cloud = sample_surfaces(table_and_wall(), 0.005f);
  const VoxelGrid grid = voxel_grid(cloud.view(), cloud.color_view(), finite_indices(cloud.view()), 0.005f);
  EXPECT_GT(grid.voxels(), cloud.size() / 2);
  EXPECT_LE(grid.voxels(), cloud.size());
}

TEST(VoxelGrid, InvalidInputThrows) {
  const Cloud cloud = colourful_blob(100, 4);
  const Indices all = finite_indices(cloud.view());
  EXPECT_THROW(voxel_grid(cloud.view(), {}, all, 0.0f), InvalidArgument);
  EXPECT_THROW(voxel_grid(cloud.view(), {}, all, -0.01f), InvalidArgument);
  // 20 km at 1 cm is more than the 2^20 cells per axis the hash can key.
  const std::vector<float> far = {0, 0, 0, 20000, 0, 0};
  EXPECT_THROW(voxel_grid(PointsView{far.data(), 2, 2, 1}, {}, {0, 1}, 0.01f), InvalidArgument);
}

}  // namespace
}  // namespace affordpcl::synthetic
