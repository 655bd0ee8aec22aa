#include "affordpcl/segmentation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <limits>

#include "affordpcl/filters.h"
#include "affordpcl/relations.h"

namespace affordpcl {
namespace {

class StageTimer {
 public:
  explicit StageTimer(std::vector<std::pair<std::string, double>>& sink) : sink_(sink) {}
  void lap(const std::string& stage) {
    const auto now = std::chrono::steady_clock::now();
    sink_.emplace_back(stage, std::chrono::duration<double, std::milli>(now - last_).count());
    last_ = now;
  }

 private:
  std::vector<std::pair<std::string, double>>& sink_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

std::vector<Indices> cluster(const PointsView& points, const ColorsView& colors,
                             const Indices& remaining, const SceneParams& params) {
  switch (params.cluster_method) {
    case ClusterMethod::Euclidean:
      return euclidean_clusters(points, remaining, params.euclidean);
    case ClusterMethod::Organized:
      return organized_clusters(points, remaining, params.euclidean);
    case ClusterMethod::Supervoxel:
      return supervoxel_clusters(points, colors, remaining, params.supervoxel);
  }
  return {};
}

PlaneRemovalResult planes(const PointsView& points, const Indices& finite,
                          const SceneParams& params) {
  PlaneRemovalResult removal{{}, finite};
  switch (params.plane_method) {
    case PlaneMethod::Ransac:
      removal = remove_planes_ransac(points, finite, params.ransac);
      break;
    case PlaneMethod::Organized:
      removal = remove_planes_organized(points, params.organized);
      break;
    case PlaneMethod::None:
      break;
  }
  if (params.supports_only) keep_support_planes(points, removal, params.support);
  return removal;
}

/// Objects standing on a plane lose their bottom to it: every point within the
/// inlier band went to the plane. A band point above the plane that lies right
/// under the lowest visible part of an object (its points less than
/// kFootprintHeight above the plane, projected onto it in cells of `cell`
/// metres) belongs to the object. Only the lowest part counts, because an
/// oblique sensor sees the plane under an overhang (a ball, a duck's breast).
constexpr float kFootprintHeight = 0.02f;  // metres above the plane

void reclaim_object_bottoms(const PointsView& points, std::vector<Plane>& planes,
                            std::vector<Indices>& clusters, float cell) {
  constexpr std::size_t kMaxGridCells = std::size_t{1} << 24;
  for (Plane& plane : planes) {
    const Eigen::Vector3f n = plane.coefficients.head<3>();
    const float d = plane.coefficients[3];
    const Eigen::Vector3f e1 = n.unitOrthogonal(), e2 = n.cross(e1);
    auto in_plane = [&](const Eigen::Vector3f& p) { return Eigen::Vector2f(e1.dot(p), e2.dot(p)); };

    // The lowest part of every object, and its extent on the plane.
    std::vector<std::pair<int, Eigen::Vector2f>> low;
    low.reserve(std::accumulate(clusters.begin(), clusters.end(), std::size_t{0},
                                [](std::size_t n, const Indices& c) { return n + c.size(); }));
    Eigen::Vector2f lower(INFINITY, INFINITY), upper(-INFINITY, -INFINITY);
    for (std::size_t c = 0; c < clusters.size(); ++c)
      for (int i : clusters[c])
        if (n.dot(points[i]) + d <= kFootprintHeight) {
          const Eigen::Vector2f uv = in_plane(points[i]);
          low.emplace_back(static_cast<int>(c), uv);
          lower = lower.cwiseMin(uv);
          upper = upper.cwiseMax(uv);
        }
    if (low.empty()) continue;

    // A dense grid of footprint cells over that extent (coarser if it would be
    // huge): -1 = no object, -2 = several objects, else the object.
    float size = cell;
    auto columns = [&] { return static_cast<std::size_t>((upper - lower).x() / size) + 1; };
    auto rows = [&] { return static_cast<std::size_t>((upper - lower).y() / size) + 1; };
    while (columns() * rows() > kMaxGridCells) size *= 2;
    const std::size_t width = columns(), height = rows();
    std::vector<int> owner(width * height, -1);
    const float inverse_size = 1.0f / size;
    auto cell_of = [&](const Eigen::Vector2f& uv) {
      return static_cast<std::size_t>((uv.y() - lower.y()) * inverse_size) * width +
             static_cast<std::size_t>((uv.x() - lower.x()) * inverse_size);
    };
    for (const auto& [c, uv] : low) {
      int& o = owner[cell_of(uv)];
      o = (o == -1 || o == c) ? c : -2;
    }

    Indices kept;
    kept.reserve(plane.inliers.size());
    std::vector<Indices> gained(clusters.size());
    for (int i : plane.inliers) {
      const Eigen::Vector3f p = points[i];
      int o = -1;
      // Cheapest test first: most plane points are below it or far from objects.
      if (n.dot(p) + d > 0) {
        const Eigen::Vector2f uv = in_plane(p);
        if ((uv.array() >= lower.array()).all() && (uv.array() <= upper.array()).all())
          o = owner[cell_of(uv)];
      }
      if (o < 0)
        kept.push_back(i);
      else
        gained[o].push_back(i);
    }
    plane.inliers.swap(kept);
    for (std::size_t c = 0; c < clusters.size(); ++c) {
      if (gained[c].empty()) continue;
      const auto middle = clusters[c].insert(clusters[c].end(), gained[c].begin(), gained[c].end());
      std::inplace_merge(clusters[c].begin(), middle, clusters[c].end());  // both ascending
    }
  }
}

}  // namespace

SceneSegmentation segment_objects(const PointsView& points, const ColorsView& colors,
                                  const SceneParams& params) {
  require(params.voxel_size >= 0, "voxel_size must be >= 0");
  const bool organized_stage = params.plane_method == PlaneMethod::Organized ||
                               params.cluster_method == ClusterMethod::Organized;
  require(!organized_stage || points.organized(),
          "organized planes or clusters need an organized (H, W, 3) cloud");
  require(!(organized_stage && params.voxel_size > 0),
          "a voxel grid discards the pixel layout: use voxel_size=0 with organized methods");

  SceneSegmentation out;
  StageTimer timer(out.timings_ms);
  const Indices finite = finite_indices(points);
  require(!finite.empty(), "the cloud has no finite points");
  timer.lap("finite");

  std::vector<Indices> clusters;
  if (params.voxel_size > 0) {
    const VoxelGrid grid = voxel_grid(points, colors, finite, params.voxel_size);
    const PointsView centroids{grid.centroids.data(), grid.voxels(), grid.voxels(), 1};
    const ColorsView voxel_colors{grid.colors.empty() ? nullptr : grid.colors.data(), grid.voxels()};
    const VoxelMembers mapping(grid, finite);
    timer.lap("voxel_grid");
    Indices all_voxels(grid.voxels());
    for (std::size_t v = 0; v < all_voxels.size(); ++v) all_voxels[v] = static_cast<int>(v);
    PlaneRemovalResult removal = planes(centroids, all_voxels, params);
    for (Plane& plane : removal.planes) out.planes.push_back({plane.coefficients, mapping.expand(plane.inliers)});
    timer.lap("planes");
    for (const Indices& c : cluster(centroids, voxel_colors, removal.remaining, params))
      clusters.push_back(mapping.expand(c));
    timer.lap("clusters");
  } else {
    PlaneRemovalResult removal = planes(points, finite, params);
    out.planes = std::move(removal.planes);
    timer.lap("planes");
    clusters = cluster(points, colors, removal.remaining, params);
    timer.lap("clusters");
  }

  if (params.bottom_cell_size > 0) {
    reclaim_object_bottoms(points, out.planes, clusters, params.bottom_cell_size);
    timer.lap("bottoms");
  }
  // Voxel counts and reclaimed bottoms change sizes: order objects by points.
  std::stable_sort(clusters.begin(), clusters.end(),
                   [](const Indices& a, const Indices& b) { return a.size() > b.size(); });

  for (Indices& members : clusters) {
    if (members.size() < 3) continue;
    SceneObject object;
    object.properties = object_properties(points, colors, members, params.properties);
    object.indices = std::move(members);
    out.objects.push_back(std::move(object));
  }
  timer.lap("properties");

  if (params.describe) {
    const std::size_t bins = static_cast<std::size_t>(params.convexity ? 2 : 1) *
                             params.angle_bins * params.distance_bins;
    for (SceneObject& object : out.objects) {
      const Texlets texlets = extract_texlets(points, colors, object.indices, params.texlets);
      object.n_texlets = texlets.size();
      object.texlet_cell_size = texlets.cell_size;
      object.descriptor = texlets.size() >= 2
                              ? relation_histogram(texlets.positions.data(), texlets.normals.data(),
                                                   texlets.size(), params.angle_bins,
                                                   params.distance_bins, params.convexity)
                              : std::vector<float>(bins, std::numeric_limits<float>::quiet_NaN());
    }
    timer.lap("descriptors");
  }
  return out;
}

}  // namespace affordpcl
