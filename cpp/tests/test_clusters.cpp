// Object clustering after plane removal, scored against the true objects.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "affordpcl/clusters.h"
#include "affordpcl/planes.h"
#include "synthetic.h"

namespace affordpcl::synthetic {
namespace {

constexpr int kMinSize = 50;  // our objects hold 600-2300 points; plane leftovers fewer

// The points clustering works on: everything RANSAC did not assign to a plane.
Indices after_planes(const Cloud& cloud) {
  RansacPlaneParams params;
  params.min_inliers = 2000;
  return remove_planes_ransac(cloud.view(), {}, params).remaining;
}

// Adjusted Rand index of the clustering over the points it was given; points
// left in no cluster count as one extra group, so dropping an object costs.
double score(const Cloud& cloud, const Indices& candidates, const std::vector<Indices>& clusters) {
  return adjusted_rand_index(cloud.labels_of(candidates), cluster_labels(candidates, clusters));
}

// Output contract shared by every method: sorted, disjoint subsets of the
// candidates, within the size bounds, largest first.
void expect_well_formed(const std::vector<Indices>& clusters, const Indices& candidates,
                        int min_size, int max_size) {
  const std::set<int> allowed(candidates.begin(), candidates.end());
  std::set<int> seen;
  for (std::size_t k = 0; k < clusters.size(); ++k) {
    const Indices& c = clusters[k];
    EXPECT_GE(c.size(), static_cast<std::size_t>(min_size));
    EXPECT_LE(c.size(), static_cast<std::size_t>(max_size));
    EXPECT_TRUE(std::is_sorted(c.begin(), c.end()));
    if (k > 0) {
      EXPECT_GE(clusters[k - 1].size(), c.size()) << "largest first";
    }
    for (int i : c) {
      EXPECT_TRUE(allowed.count(i)) << "point " << i << " was not a candidate";
      EXPECT_TRUE(seen.insert(i).second) << "point " << i << " in two clusters";
    }
  }
}

EuclideanClusterParams euclidean() {
  EuclideanClusterParams params;
  params.min_size = kMinSize;
  return params;
}

SupervoxelParams supervoxel() {
  SupervoxelParams params;
  params.min_size = kMinSize;
  return params;
}

struct Case {
  const char* name;
  bool organized;  // rendered frame, else sampled surfaces
  float noise;
  double min_ari;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

// Same thresholds as the brief: 0.95 without noise, 0.9 with 2 mm noise.
const Case kCases[] = {
    {"sampled", false, 0.0f, 0.95},
    {"sampled_noisy", false, 0.002f, 0.9},
    {"rendered", true, 0.0f, 0.95},
    {"rendered_noisy", true, 0.002f, 0.9},
};

Cloud scene_for(const Case& c) {
  return c.organized ? render(tabletop(), {}, c.noise, 11)
                     : sample_surfaces(table_and_wall(), 0.005f, c.noise, 11);
}

class ClusterScenes : public ::testing::TestWithParam<Case> {};

TEST_P(ClusterScenes, EuclideanReproducesObjects) {
  const Cloud cloud = scene_for(GetParam());
  const Indices candidates = after_planes(cloud);
  const auto clusters = euclidean_clusters(cloud.view(), candidates, euclidean());
  expect_well_formed(clusters, candidates, kMinSize, euclidean().max_size);
  EXPECT_EQ(clusters.size(), cloud.object_labels().size());
  EXPECT_GE(score(cloud, candidates, clusters), GetParam().min_ari);
}

TEST_P(ClusterScenes, SupervoxelReproducesObjects) {
  const Cloud cloud = scene_for(GetParam());
  const Indices candidates = after_planes(cloud);
  const auto clusters = supervoxel_clusters(cloud.view(), cloud.color_view(), candidates, supervoxel());
  expect_well_formed(clusters, candidates, kMinSize, supervoxel().max_size);
  EXPECT_EQ(clusters.size(), cloud.object_labels().size());
  EXPECT_GE(score(cloud, candidates, clusters), GetParam().min_ari);
}

class FrameClusterScenes : public ClusterScenes {};

TEST_P(FrameClusterScenes, OrganizedReproducesObjects) {
  const Cloud cloud = scene_for(GetParam());
  const Indices candidates = after_planes(cloud);
  const auto clusters = organized_clusters(cloud.view(), candidates, euclidean());
  expect_well_formed(clusters, candidates, kMinSize, euclidean().max_size);
  EXPECT_EQ(clusters.size(), cloud.object_labels().size());
  EXPECT_GE(score(cloud, candidates, clusters), GetParam().min_ari);
}

auto case_name = [](const auto& info) { return std::string(info.param.name); };
INSTANTIATE_TEST_SUITE_P(Scenes, ClusterScenes, ::testing::ValuesIn(kCases), case_name);
// Organized clustering needs the pixel grid: rendered frames only.
INSTANTIATE_TEST_SUITE_P(Frames, FrameClusterScenes, ::testing::Values(kCases[2], kCases[3]), case_name);

// ---- size bounds ---------------------------------------------------------------

// min_size and max_size drop exactly the objects outside the bounds.
TEST(ClusterSizes, BoundsDropObjectsOutsideThem) {
  const Cloud cloud = sample_surfaces(table_and_wall(), 0.005f);
  const Indices candidates = cloud.object_points();  // exact objects: sizes known
  std::vector<std::size_t> sizes;
  for (int label : cloud.object_labels()) sizes.push_back(cloud.with_label(label).size());
  std::sort(sizes.begin(), sizes.end());  // 720, 1212, 1257, 1984 (cube, cylinder, sphere, box)
  EuclideanClusterParams params;
  params.min_size = static_cast<int>(sizes.front()) + 1;  // the smallest object goes
  params.max_size = static_cast<int>(sizes.back()) - 1;   // and so does the largest
  const auto clusters = euclidean_clusters(cloud.view(), candidates, params);
  expect_well_formed(clusters, candidates, params.min_size, params.max_size);
  ASSERT_EQ(clusters.size(), sizes.size() - 2);
  EXPECT_EQ(clusters[0].size(), sizes[2]);
  EXPECT_EQ(clusters[1].size(), sizes[1]);

  SupervoxelParams sv = supervoxel();
  sv.min_size = params.min_size;
  sv.max_size = params.max_size;
  for (const auto& c : supervoxel_clusters(cloud.view(), cloud.color_view(), candidates, sv)) {
    EXPECT_GE(c.size(), static_cast<std::size_t>(sv.min_size));
    EXPECT_LE(c.size(), static_cast<std::size_t>(sv.max_size));
  }
}

TEST(ClusterSizes, OrganizedBoundsRespected) {
  const Cloud cloud = render(tabletop(), {}, 0.0f, 11);
  const Indices candidates = cloud.object_points();
  EuclideanClusterParams params;
  params.min_size = 900;
  params.max_size = 1500;
  const auto clusters = organized_clusters(cloud.view(), candidates, params);
  expect_well_formed(clusters, candidates, params.min_size, params.max_size);
  std::size_t expected = 0;
  for (int label : cloud.object_labels()) {
    const std::size_t n = cloud.with_label(label).size();
    expected += n >= 900 && n <= 1500;
  }
  EXPECT_EQ(clusters.size(), expected);
}

TEST(ClusterSizes, EmptyCandidatesGiveNoClusters) {
  const Cloud cloud = render(tabletop(), {}, 0.0f, 11);
  EXPECT_TRUE(euclidean_clusters(cloud.view(), {}, euclidean()).empty());
  EXPECT_TRUE(organized_clusters(cloud.view(), {}, euclidean()).empty());
  EXPECT_TRUE(supervoxel_clusters(cloud.view(), cloud.color_view(), {}, supervoxel()).empty());
}

// ---- touching objects --------------------------------------------------------

// Distance alone cannot split objects that touch; convexity (LCCP) can.
class TouchingBoxes : public ::testing::Test {
 protected:
  void SetUp() override {
    cloud = render(touching_boxes(), {}, 0.0f, 11);
    candidates = after_planes(cloud);
  }
  Cloud cloud;
  Indices candidates;
};

TEST_F(TouchingBoxes, EuclideanMergesThem) {
  const auto clusters = euclidean_clusters(cloud.view(), candidates, euclidean());
  ASSERT_EQ(clusters.size(), 1u);
  EXPECT_LT(score(cloud, candidates, clusters), 0.1);
}

// Two clusters, each box matched by one of them. IoU rather than ARI: with 3 cm
// supervoxels on a 4 cm box, a supervoxel's worth of boundary points may fall
// on either side, which ARI punishes out of proportion for a 6:1 split.
// Truth is restricted to the candidates: the feet of the boxes went with the table.
void expect_two_boxes(const Cloud& cloud, const Indices& candidates,
                      const std::vector<Indices>& clusters) {
  EXPECT_EQ(clusters.size(), 2u);
  for (int label : cloud.object_labels()) {
    Indices truth;
    for (int i : candidates)
      if (cloud.labels[i] == label) truth.push_back(i);
    double best = 0;
    for (const Indices& c : clusters) best = std::max(best, iou(truth, c));
    EXPECT_GE(best, 0.8) << "box " << label;
  }
}

TEST_F(TouchingBoxes, SupervoxelSeparatesThem) {
  expect_two_boxes(cloud, candidates,
                   supervoxel_clusters(cloud.view(), cloud.color_view(), candidates, supervoxel()));
}

TEST_F(TouchingBoxes, SupervoxelSeparatesThemWithoutColours) {
  // Geometry only: the concave step from the small box's top to the big box's side.
  expect_two_boxes(cloud, candidates, supervoxel_clusters(cloud.view(), {}, candidates, supervoxel()));
}

TEST_F(TouchingBoxes, SameColourSegmentsAreJoinedAgainOnlyWhenAsked) {
  // Documented trade-off: adjacent segments of similar colour merge back (to keep
  // a mug with its handle), so same-coloured touching boxes become one object...
  std::fill(cloud.colors.begin(), cloud.colors.end(), 200);
  const auto merged = supervoxel_clusters(cloud.view(), cloud.color_view(), candidates, supervoxel());
  EXPECT_EQ(merged.size(), 1u);
  // ...unless the colour merge is switched off.
  SupervoxelParams lccp_only = supervoxel();
  lccp_only.color_merge_distance = 0;
  EXPECT_EQ(supervoxel_clusters(cloud.view(), cloud.color_view(), candidates, lccp_only).size(), 2u);
}

// ---- invalid input -----------------------------------------------------------

TEST(ClusterParams, EuclideanAndOrganizedRejectInvalidParameters) {
  const Cloud cloud = render(tabletop(), {}, 0.0f, 11);
  const Indices candidates = cloud.object_points();
  auto with = [](auto change) {
    EuclideanClusterParams params;
    change(params);
    return params;
  };
  const std::vector<EuclideanClusterParams> invalid = {
      with([](auto& p) { p.tolerance = 0; }),
      with([](auto& p) { p.tolerance = -0.01f; }),
      with([](auto& p) { p.min_size = 0; }),
      with([](auto& p) { p.min_size = 10, p.max_size = 9; }),
  };
  for (std::size_t k = 0; k < invalid.size(); ++k) {
    EXPECT_THROW(euclidean_clusters(cloud.view(), candidates, invalid[k]), InvalidArgument) << k;
    EXPECT_THROW(organized_clusters(cloud.view(), candidates, invalid[k]), InvalidArgument) << k;
  }
}

TEST(ClusterParams, OrganizedRejectsUnorganizedInput) {
  const Cloud cloud = sample_surfaces(table_and_wall(), 0.01f);
  EXPECT_THROW(organized_clusters(cloud.view(), cloud.object_points(), euclidean()), InvalidArgument);
}

TEST(ClusterParams, SupervoxelRejectsInvalidParameters) {
  const Cloud cloud = sample_surfaces(table_and_wall(), 0.01f);
  const Indices candidates = cloud.object_points();
  auto with = [](auto change) {
    SupervoxelParams params;
    change(params);
    return params;
  };
  const std::vector<SupervoxelParams> invalid = {
      with([](auto& p) { p.voxel_resolution = 0; }),
      with([](auto& p) { p.seed_resolution = p.voxel_resolution; }),
      with([](auto& p) { p.color_importance = -1; }),
      with([](auto& p) { p.spatial_importance = -1; }),
      with([](auto& p) { p.normal_importance = -1; }),
      with([](auto& p) { p.concavity_tolerance = -0.1f; }),
      with([](auto& p) { p.min_segment_size = -1; }),
      with([](auto& p) { p.min_size = 0; }),
      with([](auto& p) { p.min_size = 10, p.max_size = 9; }),
  };
  for (std::size_t k = 0; k < invalid.size(); ++k)
    EXPECT_THROW(supervoxel_clusters(cloud.view(), cloud.color_view(), candidates, invalid[k]),
                 InvalidArgument)
        << "case " << k;
}

}  // namespace
}  // namespace affordpcl::synthetic
