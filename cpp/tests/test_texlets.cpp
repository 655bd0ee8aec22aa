// Texlets: planar patches with a normal toward the sensor and a planarity score.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "affordpcl/texlets.h"
#include "synthetic.h"

namespace affordpcl::synthetic {
namespace {

Eigen::Vector3f vec3(const std::vector<float>& buffer, std::size_t k) {
  return Eigen::Vector3f::Map(&buffer[3 * k]);
}

double angle_deg(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return std::acos(std::clamp<double>(a.normalized().dot(b.normalized()), -1, 1)) * 180 / M_PI;
}

double median(std::vector<float> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// A 20 x 20 cm patch 0.8 m in front of the sensor, tilted arbitrarily but
// facing it (normal within 60 degrees of the line of sight).
class FlatPatch : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937 rng(5);
    do {
      rotation = random_rotation(rng);
    } while (std::abs(rotation.col(2).dot(center.normalized())) < 0.5f);
    cloud = jittered_square(rotation, center, 0.2f, 0.001f, 5, {200, 100, 50});
    // The true normal, turned toward the sensor at the origin.
    normal = rotation.col(2);
    if (normal.dot(-center) < 0) normal = -normal;
  }
  const Eigen::Vector3f center{0.05f, -0.1f, 0.8f};
  Eigen::Matrix3f rotation;
  Eigen::Vector3f normal;
  Cloud cloud;
};

TEST_F(FlatPatch, NormalsMatchThePlaneAndFaceTheSensor) {
  const Texlets t = extract_texlets(cloud.view(), cloud.color_view(), {}, TexletParams{});
  ASSERT_GT(t.size(), 300u);  // 400 cells of 1 cm over the patch, minus slivers at its edges
  for (std::size_t k = 0; k < t.size(); ++k) {
    const Eigen::Vector3f n = vec3(t.normals, k);
    EXPECT_NEAR(n.norm(), 1.0f, 1e-5f);
    EXPECT_LT(angle_deg(n, normal), 2.0) << "texlet " << k;
    EXPECT_GT(n.dot(-vec3(t.positions, k)), 0) << "texlet " << k << " faces away from the sensor";
    // Centroids of points on the plane lie on the plane.
    EXPECT_NEAR(normal.dot(vec3(t.positions, k) - center), 0.0f, 1e-4f);
  }
}

TEST_F(FlatPatch, ViewpointOnTheOtherSideFlipsEveryNormal) {
  TexletParams params;
  const Texlets front = extract_texlets(cloud.view(), {}, {}, params);
  params.viewpoint = center + 0.8f * -normal;  // mirror side of the patch
  const Texlets back = extract_texlets(cloud.view(), {}, {}, params);
  ASSERT_EQ(front.size(), back.size());
  for (std::size_t k = 0; k < front.size(); ++k) {
    EXPECT_EQ(vec3(front.positions, k), vec3(back.positions, k));
    EXPECT_LT((vec3(front.normals, k) + vec3(back.normals, k)).norm(), 1e-6f) << "texlet " << k;
  }
}

TEST_F(FlatPatch, ColoursAreMeanColoursAndAbsentWithoutColours) {
  const Texlets coloured = extract_texlets(cloud.view(), cloud.color_view(), {}, TexletParams{});
  ASSERT_EQ(coloured.colors.size(), 3 * coloured.size());
  for (std::size_t k = 0; k < coloured.size(); ++k)
    EXPECT_LT((vec3(coloured.colors, k) - Eigen::Vector3f(200, 100, 50)).norm(), 1e-3f);
  EXPECT_TRUE(extract_texlets(cloud.view(), {}, {}, TexletParams{}).colors.empty());
}

// With the patch aligned to the cell grid every cell holds a full square of the
// plane, whose planarity (l1 - l0) / l1 is 1 up to sampling noise.
TEST(TexletPlanarity, NearOneForAGridAlignedPlane) {
  const Cloud cloud =
      jittered_square(Eigen::Matrix3f::Identity(), {0, 0, 0.8f}, 0.2f, 0.001f, 3);
  const Texlets t = extract_texlets(cloud.view(), {}, {}, TexletParams{});
  ASSERT_GE(t.size(), 380u);  // 20 x 20 cells
  EXPECT_GT(*std::min_element(t.planarity.begin(), t.planarity.end()), 0.8f);
  EXPECT_GT(median(t.planarity), 0.95);
}

// Every cell of a flat surface is a piece of surface, whatever the surface's
// orientation to the cell grid: the default threshold, meant to drop blobs and
// lines, must keep (almost) all texlets of a tilted plane. A tilted plane cuts
// some cells in thin slivers, which are still flat.
TEST_F(FlatPatch, DefaultThresholdKeepsATiltedPlane) {
  TexletParams every_cell;
  every_cell.min_planarity = 0.0f;
  const Texlets all = extract_texlets(cloud.view(), {}, {}, every_cell);
  const Texlets kept = extract_texlets(cloud.view(), {}, {}, TexletParams{});
  EXPECT_GE(kept.size(), 0.9 * all.size())
      << "median planarity " << median(all.planarity) << " of " << all.size() << " flat cells";
  for (float p : all.planarity) {
    EXPECT_GE(p, 0.0f);
    EXPECT_LE(p, 1.0f + 1e-6f);
  }
}

TEST(TexletPlanarity, HighThresholdDropsABlobButKeepsAPlane) {
  TexletParams params;
  params.min_planarity = 0.5f;
  const Cloud blob = gaussian_blob({0, 0, 0.8f}, 0.02f, 20000, 9);
  const Cloud plane = jittered_square(Eigen::Matrix3f::Identity(), {0, 0, 0.8f}, 0.2f, 0.001f, 3);
  const Texlets blob_kept = extract_texlets(blob.view(), {}, {}, params);
  const Texlets plane_kept = extract_texlets(plane.view(), {}, {}, params);
  params.min_planarity = 0.0f;
  const Texlets blob_all = extract_texlets(blob.view(), {}, {}, params);
  const Texlets plane_all = extract_texlets(plane.view(), {}, {}, params);
  ASSERT_GT(blob_all.size(), 100u);
  // A cell holding a handful of a volume's points can look flat by chance, so
  // only most (not all) of a volume's cells are dropped.
  EXPECT_LT(blob_kept.size(), 0.5 * blob_all.size()) << "a volume is no surface";
  EXPECT_GT(plane_kept.size(), 0.95 * plane_all.size());
  for (float p : blob_kept.planarity) EXPECT_GE(p, 0.5f);
}

TEST(TexletCounts, SumToAtMostThePointsAndRespectMinPoints) {
  const Cloud blob = gaussian_blob({0, 0, 0.8f}, 0.02f, 5000, 2);
  for (int min_points : {3, 5, 20}) {
    TexletParams params;
    params.min_points = min_points;
    params.min_planarity = 0.0f;
    const Texlets t = extract_texlets(blob.view(), {}, {}, params);
    ASSERT_EQ(t.counts.size(), t.size());
    ASSERT_EQ(t.positions.size(), 3 * t.size());
    ASSERT_EQ(t.normals.size(), 3 * t.size());
    EXPECT_LE(std::accumulate(t.counts.begin(), t.counts.end(), 0), static_cast<int>(blob.size()));
    for (int c : t.counts) EXPECT_GE(c, min_points);
  }
}

// Only points[indices] make the texlets: those of the cube in a full scene lie
// on the cube, and together hold no more than its points.
TEST(TexletIndices, OnlyTheSelectedPointsCount) {
  const Cloud cloud = sample_surfaces(table_and_wall(), 0.003f);
  const int cube = kFirstObject + 3;
  const Indices members = cloud.with_label(cube);
  Eigen::Vector3f lo = cloud.point(members[0]), hi = lo;
  for (int i : members) {
    lo = lo.cwiseMin(cloud.point(i));
    hi = hi.cwiseMax(cloud.point(i));
  }
  const Texlets t = extract_texlets(cloud.view(), {}, members, TexletParams{});
  ASSERT_GT(t.size(), 10u);
  EXPECT_LE(std::accumulate(t.counts.begin(), t.counts.end(), 0), static_cast<int>(members.size()));
  for (std::size_t k = 0; k < t.size(); ++k) {
    const Eigen::Vector3f p = vec3(t.positions, k);
    EXPECT_TRUE((p.array() >= lo.array() - 1e-4f).all() && (p.array() <= hi.array() + 1e-4f).all());
  }
}

// ---- cell and point spacing --------------------------------------------------

TEST(TexletCell, GrowsOnASparsePatchAndStaysOnADenseOne) {
  const Eigen::Matrix3f rotation = Eigen::Matrix3f::Identity();
  const Eigen::Vector3f center(0, 0, 0.8f);
  // 1 cm spacing, as a cloud downsampled to 1 cm: about one point per 1 cm cell.
  const Cloud sparse = jittered_square(rotation, center, 0.2f, 0.01f, 3);
  TexletParams fixed;
  fixed.adapt_to_spacing = false;
  EXPECT_LT(extract_texlets(sparse.view(), {}, {}, fixed).size(), 2u);
  const Texlets grown = extract_texlets(sparse.view(), {}, {}, TexletParams{});
  EXPECT_GT(grown.cell_size, 0.01f);
  EXPECT_LT(grown.cell_size, 0.04f);
  EXPECT_GE(grown.size(), 4u) << "a 20 cm square at the grown cell";
  // 2 mm spacing: 25 points per cell, the requested cell is used as it is.
  const Cloud dense = jittered_square(rotation, center, 0.2f, 0.002f, 3);
  const Texlets a = extract_texlets(dense.view(), {}, {}, TexletParams{});
  const Texlets b = extract_texlets(dense.view(), {}, {}, fixed);
  EXPECT_EQ(a.cell_size, 0.01f);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.normals, b.normals);
}

TEST(TexletParams, InvalidParametersThrowAndEmptyInputGivesNothing) {
  const Cloud blob = gaussian_blob({0, 0, 0.8f}, 0.02f, 100, 2);
  auto with = [](auto change) {
    TexletParams params;
    change(params);
    return params;
  };
  const std::vector<TexletParams> invalid = {
      with([](auto& p) { p.cell_size = 0; }),
      with([](auto& p) { p.min_points = 2; }),
      with([](auto& p) { p.min_planarity = -0.1f; }),
      with([](auto& p) { p.min_planarity = 1.1f; }),
  };
  for (std::size_t k = 0; k < invalid.size(); ++k)
    EXPECT_THROW(extract_texlets(blob.view(), {}, {}, invalid[k]), InvalidArgument) << "case " << k;
  EXPECT_EQ(extract_texlets(PointsView{}, {}, {}, TexletParams{}).size(), 0u);
}

}  // namespace
}  // namespace affordpcl::synthetic
