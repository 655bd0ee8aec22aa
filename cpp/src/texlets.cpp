#include "affordpcl/texlets.h"

#include <cmath>

#include <Eigen/Eigenvalues>

#include "affordpcl/voxel_hash.h"

namespace affordpcl {
namespace {

// Per-cell running sums; positions are taken relative to the first point of the
// cell so that the covariance keeps its precision in single-digit millimetres.
struct CellSums {
  Eigen::Vector3d anchor = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  Eigen::Vector3d color = Eigen::Vector3d::Zero();
  int count = 0;
};

// Second over first principal variance below which a cell's points lie along a
// line or a thin sliver (an aspect ratio above ~1.6:1): the normal of such a cell
// is poorly determined, and dropping these cells separates shapes better, while
// a higher threshold leaves too few texlets on planes (docs/decisions.md, "Texlet
// cells whose points lie along a line or a sliver are dropped").
constexpr double kMinSpread = 0.4;

// An object is sparse for its cells when they hold fewer than this fraction of
// min_points on average. Above it most cells still reach min_points and a
// larger cell gains nothing (at 4 points per 1 cm cell, Kinect objects keep
// 80-175 texlets); below it texlets vanish (none at 1.7 points per cell).
constexpr double kSparseFraction = 0.5;

}  // namespace

Texlets extract_texlets(const PointsView& points, const ColorsView& colors, const Indices& indices,
                        const TexletParams& params) {
  require(params.cell_size > 0, "cell_size must be positive");
  require(params.min_points >= 3, "min_points must be >= 3 (a plane needs 3 points)");
  require(params.min_planarity >= 0 && params.min_planarity <= 1,
          "min_planarity must be in [0, 1]");

  const std::size_t n = indices.empty() ? points.size : indices.size();
  auto point_at = [&](std::size_t k) { return indices.empty() ? static_cast<int>(k) : indices[k]; };
  Texlets out;
  if (n == 0) return out;

  Eigen::Vector3f lower = points[point_at(0)];
  for (std::size_t k = 1; k < n; ++k) lower = lower.cwiseMin(points[point_at(k)]);

  auto accumulate = [&](float cell_size) {
    VoxelHash hash(lower, cell_size, n / 8);
    std::vector<CellSums> cells;
    for (std::size_t k = 0; k < n; ++k) {
      const int i = point_at(k);
      const int c = hash.cell_of(points[i]);
      if (static_cast<std::size_t>(c) == cells.size()) {
        cells.emplace_back();
        cells.back().anchor = points[i].cast<double>();
      }
      CellSums& s = cells[c];
      const Eigen::Vector3d d = points[i].cast<double>() - s.anchor;
      s.sum += d;
      s.outer.noalias() += d * d.transpose();
      if (!colors.empty()) {
        const std::uint8_t* rgb = colors[i];
        s.color += Eigen::Vector3d(rgb[0], rgb[1], rgb[2]);
      }
      ++s.count;
    }
    return cells;
  };
  out.cell_size = params.cell_size;
  std::vector<CellSums> cells = accumulate(out.cell_size);
  const double mean_count = static_cast<double>(n) / cells.size();
  if (params.adapt_to_spacing && mean_count < kSparseFraction * params.min_points) {
    out.cell_size = static_cast<float>(params.cell_size * std::sqrt(params.min_points / mean_count));
    cells = accumulate(out.cell_size);
  }

  const Eigen::Vector3d viewpoint = params.viewpoint.cast<double>();
  for (const CellSums& s : cells) {
    if (s.count < params.min_points) continue;
    const Eigen::Vector3d mean = s.sum / s.count;
    const Eigen::Matrix3d covariance = s.outer / s.count - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
    solver.computeDirect(covariance);
    const Eigen::Vector3d l = solver.eigenvalues().cwiseMax(0.0);  // ascending
    // The points must spread in two directions to define a normal.
    if (l[2] <= 0 || l[1] < kMinSpread * l[2]) continue;
    const double planarity = (l[1] - l[0]) / l[1];
    if (planarity < params.min_planarity) continue;

    const Eigen::Vector3d position = s.anchor + mean;
    Eigen::Vector3d normal = solver.eigenvectors().col(0).normalized();
    if (normal.dot(viewpoint - position) < 0) normal = -normal;
    for (int a = 0; a < 3; ++a) {
      out.positions.push_back(static_cast<float>(position[a]));
      out.normals.push_back(static_cast<float>(normal[a]));
      if (!colors.empty()) out.colors.push_back(static_cast<float>(s.color[a] / s.count));
    }
    out.planarity.push_back(static_cast<float>(planarity));
    out.counts.push_back(s.count);
  }
  return out;
}

}  // namespace affordpcl
