// Plane removal against scenes whose planes are known exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "affordpcl/planes.h"
#include "synthetic.h"

namespace affordpcl::synthetic {
namespace {

constexpr double kMaxAngleDeg = 1.0;
constexpr double kMaxOffset = 0.002;  // metres
// A point this close to two true planes (the wall's foot lies in the table's
// plane) belongs to both geometrically, so recall is measured without such points.
constexpr float kAmbiguous = 0.03f;
// Object points may join a plane only where they really touch it (the foot of
// a box on the table), never from the body of the object.
constexpr float kObjectFoot = 0.02f;

bool same_plane(const Eigen::Vector4f& found, const Eigen::Vector4f& truth) {
  return normal_angle_deg(found, truth) < kMaxAngleDeg && std::abs(found[3] - truth[3]) < kMaxOffset;
}

std::string describe(const Eigen::Vector4f& p) {
  std::ostringstream s;
  s << "(" << p.transpose() << ")";
  return s.str();
}

// Ground-truth points of plane `label` that no other true plane passes near.
Indices unambiguous_points(const Cloud& cloud, int label) {
  Indices out;
  for (int i : cloud.with_label(label)) {
    bool alone = true;
    for (std::size_t q = 0; q < cloud.planes.size(); ++q)
      if (static_cast<int>(q) != label && cloud.plane_distance(i, static_cast<int>(q)) < kAmbiguous)
        alone = false;
    if (alone) out.push_back(i);
  }
  return out;
}

// The contract of a plane-removal result against the truth: every found plane
// is a true one (normalised as documented), every true plane is found, the
// inliers of the found planes matching a true plane cover min_recall of its
// points, and objects contribute only a few points near their feet.
void expect_planes_recovered(const Cloud& cloud, const PlaneRemovalResult& result,
                             double min_recall = 0.99) {
  for (const Plane& p : result.planes) {
    EXPECT_NEAR(p.coefficients.head<3>().norm(), 1.0, 1e-5);
    EXPECT_GE(p.coefficients[3], 0.0f) << "d must be >= 0 (normal toward the sensor)";
    const bool known = std::any_of(cloud.planes.begin(), cloud.planes.end(),
                                   [&](const Eigen::Vector4f& t) { return same_plane(p.coefficients, t); });
    EXPECT_TRUE(known) << "found plane " << describe(p.coefficients) << " matches no true plane";
  }
  for (std::size_t t = 0; t < cloud.planes.size(); ++t) {
    std::set<int> inliers;
    double best_angle = 180, best_offset = 1e9;
    for (const Plane& p : result.planes) {
      best_angle = std::min(best_angle, normal_angle_deg(p.coefficients, cloud.planes[t]));
      best_offset = std::min<double>(best_offset, std::abs(p.coefficients[3] - cloud.planes[t][3]));
      if (same_plane(p.coefficients, cloud.planes[t])) inliers.insert(p.inliers.begin(), p.inliers.end());
    }
    ASSERT_FALSE(inliers.empty()) << "true plane " << t << " " << describe(cloud.planes[t])
                                  << " not found; closest normal " << best_angle << " deg, offset "
                                  << best_offset << " m";
    const Indices truth = unambiguous_points(cloud, static_cast<int>(t));
    const auto hits = std::count_if(truth.begin(), truth.end(), [&](int i) { return inliers.count(i); });
    EXPECT_GE(static_cast<double>(hits) / truth.size(), min_recall)
        << "plane " << t << ": " << hits << " of " << truth.size() << " points among the inliers";

    int object_points = 0;
    for (int i : inliers) {
      if (cloud.labels[i] < kFirstObject) continue;
      ++object_points;
      EXPECT_LT(cloud.plane_distance(i, static_cast<int>(t)), kObjectFoot)
          << "object point " << i << " far from plane " << t << " counted as its inlier";
    }
    EXPECT_LE(object_points, 0.05 * inliers.size()) << "plane " << t;
  }
}

// remaining must be exactly the finite points outside every plane, sorted, and
// the planes must not share points.
void expect_partition(const PointsView& points, const PlaneRemovalResult& result,
                      const Indices& candidates) {
  std::vector<int> owner(points.size, -1);
  for (std::size_t p = 0; p < result.planes.size(); ++p)
    for (int i : result.planes[p].inliers) {
      ASSERT_TRUE(points.finite(i));
      EXPECT_EQ(owner[i], -1) << "point " << i << " in two planes";
      owner[i] = static_cast<int>(p);
    }
  Indices expected;
  for (int i : candidates.empty() ? finite_indices(points) : candidates)
    if (owner[i] < 0) expected.push_back(i);
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(result.remaining, expected);
}

// Object bodies (farther than a foot from every plane) must stay in remaining.
void expect_objects_kept(const Cloud& cloud, const PlaneRemovalResult& result) {
  const std::set<int> remaining(result.remaining.begin(), result.remaining.end());
  int body = 0, kept = 0;
  for (int i : cloud.object_points()) {
    if (cloud.nearest_plane_distance(i) < kObjectFoot) continue;
    ++body;
    kept += remaining.count(i);
  }
  EXPECT_EQ(kept, body) << "object points far from any plane were removed";
}

RansacPlaneParams small_scene_ransac() {
  RansacPlaneParams params;
  params.min_inliers = 2000;  // our synthetic planes hold 12k-30k points, objects < 2k per face
  return params;
}

OrganizedPlaneParams small_scene_organized() {
  OrganizedPlaneParams params;
  params.min_inliers = 2000;
  return params;
}

// ---- RANSAC ----------------------------------------------------------------

TEST(RansacPlanes, RecoversTableAndWallNoiseFree) {
  const Cloud cloud = sample_surfaces(table_and_wall(), 0.005f);
  const auto result = remove_planes_ransac(cloud.view(), {}, small_scene_ransac());
  ASSERT_EQ(result.planes.size(), 2u);
  expect_planes_recovered(cloud, result);
  expect_partition(cloud.view(), result, {});
  expect_objects_kept(cloud, result);
  EXPECT_GE(result.planes[0].inliers.size(), result.planes[1].inliers.size()) << "largest first";
}

TEST(RansacPlanes, RecoversTableAndWallWithNoise) {
  const Cloud cloud = sample_surfaces(table_and_wall(), 0.005f, 0.002f, 7);
  const auto result = remove_planes_ransac(cloud.view(), {}, small_scene_ransac());
  ASSERT_EQ(result.planes.size(), 2u);
  expect_planes_recovered(cloud, result);
  expect_partition(cloud.view(), result, {});
  expect_objects_kept(cloud, result);
}

TEST(RansacPlanes, RecoversTableAndFloorOfOrganizedFrame) {
  for (float noise : {0.0f, 0.002f}) {
    SCOPED_TRACE(noise);
    const Cloud cloud = render(tabletop(), {}, noise, 5);
    const auto result = remove_planes_ransac(cloud.view(), {}, small_scene_ransac());
    ASSERT_EQ(result.planes.size(), 2u);
    expect_planes_recovered(cloud, result);
    expect_partition(cloud.view(), result, {});
    expect_objects_kept(cloud, result);
  }
}

TEST(RansacPlanes, MinInliersStopsTheSearch) {
  const Cloud cloud = sample_surfaces(table_and_wall(), 0.005f);
  RansacPlaneParams params = small_scene_ransac();
  params.max_planes = 5;
  // No object face holds 2000 points: the search ends after the two real planes.
  EXPECT_EQ(remove_planes_ransac(cloud.view(), {}, params).planes.size(), 2u);
  // The wall (12800 points) is too small for 15000: only the table (19200) remains.
  params.min_inliers = 15000;
  const auto table_only = remove_planes_ransac(cloud.view(), {}, params);
  ASSERT_EQ(table_only.planes.size(), 1u);
  EXPECT_TRUE(same_plane(table_only.planes[0].coefficients, cloud.planes[0]));
  // More than the whole cloud: nothing is a plane and everything remains.
  params.min_inliers = static_cast<int>(cloud.size()) + 1;
  const auto none = remove_planes_ransac(cloud.view(), {}, params);
  EXPECT_TRUE(none.planes.empty());
  EXPECT_EQ(none.remaining.size(), cloud.size());
}

TEST(RansacPlanes, MaxPlanesLimitsTheCount) {
  const Cloud cloud = sample_surfaces(table_and_wall(), 0.005f);
  RansacPlaneParams params = small_scene_ransac();
  params.max_planes = 1;
  EXPECT_EQ(remove_planes_ransac(cloud.view(), {}, params).planes.size(), 1u);
  params.max_planes = 0;
  const auto none = remove_planes_ransac(cloud.view(), {}, params);
  EXPECT_TRUE(none.planes.empty());
  EXPECT_EQ(none.remaining.size(), cloud.size());
}

TEST(RansacPlanes, DeterministicForASeed) {
  const Cloud cloud = sample_surfaces(table_and_wall(), 0.005f, 0.002f, 3);
  RansacPlaneParams params = small_scene_ransac();
  params.seed = 42;
  const auto a = remove_planes_ransac(cloud.view(), {}, params);
  const auto b = remove_planes_ransac(cloud.view(), {}, params);
  ASSERT_EQ(a.planes.size(), b.planes.size());
  for (std::size_t p = 0; p < a.planes.size(); ++p) {
    EXPECT_EQ(a.planes[p].coefficients, b.planes[p].coefficients);
    EXPECT_EQ(a.planes[p].inliers, b.planes[p].inliers);
  }
  EXPECT_EQ(a.remaining, b.remaining);
  // Another seed draws other hypotheses but must find the same planes.
  params.seed = 7;
  expect_planes_recovered(cloud, remove_planes_ransac(cloud.view(), {}, params));
}

TEST(RansacPlanes, SearchesOnlyTheCandidates) {
  const Cloud cloud = sample_surfaces(table_and_wall(), 0.005f);
  // Without the table's points, the wall is the only plane left to find.
  Indices candidates;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (cloud.labels[i] != 0) candidates.push_back(static_cast<int>(i));
  const auto result = remove_planes_ransac(cloud.view(), candidates, small_scene_ransac());
  ASSERT_EQ(result.planes.size(), 1u);
  EXPECT_TRUE(same_plane(result.planes[0].coefficients, cloud.planes[1]))
      << describe(result.planes[0].coefficients);
  expect_partition(cloud.view(), result, candidates);
}

TEST(RansacPlanes, IgnoresNonFinitePoints) {
  Cloud cloud = sample_surfaces(table_and_wall(), 0.005f);
  // Every 10th point becomes missing depth, as in a real frame.
  for (std::size_t i = 0; i < cloud.size(); i += 10)
    for (int a = 0; a < 3; ++a) cloud.points[3 * i + a] = std::numeric_limits<float>::quiet_NaN();
  const auto result = remove_planes_ransac(cloud.view(), {}, small_scene_ransac());
  ASSERT_EQ(result.planes.size(), 2u);
  for (const Plane& p : result.planes)
    EXPECT_TRUE(same_plane(p.coefficients, cloud.planes[0]) ||
                same_plane(p.coefficients, cloud.planes[1]));
  expect_partition(cloud.view(), result, {});
}

TEST(RansacPlanes, InvalidParametersThrow) {
  const Cloud cloud = sample_surfaces(table_and_wall(), 0.02f);
  auto with = [](auto change) {
    RansacPlaneParams params;
    change(params);
    return params;
  };
  const std::vector<RansacPlaneParams> invalid = {
      with([](auto& p) { p.max_planes = -1; }),
      with([](auto& p) { p.distance_threshold = 0; }),
      with([](auto& p) { p.distance_threshold = -0.01f; }),
      with([](auto& p) { p.threshold_range = -1; }),
      with([](auto& p) { p.min_inliers = 2; }),
      with([](auto& p) { p.max_iterations = 0; }),
      with([](auto& p) { p.sample_size = 2; }),
  };
  for (std::size_t k = 0; k < invalid.size(); ++k)
    EXPECT_THROW(remove_planes_ransac(cloud.view(), {}, invalid[k]), InvalidArgument) << "case " << k;
}

// ---- organized ----------------------------------------------------------------

// With room for every region PCL reports, the organized path finds the table
// and the floor as accurately as RANSAC.
TEST(OrganizedPlanes, RecoversTableAndFloorRegions) {
  for (float noise : {0.0f, 0.002f}) {
    SCOPED_TRACE(noise);
    const Cloud cloud = render(tabletop(), {}, noise, 5);
    OrganizedPlaneParams params = small_scene_organized();
    params.max_planes = 6;
    const auto result = remove_planes_organized(cloud.view(), params);
    expect_planes_recovered(cloud, result);
    expect_partition(cloud.view(), result, {});
    expect_objects_kept(cloud, result);
  }
}

// The scene has two planes, so max_planes = 2 must remove both entirely, even
// though the table hides the middle of the floor and splits it into regions.
TEST(OrganizedPlanes, MaxPlanesCountsPlanesNotRegions) {
  const Cloud cloud = render(tabletop(), {}, 0.0f, 5);
  OrganizedPlaneParams params = small_scene_organized();
  params.max_planes = 2;
  const auto result = remove_planes_organized(cloud.view(), params);
  expect_planes_recovered(cloud, result);
  expect_objects_kept(cloud, result);
}

TEST(OrganizedPlanes, MinInliersStopsTheSearch) {
  const Cloud cloud = render(tabletop(), {}, 0.0f, 5);
  OrganizedPlaneParams params = small_scene_organized();
  params.max_planes = 10;
  // Above every region: nothing is a plane and all finite points remain.
  params.min_inliers = static_cast<int>(cloud.size());
  const auto none = remove_planes_organized(cloud.view(), params);
  EXPECT_TRUE(none.planes.empty());
  EXPECT_EQ(none.remaining, finite_indices(cloud.view()));
  // Every reported plane holds at least min_inliers points.
  params.min_inliers = 5000;
  const auto big = remove_planes_organized(cloud.view(), params);
  EXPECT_FALSE(big.planes.empty());
  for (const Plane& p : big.planes) EXPECT_GE(p.inliers.size(), 5000u);
}

TEST(OrganizedPlanes, RejectsUnorganizedInput) {
  const Cloud cloud = render(tabletop(), {}, 0.0f, 5);
  EXPECT_THROW(remove_planes_organized(cloud.flat_view(), small_scene_organized()), InvalidArgument);
}

TEST(OrganizedPlanes, InvalidParametersThrow) {
  const Cloud cloud = render(tabletop(), {}, 0.0f, 5);
  auto with = [](auto change) {
    OrganizedPlaneParams params;
    change(params);
    return params;
  };
  const std::vector<OrganizedPlaneParams> invalid = {
      with([](auto& p) { p.max_planes = -1; }),
      with([](auto& p) { p.distance_threshold = 0; }),
      with([](auto& p) { p.angular_threshold = 0; }),
      with([](auto& p) { p.threshold_range = -1; }),
      with([](auto& p) { p.min_inliers = 2; }),
  };
  for (std::size_t k = 0; k < invalid.size(); ++k)
    EXPECT_THROW(remove_planes_organized(cloud.view(), invalid[k]), InvalidArgument) << "case " << k;
}

// ---- support planes ------------------------------------------------------------

// A wide, low box whose top (a plane of ~3k points) RANSAC finds after the table
// and the floor 0.75 m below it.
Scene table_box_and_floor() {
  Scene scene;
  scene.add_rect({0, 0, 0}, Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY(), 0.4f, 0.3f);
  scene.add_rect({0, 0, -0.75f}, Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY(), 0.6f, 0.6f);
  scene.add_box({0, -0.05f, 0}, {0.3f, 0.25f, 0.08f});
  scene.look_at({0, -0.7f, 0.6f}, {0, 0, 0});
  return scene;
}

RansacPlaneParams three_planes() {
  RansacPlaneParams params = small_scene_ransac();
  params.max_planes = 3;
  return params;
}

TEST(SupportPlanes, ABoxTopGoesBackAndTheTableAndFloorStay) {
  const Cloud cloud = sample_surfaces(table_box_and_floor(), 0.005f, 0.001f, 3);
  PlaneRemovalResult removal = remove_planes_ransac(cloud.view(), {}, three_planes());
  ASSERT_EQ(removal.planes.size(), 3u);
  const Indices top = removal.planes[2].inliers;  // the smallest: the box top
  keep_support_planes(cloud.view(), removal, {});
  ASSERT_EQ(removal.planes.size(), 2u);
  expect_planes_recovered(cloud, removal);  // table and floor
  EXPECT_TRUE(std::is_sorted(removal.remaining.begin(), removal.remaining.end()));
  EXPECT_TRUE(std::includes(removal.remaining.begin(), removal.remaining.end(), top.begin(), top.end()))
      << "the box top's points go back to the objects";
}

TEST(SupportPlanes, TheTableAndWallStay) {
  const Cloud cloud = sample_surfaces(table_and_wall(), 0.005f, 0.001f, 3);
  PlaneRemovalResult removal = remove_planes_ransac(cloud.view(), {}, small_scene_ransac());
  ASSERT_EQ(removal.planes.size(), 2u);
  keep_support_planes(cloud.view(), removal, {});
  EXPECT_EQ(removal.planes.size(), 2u) << "a wall behind the table's far edge is a support";
}

TEST(SupportPlanes, TheFaceOfAnObjectAloneIsNoSupport) {
  // PCL's milk_color.pcd in miniature: a box seen without its table. Its biggest
  // face is a plane with nothing over it: the rest of the box lies behind it.
  Scene scene;
  scene.add_box({0, 0, 0}, {0.3f, 0.2f, 0.3f});
  scene.look_at({0.3f, -0.6f, 0.5f}, {0, 0, 0.15f});
  const Cloud cloud = render(scene, {}, 0.001f, 4);  // the faces the sensor sees
  RansacPlaneParams params;
  params.min_inliers = 500;
  params.max_planes = 1;
  PlaneRemovalResult removal = remove_planes_ransac(cloud.view(), {}, params);
  ASSERT_EQ(removal.planes.size(), 1u);
  keep_support_planes(cloud.view(), removal, {});
  EXPECT_TRUE(removal.planes.empty());
  EXPECT_EQ(removal.remaining, finite_indices(cloud.view()));
}

TEST(SupportPlanes, InvalidParametersThrow) {
  const Cloud cloud = sample_surfaces(table_and_wall(), 0.01f);
  PlaneRemovalResult removal = remove_planes_ransac(cloud.view(), {}, small_scene_ransac());
  SupportParams params;
  params.max_height = params.min_height;
  EXPECT_THROW(keep_support_planes(cloud.view(), removal, params), InvalidArgument);
  params = {};
  params.margin = -1;
  EXPECT_THROW(keep_support_planes(cloud.view(), removal, params), InvalidArgument);
}

// ---- fit_plane -----------------------------------------------------------------

TEST(FitPlane, ExactOnPlanarPointsAndOrientedTowardTheOrigin) {
  const Cloud cloud = sample_surfaces(table_and_wall(), 0.01f);
  for (int label : {0, 1}) {
    const Eigen::Vector4f fitted = fit_plane(cloud.view(), cloud.with_label(label));
    EXPECT_LT(normal_angle_deg(fitted, cloud.planes[label]), 1e-2);
    EXPECT_NEAR(fitted[3], cloud.planes[label][3], 1e-5);
    EXPECT_GE(fitted[3], 0.0f);
  }
  EXPECT_THROW(fit_plane(cloud.view(), {0, 1}), InvalidArgument);
}

}  // namespace
}  // namespace affordpcl::synthetic
