// The whole scene pipeline on synthetic tabletops, for every supported
// combination of input layout, plane method, cluster method and voxel grid.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "affordpcl/segmentation.h"
#include "synthetic.h"

namespace affordpcl::synthetic {
namespace {

struct Combo {
  const char* name;
  bool organized;  // rendered 320 x 240 frame, else sampled surfaces
  PlaneMethod planes;
  ClusterMethod clusters;
  float voxel_size;
};

// Lets gtest name the combination in failure messages.
void PrintTo(const Combo& combo, std::ostream* os) { *os << combo.name; }

// Parameters sized for our small synthetic scenes; everything else is default.
SceneParams params_for(const Combo& combo) {
  SceneParams p;
  p.voxel_size = combo.voxel_size;
  p.plane_method = combo.planes;
  p.cluster_method = combo.clusters;
  p.ransac.min_inliers = 2000;
  p.organized.min_inliers = 2000;
  p.euclidean.min_size = 50;
  p.supervoxel.min_size = 50;
  return p;
}

Cloud scene_for(const Combo& combo) {
  return combo.organized ? render(tabletop(), {}, 0.0f, 2)
                         : sample_surfaces(table_and_wall(), 0.005f, 0.0f, 2);
}

const Combo kSupported[] = {
    {"sampled_ransac_euclidean", false, PlaneMethod::Ransac, ClusterMethod::Euclidean, 0},
    {"sampled_ransac_supervoxel", false, PlaneMethod::Ransac, ClusterMethod::Supervoxel, 0},
    {"sampled_ransac_euclidean_voxels", false, PlaneMethod::Ransac, ClusterMethod::Euclidean, 0.005f},
    {"sampled_ransac_supervoxel_voxels", false, PlaneMethod::Ransac, ClusterMethod::Supervoxel, 0.005f},
    {"frame_ransac_euclidean", true, PlaneMethod::Ransac, ClusterMethod::Euclidean, 0},
    {"frame_ransac_organized", true, PlaneMethod::Ransac, ClusterMethod::Organized, 0},
    {"frame_ransac_supervoxel", true, PlaneMethod::Ransac, ClusterMethod::Supervoxel, 0},
    {"frame_ransac_euclidean_voxels", true, PlaneMethod::Ransac, ClusterMethod::Euclidean, 0.005f},
    {"frame_ransac_supervoxel_voxels", true, PlaneMethod::Ransac, ClusterMethod::Supervoxel, 0.005f},
    {"frame_organized_euclidean", true, PlaneMethod::Organized, ClusterMethod::Euclidean, 0},
    {"frame_organized_organized", true, PlaneMethod::Organized, ClusterMethod::Organized, 0},
    {"frame_organized_supervoxel", true, PlaneMethod::Organized, ClusterMethod::Supervoxel, 0},
};

class SegmentScene : public ::testing::TestWithParam<Combo> {};

TEST_P(SegmentScene, FindsEveryObjectAndDescribesIt) {
  const Cloud cloud = scene_for(GetParam());
  const SceneSegmentation result = segment_objects(cloud.view(), cloud.color_view(), params_for(GetParam()));
  EXPECT_FALSE(result.planes.empty());
  ASSERT_FALSE(result.objects.empty());

  for (std::size_t k = 0; k < result.objects.size(); ++k) {
    const SceneObject& o = result.objects[k];
    EXPECT_TRUE(std::is_sorted(o.indices.begin(), o.indices.end()));
    if (k > 0) {
      EXPECT_GE(result.objects[k - 1].indices.size(), o.indices.size()) << "largest first";
    }
    EXPECT_EQ(o.properties.n_points, o.indices.size());
    ASSERT_EQ(o.descriptor.size(), 144u);
  }

  // Each true object is found (IoU >= 0.5) and its descriptor is a distribution.
  for (int label : cloud.object_labels()) {
    const Indices truth = cloud.with_label(label);
    double best = 0;
    const SceneObject* match = nullptr;
    for (const SceneObject& o : result.objects) {
      const double overlap = iou(truth, o.indices);
      if (overlap > best) best = overlap, match = &o;
    }
    ASSERT_GE(best, 0.5) << "object " << label << " (" << truth.size() << " points) not found";
    EXPECT_GE(match->n_texlets, 2u);
    double sum = 0;
    for (float v : match->descriptor) {
      EXPECT_TRUE(std::isfinite(v));
      EXPECT_GE(v, 0.0f);
      sum += v;
    }
    EXPECT_NEAR(sum, 1.0, 1e-4) << "object " << label;
  }

  // Every stage reports a time, the voxel grid only when there is one.
  const bool has_grid = std::any_of(result.timings_ms.begin(), result.timings_ms.end(),
                                    [](const auto& t) { return t.first == "voxel_grid"; });
  EXPECT_EQ(has_grid, GetParam().voxel_size > 0);
  for (const auto& t : result.timings_ms) EXPECT_GE(t.second, 0.0) << t.first;
}

INSTANTIATE_TEST_SUITE_P(Combos, SegmentScene, ::testing::ValuesIn(kSupported),
                         [](const auto& info) { return std::string(info.param.name); });

// ---- invalid combinations ----------------------------------------------------------

TEST(SegmentSceneInvalid, OrganizedMethodsWithAVoxelGridThrow) {
  const Cloud frame = render(tabletop(), {}, 0.0f, 2);
  const Combo combos[] = {
      {"", true, PlaneMethod::Organized, ClusterMethod::Euclidean, 0.005f},
      {"", true, PlaneMethod::Organized, ClusterMethod::Supervoxel, 0.005f},
      {"", true, PlaneMethod::Organized, ClusterMethod::Organized, 0.005f},
      {"", true, PlaneMethod::Ransac, ClusterMethod::Organized, 0.005f},
  };
  for (const Combo& c : combos)
    EXPECT_THROW(segment_objects(frame.view(), frame.color_view(), params_for(c)), InvalidArgument);
}

TEST(SegmentSceneInvalid, OrganizedMethodsOnAnUnorganizedCloudThrow) {
  const Cloud cloud = sample_surfaces(table_and_wall(), 0.01f);
  const Combo combos[] = {
      {"", false, PlaneMethod::Organized, ClusterMethod::Euclidean, 0},
      {"", false, PlaneMethod::Ransac, ClusterMethod::Organized, 0},
  };
  for (const Combo& c : combos)
    EXPECT_THROW(segment_objects(cloud.view(), cloud.color_view(), params_for(c)), InvalidArgument);
}

TEST(SegmentSceneInvalid, NegativeVoxelSizeAndEmptyCloudsThrow) {
  const Cloud cloud = sample_surfaces(table_and_wall(), 0.01f);
  SceneParams p = params_for(kSupported[0]);
  p.voxel_size = -0.01f;
  EXPECT_THROW(segment_objects(cloud.view(), cloud.color_view(), p), InvalidArgument);

  const std::vector<float> missing(3 * 10, std::numeric_limits<float>::quiet_NaN());
  EXPECT_THROW(segment_objects(PointsView{missing.data(), 10, 10, 1}, {}, params_for(kSupported[0])),
               InvalidArgument);
}

// ---- options ---------------------------------------------------------------------

TEST(SegmentSceneOptions, WithoutDescribeNoTexletsAreComputed) {
  const Cloud cloud = sample_surfaces(table_and_wall(), 0.005f);
  SceneParams p = params_for(kSupported[0]);
  p.describe = false;
  const SceneSegmentation result = segment_objects(cloud.view(), cloud.color_view(), p);
  ASSERT_EQ(result.objects.size(), cloud.object_labels().size());
  for (const SceneObject& o : result.objects) {
    EXPECT_TRUE(o.descriptor.empty());
    EXPECT_EQ(o.n_texlets, 0u);
  }
}

TEST(SegmentSceneOptions, DescriptorFollowsTheBinCounts) {
  const Cloud cloud = sample_surfaces(table_and_wall(), 0.005f);
  SceneParams p = params_for(kSupported[0]);
  p.angle_bins = 6;
  p.distance_bins = 4;
  for (const SceneObject& o : segment_objects(cloud.view(), cloud.color_view(), p).objects) {
    ASSERT_EQ(o.descriptor.size(), 24u);
    EXPECT_NEAR(std::accumulate(o.descriptor.begin(), o.descriptor.end(), 0.0), 1.0, 1e-4);
  }
}

TEST(SegmentSceneOptions, ConvexitySplitDoublesTheDescriptor) {
  const Cloud cloud = sample_surfaces(table_and_wall(), 0.005f);
  SceneParams p = params_for(kSupported[0]);
  const auto plain = segment_objects(cloud.view(), cloud.color_view(), p).objects;
  p.convexity = true;
  const auto split = segment_objects(cloud.view(), cloud.color_view(), p).objects;
  ASSERT_EQ(plain.size(), split.size());
  for (std::size_t k = 0; k < split.size(); ++k) {
    ASSERT_EQ(split[k].descriptor.size(), 288u);
    for (std::size_t b = 0; b < 144; ++b)
      EXPECT_NEAR(split[k].descriptor[b] + split[k].descriptor[144 + b], plain[k].descriptor[b], 1e-5);
  }
}

TEST(SegmentSceneOptions, ObjectPropertiesMatchTheTrueColours) {
  // The red box is the largest object of the sampled scene; its hue must be red.
  const Cloud cloud = sample_surfaces(table_and_wall(), 0.005f);
  const SceneSegmentation result = segment_objects(cloud.view(), cloud.color_view(), params_for(kSupported[0]));
  ASSERT_FALSE(result.objects.empty());
  const ObjectProperties& p = result.objects[0].properties;
  EXPECT_GE(iou(cloud.with_label(kFirstObject), result.objects[0].indices), 0.5);
  ASSERT_FALSE(p.achromatic);
  EXPECT_LT(std::min(p.hue, 360.0f - p.hue), 5.0f) << p.hue;
}

}  // namespace
}  // namespace affordpcl::synthetic
