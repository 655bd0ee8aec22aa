// Innate object properties: area, extents, eccentricity and dominant colour.
#include <gtest/gtest.h>

#include <cmath>

#include "affordpcl/properties.h"
#include "synthetic.h"

namespace affordpcl::synthetic {
namespace {

ObjectProperties properties_of(const Cloud& cloud, const Indices& indices = {}) {
  return object_properties(cloud.view(), cloud.color_view(), indices, PropertyParams{});
}

// Angular distance on the hue circle, degrees.
double hue_distance(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 360.0);
  return std::min(d, 360.0 - d);
}

// A closed box (all six faces) of the given sides, turned by `rotation`.
Cloud box_surface(const Eigen::Vector3f& sides, const Eigen::Matrix3f& rotation, float spacing,
                  Rgb color = {}) {
  Scene scene;
  scene.add_box({0, 0, -0.5f * sides.z()}, sides, 0.0f, color, /*closed=*/true);
  Cloud cloud = sample_surfaces(scene, spacing);
  // Turn the box about its centre and put it in front of the sensor.
  for (std::size_t i = 0; i < cloud.size(); ++i)
    Eigen::Vector3f::Map(&cloud.points[3 * i]) = rotation * cloud.point(i) + Eigen::Vector3f(0, 0, 0.8f);
  return cloud;
}

// ---- size ----------------------------------------------------------------

TEST(ObjectArea, TiltedSquareWithinTenPercent) {
  std::mt19937 rng(8);
  for (int trial = 0; trial < 6; ++trial) {
    // The first trial is grid-aligned, the others tilted arbitrarily.
    const Eigen::Matrix3f r = trial == 0 ? Eigen::Matrix3f::Identity() : random_rotation(rng);
    const Cloud square = jittered_square(r, {0.1f, 0, 0.8f}, 0.2f, 0.001f, 20 + trial);
    EXPECT_NEAR(properties_of(square).area, 0.04f, 0.004f) << "trial " << trial;
  }
}

TEST(ObjectArea, SphereSurfaceWithinTenPercent) {
  Scene scene;
  scene.add_sphere({0, 0, 0.8f}, 0.06f);
  const Cloud ball = sample_surfaces(scene, 0.0015f);
  const float area = 4 * static_cast<float>(M_PI) * 0.06f * 0.06f;
  EXPECT_NEAR(properties_of(ball).area, area, 0.1f * area);
}

TEST(ObjectExtent, MatchesTheSidesOfARotatedBox) {
  std::mt19937 rng(3);
  const Eigen::Matrix3f r = random_rotation(rng);
  // Distinct sides, so that the principal axes are well defined.
  const Cloud box = box_surface({0.2f, 0.1f, 0.05f}, r, 0.002f);
  const ObjectProperties p = properties_of(box);
  // Samples sit at cell centres, half a spacing inside every edge.
  EXPECT_NEAR(p.extent[0], 0.2f, 0.003f);
  EXPECT_NEAR(p.extent[1], 0.1f, 0.003f);
  EXPECT_NEAR(p.extent[2], 0.05f, 0.003f);
  EXPECT_GT(std::abs(p.axes.col(0).dot(r.col(0))), 0.999f) << "major axis along the long side";
  EXPECT_GT(std::abs(p.axes.col(2).dot(r.col(2))), 0.999f) << "minor axis along the short side";
  EXPECT_LT((p.centroid - Eigen::Vector3f(0, 0, 0.8f)).norm(), 1e-3f);
  EXPECT_EQ(p.n_points, box.size());
}

// ---- shape -----------------------------------------------------------------

TEST(ObjectEccentricity, NearZeroForADiscAndABall) {
  std::mt19937 rng(6);
  const Cloud disc = jittered_disc(random_rotation(rng), {0, 0, 0.8f}, 0.08f, 0.001f, 4);
  EXPECT_LT(properties_of(disc).eccentricity, 0.15f);
  Scene scene;
  scene.add_sphere({0, 0, 0.8f}, 0.06f);
  EXPECT_LT(properties_of(sample_surfaces(scene, 0.002f)).eccentricity, 0.15f);
}

TEST(ObjectEccentricity, NearOneForALongBar) {
  std::mt19937 rng(2);
  const Cloud bar = box_surface({0.3f, 0.02f, 0.02f}, random_rotation(rng), 0.002f);
  EXPECT_GT(properties_of(bar).eccentricity, 0.9f);
  EXPECT_LE(properties_of(bar).eccentricity, 1.0f);
}

// ---- colour ------------------------------------------------------------------

Cloud coloured_square(Rgb color) {
  return jittered_square(Eigen::Matrix3f::Identity(), {0, 0, 0.8f}, 0.1f, 0.002f, 1, color);
}

TEST(ObjectColour, PureRedIsHueZero) {
  const ObjectProperties p = properties_of(coloured_square({255, 0, 0}));
  ASSERT_FALSE(p.achromatic);
  EXPECT_LT(hue_distance(p.hue, 0.0), 1.0) << p.hue;
  EXPECT_GE(p.hue, 0.0f);
  EXPECT_LT(p.hue, 360.0f);
  EXPECT_NEAR(p.saturation, 1.0f, 1e-5f);
  EXPECT_NEAR(p.value, 1.0f, 1e-5f);
  EXPECT_LT((p.dominant_rgb - Eigen::Vector3f(255, 0, 0)).norm(), 1e-3f);
}

TEST(ObjectColour, GreenAndBlueHues) {
  EXPECT_NEAR(properties_of(coloured_square({0, 255, 0})).hue, 120.0f, 1.0f);
  EXPECT_NEAR(properties_of(coloured_square({0, 0, 255})).hue, 240.0f, 1.0f);
  EXPECT_NEAR(properties_of(coloured_square({40, 160, 40})).hue, 120.0f, 1.0f);
}

TEST(ObjectColour, DominantBinWinsOverAMinority) {
  // 70 % green, 30 % red: the object is green, and only green points make its mean colour.
  Cloud cloud = coloured_square({0, 200, 0});
  for (std::size_t i = 0; i < cloud.size(); i += 10)
    for (std::size_t j = i; j < std::min(i + 3, cloud.size()); ++j) {
      cloud.colors[3 * j] = 200;
      cloud.colors[3 * j + 1] = 0;
    }
  const ObjectProperties p = properties_of(cloud);
  EXPECT_NEAR(p.hue, 120.0f, 1.0f);
  EXPECT_LT((p.dominant_rgb - Eigen::Vector3f(0, 200, 0)).norm(), 1e-3f);
}

TEST(ObjectColour, GreyAndDarkObjectsAreAchromatic) {
  for (Rgb c : {Rgb{128, 128, 128}, Rgb{250, 250, 250}, Rgb{30, 0, 0}}) {
    const ObjectProperties p = properties_of(coloured_square(c));
    EXPECT_TRUE(p.achromatic) << int(c.r) << "," << int(c.g) << "," << int(c.b);
    EXPECT_TRUE(std::isnan(p.hue));
    EXPECT_LT((p.dominant_rgb - Eigen::Vector3f(c.r, c.g, c.b)).norm(), 1e-3f);
  }
}

TEST(ObjectColour, WithoutColoursHueIsNaN) {
  const Cloud cloud = coloured_square({255, 0, 0});
  const ObjectProperties p = object_properties(cloud.view(), {}, {}, PropertyParams{});
  EXPECT_TRUE(std::isnan(p.hue));
}

// ---- input -------------------------------------------------------------------

TEST(ObjectProperties, UsesOnlyTheGivenIndices) {
  const Cloud scene = sample_surfaces(table_and_wall(), 0.004f);
  const Indices cube = scene.with_label(kFirstObject + 3);  // the yellow 6 cm cube
  const ObjectProperties p = properties_of(scene, cube);
  EXPECT_EQ(p.n_points, cube.size());
  // A cube's covariance is (nearly) isotropic, so its principal axes are arbitrary
  // and the extent along them lies between the side and the space diagonal.
  EXPECT_GE(p.extent[0], 0.055f);
  EXPECT_LE(p.extent[0], 0.06f * std::sqrt(3.0f) + 0.005f);
  EXPECT_NEAR(p.hue, 55.0f, 5.0f) << "yellow (230, 210, 30)";
}

TEST(ObjectProperties, InvalidInputThrows) {
  const Cloud cloud = coloured_square({255, 0, 0});
  EXPECT_THROW(object_properties(cloud.view(), cloud.color_view(), {0, 1}, PropertyParams{}),
               InvalidArgument);
  PropertyParams bad;
  bad.area_cell_size = 0;
  EXPECT_THROW(object_properties(cloud.view(), cloud.color_view(), {}, bad), InvalidArgument);
}

}  // namespace
}  // namespace affordpcl::synthetic
