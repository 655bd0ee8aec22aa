#include "affordpcl/planes.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <random>

#include <Eigen/Eigenvalues>
#include <pcl/features/integral_image_normal.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_plane.h>
#include <pcl/segmentation/organized_multi_plane_segmentation.h>

#include "affordpcl/quiet_pcl.h"

namespace affordpcl {
namespace {

Eigen::Vector4f oriented_toward_origin(Eigen::Vector4f plane) {
  plane /= plane.head<3>().norm();
  if (plane[3] < 0) plane = -plane;
  return plane;
}

Indices within_distance(const PointsView& points, const Indices& candidates,
                        const Eigen::Vector4f& plane, float threshold, float threshold_range) {
  Indices out;
  out.reserve(candidates.size());
  const float inverse_range2 = threshold_range > 0 ? 1.0f / (threshold_range * threshold_range) : 0;
  for (int i : candidates) {
    const auto p = points[i];
    const float distance = std::abs(plane.head<3>().dot(p) + plane[3]);
    const float scale = std::max(1.0f, p.squaredNorm() * inverse_range2);
    if (distance <= threshold * scale) out.push_back(i);
  }
  return out;
}

Indices without(const Indices& sorted_all, const Indices& sorted_removed) {
  Indices out;
  out.reserve(sorted_all.size() - std::min(sorted_all.size(), sorted_removed.size()));
  std::set_difference(sorted_all.begin(), sorted_all.end(), sorted_removed.begin(),
                      sorted_removed.end(), std::back_inserter(out));
  return out;
}

/// Every k-th of `indices`, k chosen so that at most `limit` remain: outlines
/// and majorities need no more.
Indices thinned(const Indices& indices, std::size_t limit) {
  const std::size_t stride = std::max<std::size_t>(1, (indices.size() + limit - 1) / limit);
  Indices out;
  out.reserve(indices.size() / stride + 1);
  for (std::size_t k = 0; k < indices.size(); k += stride) out.push_back(indices[k]);
  return out;
}

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

/// Convex hull, counter-clockwise (Andrew's monotone chain).
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return p;
  std::vector<Eigen::Vector2d> hull(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {  // lower chain
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, lower = k + 1; i-- > 0;) {  // upper chain
    while (k >= lower && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  hull.resize(k - 1);  // the last point repeats the first
  return hull;
}

/// Whether q lies inside the counter-clockwise convex `hull` by at least `margin`.
bool inside(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& q, double margin) {
  if (hull.size() < 3) return false;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % hull.size()];
    if (cross(a, b, q) < margin * (b - a).norm()) return false;
  }
  return true;
}

}  // namespace

Eigen::Vector4f fit_plane(const PointsView& points, const Indices& indices) {
  require(indices.size() >= 3, "a plane needs at least 3 points");
  const Moments m = moments(points, indices);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(m.covariance);
  const Eigen::Vector3d normal = solver.eigenvectors().col(0);
  Eigen::Vector4f plane;
  plane << normal.cast<float>(), static_cast<float>(-normal.dot(m.mean));
  return oriented_toward_origin(plane);
}

PlaneRemovalResult remove_planes_ransac(const PointsView& points, const Indices& candidates,
                                        const RansacPlaneParams& params) {
  QuietPcl quiet;  // a collinear random sample is part of RANSAC, not news for the user
  require(params.max_planes >= 0, "max_planes must be >= 0");
  require(params.distance_threshold > 0, "distance_threshold must be positive");
  require(params.threshold_range >= 0, "threshold_range must be >= 0");
  require(params.min_inliers >= 3, "min_inliers must be >= 3");
  require(params.max_iterations >= 1, "max_iterations must be >= 1");
  require(params.sample_size >= 3, "sample_size must be >= 3");

  PlaneRemovalResult result;
  result.remaining = candidates.empty() ? finite_indices(points) : candidates;
  if (!std::is_sorted(result.remaining.begin(), result.remaining.end()))
    std::sort(result.remaining.begin(), result.remaining.end());
  std::mt19937 rng(params.seed);

  for (int plane_count = 0; plane_count < params.max_planes; ++plane_count) {
    Indices& pool = result.remaining;
    if (pool.size() < static_cast<std::size_t>(params.min_inliers)) break;

    // Random subset of the pool, drawn with replacement (cheaper; duplicates do
    // not bias the hypothesis scores). RANSAC sees only the subset, copied into
    // a small PCL cloud of its own.
    const std::size_t k = std::min<std::size_t>(params.sample_size, pool.size());
    std::vector<float> subset(3 * k);
    auto sample = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    sample->resize(k);
    std::uniform_int_distribution<std::size_t> pick(0, pool.size() - 1);
    for (std::size_t s = 0; s < k; ++s) {
      const auto q = points[pool[pick(rng)]];
      (*sample)[s].getVector3fMap() = q;
      std::copy(q.data(), q.data() + 3, subset.begin() + 3 * s);
    }

    auto model = pcl::make_shared<pcl::SampleConsensusModelPlane<pcl::PointXYZ>>(sample);
    pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(model, params.distance_threshold);
    ransac.setMaxIterations(params.max_iterations);
    if (!ransac.computeModel()) break;
    Eigen::VectorXf coefficients;
    ransac.getModelCoefficients(coefficients);
    if (coefficients.size() != 4) break;

    // Refine on the subset: refit to the inliers of the range-scaled band and
    // select again, twice (a band around a slightly wrong guess cuts the noise
    // asymmetrically). Then select among all points once and refit to them.
    const PointsView subset_view{subset.data(), k, k, 1};
    Indices all_subset(k);
    std::iota(all_subset.begin(), all_subset.end(), 0);
    Eigen::Vector4f plane = oriented_toward_origin(coefficients.head<4>());
    for (int refinement = 0; refinement < 2; ++refinement) {
      const Indices near = within_distance(subset_view, all_subset, plane,
                                           params.distance_threshold, params.threshold_range);
      if (near.size() < 3) break;
      plane = fit_plane(subset_view, near);
    }
    Indices inliers =
        within_distance(points, pool, plane, params.distance_threshold, params.threshold_range);
    if (inliers.size() < static_cast<std::size_t>(params.min_inliers)) break;
    plane = fit_plane(points, inliers);

    pool = without(pool, inliers);
    result.planes.push_back({plane, std::move(inliers)});
  }
  return result;
}

PlaneRemovalResult remove_planes_organized(const PointsView& points,
                                           const OrganizedPlaneParams& params) {
  require(points.organized(), "the organized path needs an organized (H, W, 3) cloud");
  require(params.normal_smoothing_size >= 1, "normal_smoothing_size must be >= 1");
  // Integral-image normals need their smoothing window inside the image.
  const auto min_side = static_cast<std::size_t>(std::ceil(params.normal_smoothing_size)) + 1;
  require(points.width >= min_side && points.height >= min_side,
          "the organized path needs an image of at least " + std::to_string(min_side) + " x " +
              std::to_string(min_side) + " pixels");
  require(params.max_planes >= 0, "max_planes must be >= 0");
  require(params.distance_threshold > 0, "distance_threshold must be positive");
  require(params.angular_threshold > 0, "angular_threshold must be positive");
  require(params.threshold_range >= 0, "threshold_range must be >= 0");
  require(params.min_inliers >= 3, "min_inliers must be >= 3");

  auto cloud = to_pcl_xyz(points);
  auto normals = pcl::make_shared<pcl::PointCloud<pcl::Normal>>();
  pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> estimator;
  // Average 3-D gradients: a fraction of the cost of per-pixel covariances, and
  // planes are what it estimates well.
  estimator.setNormalEstimationMethod(estimator.AVERAGE_3D_GRADIENT);
  estimator.setMaxDepthChangeFactor(params.max_depth_change_factor);
  estimator.setNormalSmoothingSize(params.normal_smoothing_size);
  estimator.setInputCloud(cloud);
  estimator.compute(*normals);

  pcl::OrganizedMultiPlaneSegmentation<pcl::PointXYZ, pcl::Normal, pcl::Label> segmenter;
  // Noise breaks a plane into many regions: let small ones through and apply
  // min_inliers to the merged plane.
  segmenter.setMinInliers(static_cast<unsigned>(std::max(50, params.min_inliers / 50)));
  segmenter.setAngularThreshold(params.angular_threshold);
  segmenter.setDistanceThreshold(params.distance_threshold);
  segmenter.setMaximumCurvature(params.max_curvature);
  segmenter.setInputNormals(normals);
  segmenter.setInputCloud(cloud);

  // Fresh output containers on every call: reusing them segfaults in 1.13. No
  // refinement pass: the least-squares refit below does that job for less.
  std::vector<pcl::ModelCoefficients> coefficients;
  std::vector<pcl::PointIndices> inliers;
  segmenter.segment(coefficients, inliers);

  // With noise, one physical plane comes out as several regions. Regions that
  // agree in normal and offset are one plane; its inliers are then selected by
  // distance, as on the RANSAC path, so that holes left by noisy normals close.
  struct Candidate {
    Eigen::Vector4f coefficients;
    Indices members;
  };
  std::vector<Candidate> candidates;
  std::vector<std::size_t> order(inliers.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return inliers[a].indices.size() > inliers[b].indices.size();
  });
  const float cos_merge = std::cos(2 * params.angular_threshold);
  for (std::size_t r : order) {
    if (coefficients[r].values.size() != 4) continue;
    const Eigen::Vector4f plane = oriented_toward_origin(Eigen::Vector4f(
        coefficients[r].values[0], coefficients[r].values[1], coefficients[r].values[2],
        coefficients[r].values[3]));
    auto same = std::find_if(candidates.begin(), candidates.end(), [&](const Candidate& c) {
      return c.coefficients.head<3>().dot(plane.head<3>()) > cos_merge &&
             std::abs(c.coefficients[3] - plane[3]) < 2 * params.distance_threshold;
    });
    if (same == candidates.end()) {
      candidates.push_back({plane, inliers[r].indices});
    } else {
      same->members.insert(same->members.end(), inliers[r].indices.begin(), inliers[r].indices.end());
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return a.members.size() > b.members.size();
  });

  PlaneRemovalResult result;
  result.remaining = finite_indices(points);
  for (const Candidate& candidate : candidates) {
    if (result.planes.size() >= static_cast<std::size_t>(params.max_planes)) break;
    if (candidate.members.size() < static_cast<std::size_t>(params.min_inliers)) break;
    const Eigen::Vector4f plane = fit_plane(points, candidate.members);
    Indices selected = within_distance(points, result.remaining, plane, params.distance_threshold,
                                       params.threshold_range);
    // A second candidate for a plane already removed finds nothing left.
    if (selected.size() < static_cast<std::size_t>(params.min_inliers)) continue;
    result.remaining = without(result.remaining, selected);
    result.planes.push_back({plane, std::move(selected)});
  }
  std::stable_sort(result.planes.begin(), result.planes.end(), [](const Plane& a, const Plane& b) {
    return a.inliers.size() > b.inliers.size();
  });
  return result;
}

void keep_support_planes(const PointsView& points, PlaneRemovalResult& removal,
                         const SupportParams& params) {
  require(params.min_height >= 0, "support min_height must be >= 0");
  require(params.max_height > params.min_height, "support max_height must exceed min_height");
  require(params.margin >= 0, "support margin must be >= 0");
  require(params.min_standing >= 0, "support min_standing must be >= 0");
  // A few thousand points trace an outline and decide a count or a majority.
  constexpr std::size_t kOutlinePoints = 4096, kVotes = 4096;

  // A plane seen from its sensor side: its coefficients and convex outline in a basis of it.
  struct Outline {
    Eigen::Vector4d plane;
    Eigen::Vector3d e1, e2;
    std::vector<Eigen::Vector2d> hull;
    // Height above the plane when inside the outline by margin, else -infinity.
    double height_over(const Eigen::Vector3d& p, double margin) const {
      const Eigen::Vector2d uv(e1.dot(p), e2.dot(p));
      return inside(hull, uv, margin) ? plane.head<3>().dot(p) + plane[3] : -INFINITY;
    }
  };
  auto outline_of = [&](const Plane& plane) {
    Outline o;
    o.plane = plane.coefficients.cast<double>();
    o.e1 = o.plane.head<3>().unitOrthogonal();
    o.e2 = o.plane.head<3>().cross(o.e1);
    std::vector<Eigen::Vector2d> uv;
    for (int i : thinned(plane.inliers, kOutlinePoints)) {
      const Eigen::Vector3d p = points[i].cast<double>();
      uv.emplace_back(o.e1.dot(p), o.e2.dot(p));
    }
    o.hull = convex_hull(std::move(uv));
    return o;
  };
  // How many of `sample` lie inside the outline of `o` at a height in (low, high].
  auto count_over = [&](const Indices& sample, const Outline& o, double low, double high) {
    return static_cast<std::size_t>(std::count_if(sample.begin(), sample.end(), [&](int i) {
      const double h = o.height_over(points[i].cast<double>(), params.margin);
      return h > low && h <= high;
    }));
  };
  // How many of `sample` lie more than min_height below `o`, anywhere.
  auto count_below = [&](const Indices& sample, const Outline& o) {
    return static_cast<std::size_t>(std::count_if(sample.begin(), sample.end(), [&](int i) {
      return o.plane.head<3>().dot(points[i].cast<double>()) + o.plane[3] < -params.min_height;
    }));
  };

  const Indices unplaned = thinned(removal.remaining, kVotes);
  const double unplaned_weight =
      unplaned.empty() ? 0.0 : static_cast<double>(removal.remaining.size()) / unplaned.size();
  std::vector<Plane> kept;
  std::vector<Outline> supports;
  for (Plane& plane : removal.planes) {
    const Indices votes = thinned(plane.inliers, kVotes);
    auto any_support = [&](auto&& test) { return std::any_of(supports.begin(), supports.end(), test); };
    const bool face = any_support([&](const Outline& s) {
      return 2 * count_over(votes, s, params.min_height, params.max_height) > votes.size();
    });
    if (!face) {
      Outline o = outline_of(plane);
      // Below a support (the floor under the table, holding it up in turn), or
      // something stands on it: any unplaned point on its sensor side, since the
      // inlier band already took the plane's own noise (a knife lying flat counts).
      const bool below = any_support([&](const Outline& s) { return 2 * count_below(votes, s) > votes.size(); });
      if (below || unplaned_weight * count_over(unplaned, o, 0.0, INFINITY) >= params.min_standing) {
        supports.push_back(std::move(o));
        kept.push_back(std::move(plane));
        continue;
      }
    }
    // An object's face, or a plane nothing stands on: its points go back to the objects.
    Indices& remaining = removal.remaining;
    const auto middle = remaining.insert(remaining.end(), plane.inliers.begin(), plane.inliers.end());
    std::inplace_merge(remaining.begin(), middle, remaining.end());  // both ascending
  }
  removal.planes = std::move(kept);
}

}  // namespace affordpcl
