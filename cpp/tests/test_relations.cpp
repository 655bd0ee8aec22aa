// The 144-D relation histogram: normalisation, binning, invariances and the
// optional convexity split.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

#include "affordpcl/relations.h"
#include "affordpcl/texlets.h"
#include "synthetic.h"

namespace affordpcl {
namespace {

using synthetic::random_rotation;

double l1(const std::vector<float>& a, const std::vector<float>& b) {
  double sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += std::abs(a[i] - b[i]);
  return sum;
}

double total(const std::vector<float>& h) { return std::accumulate(h.begin(), h.end(), 0.0); }

// k texlets at random in a 20 cm cube with random unit normals: almost no pair
// sits on a bin edge, so exact transforms must leave the histogram unchanged.
struct TexletSet {
  std::vector<float> positions, normals;
  std::size_t size() const { return positions.size() / 3; }
};

TexletSet random_texlets(std::size_t k, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coordinate(-0.1f, 0.1f);
  std::normal_distribution<float> g(0.0f, 1.0f);
  TexletSet set;
  for (std::size_t i = 0; i < k; ++i) {
    const Eigen::Vector3f n = Eigen::Vector3f(g(rng), g(rng), g(rng)).normalized();
    for (int a = 0; a < 3; ++a) {
      set.positions.push_back(coordinate(rng));
      set.normals.push_back(n[a]);
    }
  }
  return set;
}

// positions -> scale * R * p + t, normals -> R * n.
TexletSet transformed(const TexletSet& in, const Eigen::Matrix3f& r, const Eigen::Vector3f& t,
                      float scale) {
  TexletSet out = in;
  for (std::size_t i = 0; i < in.size(); ++i) {
    Eigen::Vector3f::Map(&out.positions[3 * i]) = scale * (r * Eigen::Vector3f::Map(&in.positions[3 * i])) + t;
    Eigen::Vector3f::Map(&out.normals[3 * i]) = r * Eigen::Vector3f::Map(&in.normals[3 * i]);
  }
  return out;
}

std::vector<float> histogram(const TexletSet& s, int angle_bins = 12, int distance_bins = 12) {
  return relation_histogram(s.positions.data(), s.normals.data(), s.size(), angle_bins, distance_bins);
}

std::vector<float> histogram(const Texlets& t) {
  return relation_histogram(t.positions.data(), t.normals.data(), t.size());
}

TEST(RelationHistogram, SumsToOneAndBinsKnownPairs) {
  // Three texlets: two parallel normals 1 m apart, a third perpendicular 2 m away.
  const std::vector<float> positions = {0, 0, 0, 1, 0, 0, 2, 0, 0};
  const std::vector<float> normals = {0, 0, 1, 0, 0, 1, 1, 0, 0};
  const auto h = relation_histogram(positions.data(), normals.data(), 3, 12, 12);
  ASSERT_EQ(h.size(), 144u);
  EXPECT_NEAR(std::accumulate(h.begin(), h.end(), 0.0), 1.0, 1e-6);
  // (0,1): angle 0 -> row 0, distance 0.5 -> column 6.
  EXPECT_NEAR(h[0 * 12 + 6], 1.0 / 3, 1e-6);
  // (1,2): angle pi/2 -> row 6, distance 0.5 -> column 6.
  EXPECT_NEAR(h[6 * 12 + 6], 1.0 / 3, 1e-6);
  // (0,2): angle pi/2, distance 1 (the maximum) -> last column.
  EXPECT_NEAR(h[6 * 12 + 11], 1.0 / 3, 1e-6);
}

TEST(RelationHistogram, RejectsDegenerateInput) {
  const std::vector<float> one = {0, 0, 0};
  EXPECT_THROW(relation_histogram(one.data(), one.data(), 1), InvalidArgument);
  const std::vector<float> two = {0, 0, 0, 1, 0, 0};
  EXPECT_THROW(relation_histogram(two.data(), two.data(), 2, 0, 12), InvalidArgument);
  EXPECT_THROW(relation_histogram(two.data(), two.data(), 2, 12, 0), InvalidArgument);
  EXPECT_THROW(relation_histogram(two.data(), two.data(), 2, 1025, 12), InvalidArgument);
}

TEST(RelationHistogram, SumsToOneForAnyBinning) {
  const TexletSet set = random_texlets(200, 1);
  const std::pair<int, int> binnings[] = {{1, 1}, {12, 12}, {5, 7}, {36, 3}};
  for (auto [a, d] : binnings) {
    const auto h = histogram(set, a, d);
    ASSERT_EQ(h.size(), static_cast<std::size_t>(a * d));
    EXPECT_NEAR(total(h), 1.0, 1e-5) << a << " x " << d;
    for (float v : h) EXPECT_GE(v, 0.0f);
  }
}

TEST(RelationHistogram, AntiparallelNormalsFillTheLastAngleRow) {
  // Four points on a line, normals alternating up and down: the pairs (0,1),
  // (1,2), (2,3), (0,3) are antiparallel (row 11), (0,2) and (1,3) parallel (row 0).
  // 10 distance bins keep the ratios 1/3 and 2/3 off the bin edges.
  const std::vector<float> positions = {0, 0, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0};
  const std::vector<float> normals = {0, 0, 1, 0, 0, -1, 0, 0, 1, 0, 0, -1};
  const auto h = relation_histogram(positions.data(), normals.data(), 4, 12, 10);
  double last_row = 0, first_row = 0;
  for (int d = 0; d < 10; ++d) {
    last_row += h[11 * 10 + d];
    first_row += h[d];
  }
  EXPECT_NEAR(last_row, 4.0 / 6, 1e-6);
  EXPECT_NEAR(first_row, 2.0 / 6, 1e-6);
  // Distance 1/3 -> column 3, 2/3 -> column 6, 1 -> column 9.
  EXPECT_NEAR(h[11 * 10 + 3], 3.0 / 6, 1e-6);  // (0,1), (1,2), (2,3)
  EXPECT_NEAR(h[0 * 10 + 6], 2.0 / 6, 1e-6);   // (0,2), (1,3)
  EXPECT_NEAR(h[11 * 10 + 9], 1.0 / 6, 1e-6);  // (0,3)
}

TEST(RelationHistogram, SinglePairIsAtTheMaximumDistance) {
  const std::vector<float> positions = {0, 0, 0, 0.3f, 0.1f, 0};
  const float angle = 50.0f * static_cast<float>(M_PI) / 180;  // row 3 covers [45, 60) degrees
  const std::vector<float> normals = {0, 0, 1, std::sin(angle), 0, std::cos(angle)};
  const auto h = relation_histogram(positions.data(), normals.data(), 2);
  EXPECT_FLOAT_EQ(h[3 * 12 + 11], 1.0f);
}

// Rigid motions and uniform scale of the texlets themselves: exact up to pairs
// that rounding pushes across a bin edge, each worth 2 / pairs of L1.
TEST(RelationHistogram, InvariantToRotationTranslationAndScale) {
  const TexletSet set = random_texlets(300, 2);
  for (bool convexity : {false, true}) {  // the convexity sign is invariant too
    auto describe = [&](const TexletSet& s) {
      return relation_histogram(s.positions.data(), s.normals.data(), s.size(), 12, 12, convexity);
    };
    const auto reference = describe(set);
    std::mt19937 rng(4);
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::Matrix3f r = random_rotation(rng);
      const Eigen::Vector3f t(0.5f * trial, -1.0f, 2.0f);
      for (float scale : {1.0f, 0.25f, 3.0f}) {
        const auto moved = describe(transformed(set, r, t, scale));
        EXPECT_LT(l1(reference, moved), 0.01)
            << "convexity " << convexity << " trial " << trial << " scale " << scale;
      }
    }
  }
}

// The texlet grid starts at the object's own bounding-box corner, so moving an
// object's points (and the sensor with them) moves its partition with it, and
// scaling points, cell size and viewpoint together keeps it. The descriptor of
// a real object must then barely change.
TEST(RelationHistogram, ObjectDescriptorStableWhenPointsMoveOrScale) {
  const synthetic::Cloud cloud = synthetic::sample_surfaces(synthetic::table_and_wall(), 0.003f);
  const Indices box = cloud.with_label(synthetic::kFirstObject);  // the red box
  std::vector<float> points;
  for (int i : box) points.insert(points.end(), &cloud.points[3 * i], &cloud.points[3 * i] + 3);
  auto descriptor = [&](const std::vector<float>& xyz, const TexletParams& params) {
    const PointsView view{xyz.data(), xyz.size() / 3, xyz.size() / 3, 1};
    const Texlets t = extract_texlets(view, {}, {}, params);
    EXPECT_GT(t.size(), 50u);
    return histogram(t);
  };
  const TexletParams params;
  const auto reference = descriptor(points, params);
  EXPECT_NEAR(total(reference), 1.0, 1e-5);

  const Eigen::Vector3f shift(0.3f, -0.2f, 0.5f);
  std::vector<float> moved = points;
  for (std::size_t i = 0; i < moved.size(); ++i) moved[i] += shift[i % 3];
  TexletParams moved_params = params;
  moved_params.viewpoint += shift;
  EXPECT_LT(l1(reference, descriptor(moved, moved_params)), 0.05);

  const float scale = 2.5f;
  std::vector<float> scaled = points;
  for (float& v : scaled) v *= scale;
  TexletParams scaled_params = params;
  scaled_params.cell_size *= scale;
  scaled_params.viewpoint *= scale;
  EXPECT_LT(l1(reference, descriptor(scaled, scaled_params)), 0.05);
}

// Texlets on the half of a sphere (radius 5 cm, centre at the origin) that faces
// a sensor on +z, normals facing the sensor: outward for the cap seen from
// outside (a ball), inward for the inside of a hemispherical shell (a bowl).
TexletSet spherical_cap(bool seen_from_inside) {
  TexletSet set;
  for (int a = 0; a < 12; ++a)
    for (int b = 0; b < 24; ++b) {
      const float polar = 0.1f + 1.3f * a / 11.0f, azimuth = 2.0f * static_cast<float>(M_PI) * b / 24.0f;
      const Eigen::Vector3f u(std::sin(polar) * std::cos(azimuth), std::sin(polar) * std::sin(azimuth),
                              std::cos(polar));
      const Eigen::Vector3f p = 0.05f * (seen_from_inside ? Eigen::Vector3f(u.x(), u.y(), -u.z()) : u);
      const Eigen::Vector3f n = seen_from_inside ? Eigen::Vector3f(-p.normalized()) : u;
      for (int c = 0; c < 3; ++c) {
        set.positions.push_back(p[c]);
        set.normals.push_back(n[c]);
      }
    }
  return set;
}

std::vector<float> split_histogram(const TexletSet& s) {
  return relation_histogram(s.positions.data(), s.normals.data(), s.size(), 12, 12, true);
}

double block_mass(const std::vector<float>& h, int block) {
  return std::accumulate(h.begin() + block * 144, h.begin() + (block + 1) * 144, 0.0);
}

TEST(RelationHistogramConvexity, BlocksAddUpToThePlainHistogram) {
  const TexletSet set = random_texlets(400, 7);
  const auto plain = histogram(set);
  const auto split = split_histogram(set);
  ASSERT_EQ(split.size(), 288u);
  EXPECT_NEAR(total(split), 1.0, 1e-5);
  for (std::size_t b = 0; b < 144; ++b) EXPECT_NEAR(split[b] + split[144 + b], plain[b], 1e-6) << b;
  // Random normals: about half of the pairs bulge either way.
  EXPECT_NEAR(block_mass(split, 1), 0.5, 0.05);
}

TEST(RelationHistogramConvexity, TellsABallFromABowl) {
  const TexletSet ball = spherical_cap(false), bowl = spherical_cap(true);
  // Angles and distances alone cannot tell them apart ...
  EXPECT_LT(l1(histogram(ball), histogram(bowl)), 0.02);
  // ... the sign of the bulge can: every pair of the ball is convex, none of the bowl.
  EXPECT_NEAR(block_mass(split_histogram(ball), 1), 1.0, 1e-6);
  EXPECT_NEAR(block_mass(split_histogram(bowl), 0), 1.0, 1e-6);
}

}  // namespace
}  // namespace affordpcl
