// Object views in one call (views.h), the C++ Kinect noise (kinect_noise.h) and ESF (features.h).
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

#include "affordpcl/features.h"
#include "affordpcl/kinect_noise.h"
#include "affordpcl/views.h"

namespace affordpcl {
namespace {

PinholeCamera kinect() {
  PinholeCamera camera;
  camera.fx = 525.0f;
  camera.fy = 525.0f;
  camera.cx = 319.5f;
  camera.cy = 239.5f;
  return camera;
}

// A fronto-parallel square of side 2 * half at depth z, in the optical frame.
struct Square {
  std::vector<float> vertices;
  std::vector<std::int64_t> faces{0, 1, 2, 0, 2, 3};
  Square(float half, float z) : vertices{-half, -half, z, half, -half, z, half, half, z, -half, half, z} {}
  MeshRef ref(std::int32_t id) const { return {vertices.data(), 4, faces.data(), 2, id}; }
};

DepthImage ramp(const PinholeCamera& camera) {
  DepthImage image = blank_image(camera);
  for (int v = 0; v < camera.height; ++v)
    for (int u = 0; u < camera.width; ++u) {
      const std::size_t pixel = static_cast<std::size_t>(v) * camera.width + u;
      image.depth[pixel] = 0.3f + 5.0f * u / camera.width;
      image.ids[pixel] = static_cast<std::int32_t>(pixel);
    }
  return image;
}

TEST(KinectNoise, ABoxGetsExactlyTheNumbersOfTheFullFrame) {
  const PinholeCamera camera = kinect();
  const DepthImage exact = ramp(camera);
  const KinectNoiseParams params;
  DepthImage full = blank_image(camera), part = blank_image(camera);
  add_kinect_noise(camera, exact, params, 42, full_box(camera), full);
  const PixelBox box{100, 50, 300, 200};
  add_kinect_noise(camera, exact, params, 42, box, part);
  for (int v = 0; v < camera.height; ++v)
    for (int u = 0; u < camera.width; ++u) {
      const std::size_t pixel = static_cast<std::size_t>(v) * camera.width + u;
      const bool inside = u >= box.u0 && u < box.u1 && v >= box.v0 && v < box.v1;
      if (!inside) {
        ASSERT_TRUE(std::isnan(part.depth[pixel]));
        continue;
      }
      ASSERT_EQ(part.ids[pixel], full.ids[pixel]);
      if (std::isnan(full.depth[pixel])) ASSERT_TRUE(std::isnan(part.depth[pixel]));
      else ASSERT_EQ(part.depth[pixel], full.depth[pixel]);
    }
}

TEST(KinectNoise, AxialNoiseHasTheModelsSpreadAndRangeCut) {
  const PinholeCamera camera = kinect();
  const DepthImage exact = ramp(camera);
  KinectNoiseParams params;
  params.lateral_px = 0;  // keep every pixel's own depth, to measure the axial part alone
  DepthImage noisy = blank_image(camera);
  add_kinect_noise(camera, exact, params, 1, full_box(camera), noisy);
  double sum = 0, squares = 0;
  std::size_t n = 0;
  for (std::size_t pixel = 0; pixel < exact.depth.size(); ++pixel) {
    ASSERT_EQ(noisy.ids[pixel], static_cast<std::int32_t>(pixel));
    const double z = exact.depth[pixel];
    if (z < params.min_depth || z > params.max_depth) {
      ASSERT_TRUE(std::isnan(noisy.depth[pixel]));
      continue;
    }
    const double sigma = params.sigma_base + params.sigma_quad * (z - params.z_ref) * (z - params.z_ref);
    const double score = (noisy.depth[pixel] - z) / sigma;
    sum += score;
    squares += score * score;
    ++n;
  }
  ASSERT_GT(n, 200000u);
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(std::sqrt(squares / n), 1.0, 0.01);
}

TEST(ObjectView, ExactViewOfASquareBackProjectsOntoIt) {
  const PinholeCamera camera = kinect();
  const Square square(0.1f, 1.0f), wall(2.0f, 2.0f);
  const ObjectView view = render_object_view(camera, {square.ref(3), wall.ref(4)}, 3, nullptr, 0);
  // 0.2 m at 1 m and 525 px/m: 105 x 105 pixels.
  ASSERT_NEAR(static_cast<double>(view.pixels.size()), 105.0 * 105.0, 2 * 105.0 + 1);
  ASSERT_EQ(view.points.size(), 3 * view.pixels.size());
  for (std::size_t k = 0; k < view.pixels.size(); ++k) {
    EXPECT_FLOAT_EQ(view.points[3 * k + 2], 1.0f);
    EXPECT_LE(std::abs(view.points[3 * k]), 0.1f + 1e-5f);
    EXPECT_LE(std::abs(view.points[3 * k + 1]), 0.1f + 1e-5f);
  }
  EXPECT_TRUE(render_object_view(camera, {wall.ref(4)}, 3, nullptr, 0).pixels.empty());
}

TEST(ObjectView, NoisyViewKeepsToTheObjectAndIsSeeded) {
  const PinholeCamera camera = kinect();
  const Square square(0.1f, 1.0f), wall(2.0f, 1.2f);
  const KinectNoiseParams noise;
  const ObjectView a = render_object_view(camera, {square.ref(3), wall.ref(4)}, 3, &noise, 9);
  const ObjectView b = render_object_view(camera, {square.ref(3), wall.ref(4)}, 3, &noise, 9);
  EXPECT_EQ(a.points, b.points);
  for (std::size_t k = 0; k < a.pixels.size(); ++k) EXPECT_NEAR(a.points[3 * k + 2], 1.0f, 0.02f);
  EXPECT_NEAR(static_cast<double>(a.pixels.size()), 105.0 * 105.0, 4 * 105.0);
}

std::vector<float> sphere_points(std::size_t n, float radius, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal;
  std::vector<float> points;
  for (std::size_t i = 0; i < n; ++i) {
    float p[3] = {normal(rng), normal(rng), normal(rng)};
    const float norm = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    for (float c : p) points.push_back(radius * c / norm);
  }
  return points;
}

TEST(Esf, SameSeedSameDescriptor) {
  const std::vector<float> points = sphere_points(2000, 0.05f, 1);
  const PointsView view{points.data(), 2000, 2000, 1};
  const auto a = esf_descriptor(view, {}, 7), b = esf_descriptor(view, {}, 7);
  const auto c = esf_descriptor(view, {}, 8);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_NEAR(std::accumulate(a.begin(), a.end(), 0.0), 1.0, 1e-4);
}

TEST(Esf, RefusesLinesAndTooFewPoints) {
  std::vector<float> line;
  for (int i = 0; i < 50; ++i) line.insert(line.end(), {0.01f * i, 0.02f * i, 0.0f});
  EXPECT_THROW(esf_descriptor({line.data(), 50, 50, 1}, {}, 0), InvalidArgument);
  EXPECT_THROW(esf_descriptor({line.data(), 10, 10, 1}, {}, 0), InvalidArgument);
}

}  // namespace
}  // namespace affordpcl
