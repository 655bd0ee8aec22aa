#include "affordpcl/properties.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Eigenvalues>

#include "affordpcl/color.h"
#include "affordpcl/voxel_hash.h"

namespace affordpcl {
namespace {

constexpr int kHueBins = 36;
constexpr float kMinChroma = 0.2f;  // saturation and value needed to carry a hue

void dominant_colour(const ColorsView& colors, const Indices& members, ObjectProperties& out) {
  std::array<int, kHueBins> votes{};
  std::vector<Hsv> hsv(members.size());
  for (std::size_t k = 0; k < members.size(); ++k) {
    hsv[k] = to_hsv(colors[members[k]]);
    if (hsv[k].s >= kMinChroma && hsv[k].v >= kMinChroma)
      ++votes[std::min(kHueBins - 1, static_cast<int>(hsv[k].h / (360.0f / kHueBins)))];
  }
  const int best = static_cast<int>(std::max_element(votes.begin(), votes.end()) - votes.begin());
  out.achromatic = votes[best] == 0;

  Eigen::Vector3d rgb = Eigen::Vector3d::Zero();
  double sin_sum = 0, cos_sum = 0, s_sum = 0, v_sum = 0;
  int count = 0;
  for (std::size_t k = 0; k < members.size(); ++k) {
    const Hsv& c = hsv[k];
    const bool in_bin = c.s >= kMinChroma && c.v >= kMinChroma &&
                        std::min(kHueBins - 1, static_cast<int>(c.h / (360.0f / kHueBins))) == best;
    if (!out.achromatic && !in_bin) continue;
    const std::uint8_t* p = colors[members[k]];
    rgb += Eigen::Vector3d(p[0], p[1], p[2]);
    sin_sum += std::sin(c.h * M_PI / 180.0);
    cos_sum += std::cos(c.h * M_PI / 180.0);
    s_sum += c.s;
    v_sum += c.v;
    ++count;
  }
  out.dominant_rgb = (rgb / count).cast<float>();
  out.saturation = static_cast<float>(s_sum / count);
  out.value = static_cast<float>(v_sum / count);
  if (out.achromatic) {
    out.hue = std::numeric_limits<float>::quiet_NaN();
  } else {
    // Circular mean, so that a red object straddling 0/360 degrees stays red.
    const double h = std::atan2(sin_sum, cos_sum) * 180.0 / M_PI;
    out.hue = static_cast<float>(h < 0 ? h + 360.0 : h);
  }
}

float visible_area(const PointsView& points, const Indices& members, float cell_size) {
  struct Sums {
    Eigen::Vector3d anchor, sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
    int count = 0;
  };
  VoxelHash hash(points[members.front()], cell_size, members.size() / 16);
  std::vector<Sums> cells;
  for (int i : members) {
    const int c = hash.cell_of(points[i]);
    if (static_cast<std::size_t>(c) == cells.size()) {
      cells.emplace_back();
      cells.back().anchor = points[i].cast<double>();
    }
    const Eigen::Vector3d d = points[i].cast<double>() - cells[c].anchor;
    cells[c].sum += d;
    cells[c].outer.noalias() += d * d.transpose();
    ++cells[c].count;
  }
  double area = 0.0;
  for (const Sums& s : cells) {
    if (s.count < 3) continue;  // too few points to span an area
    const Eigen::Vector3d mean = s.sum / s.count;
    // Unbiased covariance of the cell's points; its two in-surface variances
    // give the area of the piece of surface they sample.
    const Eigen::Matrix3d covariance = (s.outer - s.count * mean * mean.transpose()) / (s.count - 1);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
    solver.computeDirect(covariance);
    const Eigen::Vector3d l = solver.eigenvalues().cwiseMax(0.0);
    area += 12.0 * std::sqrt(l[1] * l[2]);
  }
  return static_cast<float>(area);
}

}  // namespace

ObjectProperties object_properties(const PointsView& points, const ColorsView& colors,
                                   const Indices& indices, const PropertyParams& params) {
  require(params.area_cell_size > 0, "area_cell_size must be positive");
  Indices all;
  if (indices.empty()) {
    all.resize(points.size);
    for (std::size_t i = 0; i < points.size; ++i) all[i] = static_cast<int>(i);
  }
  const Indices& members = indices.empty() ? all : indices;
  require(members.size() >= 3, "object properties need at least 3 points");

  ObjectProperties out;
  out.n_points = members.size();
  const Moments m = moments(points, members);
  const Eigen::Vector3d& mean = m.mean;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(m.covariance);
  // Eigen sorts ascending; we report the major axis first.
  Eigen::Matrix3d axes = solver.eigenvectors().rowwise().reverse();
  const Eigen::Vector3d variances = solver.eigenvalues().reverse().cwiseMax(0.0);

  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector3d hi = -lo;
  for (int i : members) {
    const Eigen::Vector3d q = axes.transpose() * (points[i].cast<double>() - mean);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  out.centroid = mean.cast<float>();
  out.axes = axes.cast<float>();
  out.extent = (hi - lo).cast<float>();
  out.eccentricity =
      variances[0] > 0 ? static_cast<float>(std::sqrt(std::max(0.0, 1.0 - variances[1] / variances[0])))
                       : 0.0f;
  out.area = visible_area(points, members, params.area_cell_size);
  if (!colors.empty()) {
    dominant_colour(colors, members, out);
  } else {
    out.hue = std::numeric_limits<float>::quiet_NaN();
  }
  return out;
}

}  // namespace affordpcl
