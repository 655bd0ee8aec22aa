// Texlets: small planar surface patches of one object (paper 1, section 3.1).
//
// The paper takes texlets from earlier work without defining them. Ours
// (docs/algorithms.md section 4; the gaps: section 1.2): the object's points are
// bucketed into cubic cells of a fixed physical size whose grid starts at the
// object's own bounding-box corner (so the partition moves with the object);
// each cell with enough points becomes one texlet whose position is the cell's
// centroid, whose normal is the PCA normal turned toward the sensor, whose colour
// is the mean colour, and whose planarity (l1 - l0) / l1 is read from the sorted
// PCA eigenvalues l0 <= l1 <= l2: 1 when the points lie in a plane, however the
// plane cuts the cell, and 0 for a blob. Cells below the planarity threshold
// are not surfaces and are dropped, and so are cells whose points lie along a
// line or a thin sliver (l1 < 0.4 l2), whose normal is poorly determined.
//
// The cell adapts to the cloud's point spacing (docs/algorithms.md, "Texlet
// cell and point spacing"): a cell is a texlet only with min_points points, so
// on a sparse cloud (one already downsampled to 1 cm, say) a 1 cm cell holds too
// few and the object has no texlets. When the occupied cells of the requested
// size hold fewer than min_points / 2 points on average, the cell grows by
// sqrt(min_points / mean) (the count in a cell grows with the surface it cuts,
// so with the square of its edge): the mean cell then holds min_points. Denser
// objects, every simulated frame and view among them, keep cell_size.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "affordpcl/cloud.h"

namespace affordpcl {

struct TexletParams {
  float cell_size = 0.01f;      ///< metres, edge of a texlet cell
  int min_points = 5;           ///< points a cell needs to be a texlet
  float min_planarity = 0.2f;   ///< in [0, 1]
  bool adapt_to_spacing = true; ///< grow the cell on sparse clouds (above); false keeps cell_size
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();  ///< sensor position, same frame
};

struct Texlets {
  std::vector<float> positions;         ///< float[k][3]
  std::vector<float> normals;           ///< float[k][3], unit, toward the viewpoint
  std::vector<float> colors;            ///< float[k][3] mean colour in [0, 255]; empty without colours
  std::vector<float> planarity;         ///< float[k]
  std::vector<int> counts;              ///< points per texlet
  float cell_size = 0;                  ///< metres, the cell edge used
  std::size_t size() const { return planarity.size(); }
};

/// Texlets of the object made of points[indices] (all of points when indices is empty).
Texlets extract_texlets(const PointsView& points, const ColorsView& colors, const Indices& indices,
                        const TexletParams& params);

}  // namespace affordpcl
