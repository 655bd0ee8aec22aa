#include "affordpcl/clusters.h"

#include <algorithm>
#include <functional>
#include <map>
#include <set>

#include <pcl/search/kdtree.h>
#include <pcl/segmentation/euclidean_cluster_comparator.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/lccp_segmentation.h>
#include <pcl/segmentation/organized_connected_component_segmentation.h>
#include <pcl/segmentation/supervoxel_clustering.h>

#include "affordpcl/color.h"
#include "affordpcl/filters.h"

namespace affordpcl {
namespace {

void require_sizes(int min_size, int max_size) {
  require(min_size >= 1, "min_size must be >= 1");
  require(max_size >= min_size, "max_size must be >= min_size");
}

/// Sorted clusters within the size bounds, largest first.
std::vector<Indices> finish(std::vector<Indices> clusters, int min_size, int max_size) {
  std::vector<Indices> out;
  for (auto& c : clusters) {
    if (c.size() < static_cast<std::size_t>(min_size) ||
        c.size() > static_cast<std::size_t>(max_size))
      continue;
    std::sort(c.begin(), c.end());
    out.push_back(std::move(c));
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Indices& a, const Indices& b) { return a.size() > b.size(); });
  return out;
}

/// Joins adjacent segments (members index `cloud`) whose mean colours are closer
/// than max_distance in CIELAB, in place.
void merge_similar_colours(const pcl::PointCloud<pcl::PointXYZRGBA>& cloud,
                           const std::map<std::uint32_t, std::set<std::uint32_t>>& adjacency,
                           float max_distance, std::map<std::uint32_t, Indices>& segments) {
  std::map<std::uint32_t, Eigen::Vector3f> lab;
  for (const auto& [label, members] : segments) {
    Eigen::Vector3f rgb = Eigen::Vector3f::Zero();
    for (int k : members) rgb += Eigen::Vector3f(cloud[k].r, cloud[k].g, cloud[k].b);
    lab[label] = to_lab(rgb / static_cast<float>(members.size()));
  }
  std::map<std::uint32_t, std::uint32_t> parent;
  for (const auto& entry : segments) parent[entry.first] = entry.first;
  std::function<std::uint32_t(std::uint32_t)> root = [&](std::uint32_t x) {
    return parent[x] == x ? x : parent[x] = root(parent[x]);
  };
  for (const auto& [a, neighbours] : adjacency) {
    if (!lab.count(a)) continue;
    for (std::uint32_t b : neighbours)
      if (lab.count(b) && (lab[a] - lab[b]).norm() < max_distance) parent[root(a)] = root(b);
  }
  std::map<std::uint32_t, Indices> merged;
  for (auto& [label, members] : segments) {
    Indices& target = merged[root(label)];
    target.insert(target.end(), members.begin(), members.end());
  }
  segments.swap(merged);
}

/// Supervoxels that straddle two touching objects put a sliver of one object
/// into the other's segment. Every point of a supervoxel on a segment boundary
/// goes to whichever of the adjoining segments is closest to it in colour.
void refine_boundaries(const pcl::PointCloud<pcl::PointXYZRGBA>& cloud,
                       const std::vector<std::uint32_t>& supervoxel_of,
                       const std::multimap<std::uint32_t, std::uint32_t>& adjacency,
                       std::map<std::uint32_t, Indices>& segments) {
  auto lab_of = [&](int k) {
    return to_lab(Eigen::Vector3f(cloud[k].r, cloud[k].g, cloud[k].b));
  };
  std::map<std::uint32_t, std::uint32_t> segment_of_supervoxel;
  std::map<std::uint32_t, Eigen::Vector3f> mean_lab;
  for (const auto& [label, members] : segments) {
    Eigen::Vector3f rgb = Eigen::Vector3f::Zero();
    for (int k : members) {
      segment_of_supervoxel[supervoxel_of[k]] = label;
      rgb += Eigen::Vector3f(cloud[k].r, cloud[k].g, cloud[k].b);
    }
    mean_lab[label] = to_lab(rgb / static_cast<float>(members.size()));
  }
  std::map<std::uint32_t, std::set<std::uint32_t>> neighbours;  // boundary supervoxel -> segments
  for (const auto& [a, b] : adjacency) {
    const auto sa = segment_of_supervoxel.find(a), sb = segment_of_supervoxel.find(b);
    if (sa == segment_of_supervoxel.end() || sb == segment_of_supervoxel.end() ||
        sa->second == sb->second)
      continue;
    neighbours[a].insert(sb->second);
    neighbours[b].insert(sa->second);
  }
  if (neighbours.empty()) return;

  std::map<std::uint32_t, Indices> refined;
  for (const auto& [label, members] : segments) {
    for (int k : members) {
      std::uint32_t best = label;
      const auto boundary = neighbours.find(supervoxel_of[k]);
      if (boundary != neighbours.end()) {
        const Eigen::Vector3f lab = lab_of(k);
        float best_distance = (lab - mean_lab[label]).norm();
        for (std::uint32_t other : boundary->second) {
          const float distance = (lab - mean_lab[other]).norm();
          if (distance < best_distance) {
            best = other;
            best_distance = distance;
          }
        }
      }
      refined[best].push_back(k);
    }
  }
  segments.swap(refined);
}

}  // namespace

std::vector<Indices> euclidean_clusters(const PointsView& points, const Indices& indices,
                                        const EuclideanClusterParams& params) {
  require(params.tolerance > 0, "tolerance must be positive");
  require_sizes(params.min_size, params.max_size);
  if (indices.empty()) return {};
  auto cloud = to_pcl_xyz(points);
  auto subset = pcl::make_shared<const Indices>(indices);
  auto tree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  tree->setInputCloud(cloud, subset);

  pcl::EuclideanClusterExtraction<pcl::PointXYZ> extraction;
  extraction.setClusterTolerance(params.tolerance);
  extraction.setMinClusterSize(params.min_size);
  extraction.setMaxClusterSize(params.max_size);
  extraction.setSearchMethod(tree);
  extraction.setInputCloud(cloud);
  extraction.setIndices(subset);
  std::vector<pcl::PointIndices> found;
  extraction.extract(found);

  std::vector<Indices> clusters;
  for (auto& f : found) clusters.push_back(std::move(f.indices));
  return finish(std::move(clusters), params.min_size, params.max_size);
}

std::vector<Indices> organized_clusters(const PointsView& points, const Indices& indices,
                                        const EuclideanClusterParams& params) {
  require(points.organized(), "organized clustering needs an organized (H, W, 3) cloud");
  require(params.tolerance > 0, "tolerance must be positive");
  require_sizes(params.min_size, params.max_size);
  if (indices.empty()) return {};

  // Objects cover a small part of a frame: run the connected components on the
  // image window that holds the candidates, not on the whole grid.
  std::size_t row0 = points.height, row1 = 0, col0 = points.width, col1 = 0;
  for (int i : indices) {
    const std::size_t r = i / points.width, c = i % points.width;
    row0 = std::min(row0, r);
    row1 = std::max(row1, r);
    col0 = std::min(col0, c);
    col1 = std::max(col1, c);
  }
  const std::size_t rows = row1 - row0 + 1, cols = col1 - col0 + 1;
  auto window_index = [&](int i) { return (i / points.width - row0) * cols + (i % points.width - col0); };
  auto image_index = [&](std::size_t w) {
    return static_cast<int>((row0 + w / cols) * points.width + col0 + w % cols);
  };

  // Label 1 marks candidates; everything else in the window only separates.
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>(cols, rows);
  auto labels = pcl::make_shared<pcl::PointCloud<pcl::Label>>(cols, rows);
  for (std::size_t w = 0; w < rows * cols; ++w) {
    (*cloud)[w].getVector3fMap() = points[image_index(w)];
    (*labels)[w].label = 0;
  }
  cloud->is_dense = false;
  for (int i : indices) (*labels)[window_index(i)].label = 1;
  // EuclideanClusterComparator's "exclude labels" act as an include list in
  // PCL 1.13, so we pass the label to keep.
  auto keep = pcl::make_shared<std::set<std::uint32_t>>(std::set<std::uint32_t>{1});

  using Comparator = pcl::EuclideanClusterComparator<pcl::PointXYZ, pcl::Label>;
  auto comparator = pcl::make_shared<Comparator>();
  comparator->setInputCloud(cloud);
  comparator->setLabels(labels);
  comparator->setExcludeLabels(keep);
  comparator->setDistanceThreshold(params.tolerance, false);

  // Fresh output cloud on every call: reusing it hangs segment() in 1.13.
  pcl::OrganizedConnectedComponentSegmentation<pcl::PointXYZ, pcl::Label> segmentation(comparator);
  segmentation.setInputCloud(cloud);
  pcl::PointCloud<pcl::Label> components;
  std::vector<pcl::PointIndices> found;
  segmentation.segment(components, found);

  std::vector<Indices> clusters;
  for (const auto& f : found) {
    // Components also form among non-candidates (as singletons); keep candidates only.
    Indices members;
    for (int w : f.indices)
      if ((*labels)[w].label == 1) members.push_back(image_index(static_cast<std::size_t>(w)));
    clusters.push_back(std::move(members));
  }
  return finish(std::move(clusters), params.min_size, params.max_size);
}

std::vector<Indices> supervoxel_clusters(const PointsView& points, const ColorsView& colors,
                                         const Indices& indices, const SupervoxelParams& params) {
  require(params.voxel_resolution > 0, "voxel_resolution must be positive");
  require(params.seed_resolution > params.voxel_resolution,
          "seed_resolution must be larger than voxel_resolution");
  require(params.color_importance >= 0 && params.spatial_importance >= 0 &&
              params.normal_importance >= 0,
          "importances must be >= 0");
  require(params.concavity_tolerance >= 0, "concavity_tolerance must be >= 0");
  require(params.min_segment_size >= 0, "min_segment_size must be >= 0");
  require_sizes(params.min_size, params.max_size);
  if (indices.empty()) return {};

  // PCL's octree asserts (aborting the process) when its keys overflow.
  Eigen::Vector3f lower = points[indices.front()], upper = lower;
  for (int i : indices) {
    lower = lower.cwiseMin(points[i]);
    upper = upper.cwiseMax(points[i]);
  }
  require(((upper - lower) / params.seed_resolution).maxCoeff() < float(1 << 20) &&
              ((upper - lower) / params.voxel_resolution).maxCoeff() < float(1 << 20) &&
              lower.cwiseAbs().maxCoeff() < 1e6f && upper.cwiseAbs().maxCoeff() < 1e6f,
          "the points span too many voxels for supervoxel clustering (more than 2^20 per axis, "
          "or beyond 1e6 m): raise voxel_resolution or crop the cloud");

  // VCCS works on the candidate points only, so that the planes cannot connect
  // objects. It voxelises its input anyway: handing it one centroid per voxel
  // (with the voxel's mean colour) makes its octree several times cheaper to
  // build, and the voxel grid maps the result back to the points.
  const VoxelGrid grid = voxel_grid(points, colors, indices, params.voxel_resolution);
  const VoxelMembers members_of(grid, indices);
  using PointT = pcl::PointXYZRGBA;
  auto cloud = pcl::make_shared<pcl::PointCloud<PointT>>();
  cloud->resize(grid.voxels());
  for (std::size_t v = 0; v < grid.voxels(); ++v) {
    auto& q = (*cloud)[v];
    q.getVector3fMap() = Eigen::Map<const Eigen::Vector3f>(&grid.centroids[3 * v]);
    if (grid.colors.empty()) {
      q.r = q.g = q.b = 255;
    } else {
      q.r = grid.colors[3 * v];
      q.g = grid.colors[3 * v + 1];
      q.b = grid.colors[3 * v + 2];
    }
    q.a = 255;
  }

  pcl::SupervoxelClustering<PointT> vccs(params.voxel_resolution, params.seed_resolution);
  vccs.setUseSingleCameraTransform(false);
  vccs.setInputCloud(cloud);
  vccs.setColorImportance(params.color_importance);
  vccs.setSpatialImportance(params.spatial_importance);
  vccs.setNormalImportance(params.normal_importance);
  std::map<std::uint32_t, pcl::Supervoxel<PointT>::Ptr> supervoxels;
  vccs.extract(supervoxels);
  if (supervoxels.empty()) return {};
  std::multimap<std::uint32_t, std::uint32_t> adjacency;
  vccs.getSupervoxelAdjacency(adjacency);

  pcl::LCCPSegmentation<PointT> lccp;
  lccp.setConcavityToleranceThreshold(params.concavity_tolerance * 180.0f / static_cast<float>(M_PI));
  lccp.setSanityCheck(params.sanity_check);
  lccp.setSmoothnessCheck(true, params.voxel_resolution, params.seed_resolution,
                          params.smoothness_threshold);
  lccp.setKFactor(params.extended_convexity ? 1 : 0);
  lccp.setMinSegmentSize(static_cast<std::uint32_t>(params.min_segment_size));
  lccp.setInputSupervoxels(supervoxels, adjacency);
  lccp.segment();

  // getLabeledCloud labels the input points in input order (0 = in no supervoxel).
  auto labeled = vccs.getLabeledCloud();
  std::vector<std::uint32_t> supervoxel_of(labeled->size());
  for (std::size_t k = 0; k < labeled->size(); ++k) supervoxel_of[k] = (*labeled)[k].label;
  lccp.relabelCloud(*labeled);
  std::map<std::uint32_t, Indices> by_label;
  for (std::size_t k = 0; k < labeled->size(); ++k) {
    const std::uint32_t label = (*labeled)[k].label;
    if (label != 0) by_label[label].push_back(static_cast<int>(k));
  }
  if (!colors.empty() && params.color_merge_distance > 0) {
    std::map<std::uint32_t, std::set<std::uint32_t>> adjacent_segments;
    lccp.getSegmentAdjacencyMap(adjacent_segments);
    merge_similar_colours(*cloud, adjacent_segments, params.color_merge_distance, by_label);
    refine_boundaries(*cloud, supervoxel_of, adjacency, by_label);
  }
  std::vector<Indices> clusters;
  for (const auto& entry : by_label) clusters.push_back(members_of.expand(entry.second));
  return finish(std::move(clusters), params.min_size, params.max_size);
}

}  // namespace affordpcl
