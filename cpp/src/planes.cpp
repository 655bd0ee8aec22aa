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

}  // namespace affordpcl
