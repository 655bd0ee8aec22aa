// The test helper itself: every other test trusts its ground truth and its ARI.
#include <gtest/gtest.h>

#include <cmath>

#include "synthetic.h"

namespace affordpcl::synthetic {
namespace {

TEST(AdjustedRandIndex, KnownValues) {
  const std::vector<int> a = {0, 0, 0, 1, 1, 1};
  EXPECT_DOUBLE_EQ(adjusted_rand_index(a, a), 1.0);
  EXPECT_DOUBLE_EQ(adjusted_rand_index(a, {5, 5, 5, 2, 2, 2}), 1.0) << "label names do not matter";
  // The textbook example (scikit-learn's adjusted_rand_score gives 0.2424...).
  EXPECT_NEAR(adjusted_rand_index(a, {0, 0, 1, 1, 2, 2}), 0.8 / 3.3, 1e-12);
  // Everything merged into one cluster scores 0 against two true groups.
  EXPECT_NEAR(adjusted_rand_index(a, {0, 0, 0, 0, 0, 0}), 0.0, 1e-12);
}

TEST(AdjustedRandIndex, NearZeroForRandomLabels) {
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> label(0, 3);
  std::vector<int> a(5000), b(5000);
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = label(rng), b[i] = label(rng);
  EXPECT_NEAR(adjusted_rand_index(a, b), 0.0, 0.01);
}

TEST(Render, GroundTruthIsConsistent) {
  const Cloud cloud = render(tabletop());
  ASSERT_EQ(cloud.size(), 320u * 240u);
  EXPECT_TRUE(cloud.view().organized());
  std::size_t missing = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const bool finite = cloud.view().finite(i);
    EXPECT_EQ(finite, cloud.labels[i] != kNoHit) << "pixel " << i;
    if (!finite) {
      ++missing;
      continue;
    }
    EXPECT_GT(cloud.point(i).z(), 0.0f) << "in front of the sensor";
    if (cloud.is_plane(i)) {
      EXPECT_LT(cloud.plane_distance(i, cloud.labels[i]), 1e-5f);
    }
  }
  // The frame shows sky above the floor's far edge, the table and all four objects.
  EXPECT_GT(missing, 0u);
  EXPECT_EQ(cloud.object_labels().size(), 4u);
  for (int label : cloud.object_labels()) EXPECT_GT(cloud.with_label(label).size(), 300u);
  // Planes follow the convention of the core: unit normal, d >= 0.
  for (const auto& p : cloud.planes) {
    EXPECT_NEAR(p.head<3>().norm(), 1.0f, 1e-6f);
    EXPECT_GE(p[3], 0.0f);
  }
}

TEST(Render, LooksAtTheTarget) {
  Scene scene;
  scene.look_at({0, -1, 1}, {0, 0, 0});
  // The target is on the optical axis, sqrt(2) m ahead; world "up" is image "up" (-y).
  const Eigen::Vector3f target = scene.camera_from_world * Eigen::Vector3f(0, 0, 0);
  EXPECT_LT((target - Eigen::Vector3f(0, 0, std::sqrt(2.0f))).norm(), 1e-5f);
  const Eigen::Vector3f up = scene.camera_from_world.linear() * Eigen::Vector3f::UnitZ();
  EXPECT_LT(up.y(), 0.0f);
  EXPECT_NEAR(up.x(), 0.0f, 1e-6f);
}

TEST(SampleSurfaces, PlanePointsLieOnTheirPlanesAndNoiseIsSeeded) {
  const Cloud clean = sample_surfaces(table_and_wall(), 0.01f);
  for (std::size_t i = 0; i < clean.size(); ++i)
    if (clean.is_plane(i)) {
      EXPECT_LT(clean.plane_distance(i, clean.labels[i]), 1e-5f);
    }
  const Cloud a = sample_surfaces(table_and_wall(), 0.01f, 0.002f, 3);
  const Cloud b = sample_surfaces(table_and_wall(), 0.01f, 0.002f, 3);
  EXPECT_EQ(a.points, b.points);
  double sum2 = 0;
  for (std::size_t i = 0; i < a.points.size(); ++i) sum2 += std::pow(a.points[i] - clean.points[i], 2);
  EXPECT_NEAR(std::sqrt(sum2 / a.points.size()), 0.002, 0.0002) << "noise std per axis";
}

}  // namespace
}  // namespace affordpcl::synthetic
