// Removal of the big planes of a scene (table, wall, floor), and the choice of
// those that hold the scene up (keep_support_planes).
//
// Two paths: iterative RANSAC on any cloud, and PCL's organized multi-plane
// segmentation for organized (H x W) clouds. Both return planes whose normal
// faces the sensor at the origin (d > 0 in n.p + d = 0).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "affordpcl/cloud.h"

namespace affordpcl {

struct Plane {
  Eigen::Vector4f coefficients;  ///< (a, b, c, d), unit normal, n.p + d = 0, d >= 0
  Indices inliers;               ///< indices into the input cloud
};

struct PlaneRemovalResult {
  std::vector<Plane> planes;  ///< largest first
  Indices remaining;          ///< finite points in no plane, ascending
};

struct RansacPlaneParams {
  int max_planes = 2;                ///< stop after this many planes
  float distance_threshold = 0.006f;  ///< metres from the plane to count as inlier
  // Depth noise of structured-light sensors grows with the square of the range,
  // so beyond threshold_range metres from the sensor the inlier threshold grows
  // as distance_threshold * (range / threshold_range)^2. 0 keeps it constant.
  float threshold_range = 1.0f;
  int min_inliers = 5000;            ///< a smaller plane is not "big": stop there
  int max_iterations = 200;          ///< RANSAC hypotheses per plane
  // Hypotheses are scored on a random subset of this many points; the final
  // inliers are then selected over all points and the plane refitted to them.
  // A plane holding a few percent of the cloud is still hit with certainty.
  int sample_size = 4000;
  unsigned seed = 0;
};

/// Iterative RANSAC over points[candidates] (all finite when candidates is empty).
PlaneRemovalResult remove_planes_ransac(const PointsView& points, const Indices& candidates,
                                        const RansacPlaneParams& params);

/// PCL's organized multi-plane segmentation proposes planar regions; regions
/// that agree are merged into one plane, refitted, and its inliers selected by
/// distance as on the RANSAC path.
struct OrganizedPlaneParams {
  int max_planes = 2;
  float distance_threshold = 0.006f;  ///< metres (PCL's setDistanceThreshold and inlier selection)
  float threshold_range = 1.0f;       ///< as RansacPlaneParams::threshold_range
  float angular_threshold = 0.0524f;  ///< radians between normals of a region (3 degrees)
  int min_inliers = 5000;
  float max_curvature = 0.01f;  ///< points with higher surface curvature start no plane
  // Integral-image normal estimation:
  float max_depth_change_factor = 0.02f;
  // Pixels; at 10 the normals of a wall 1.5 m away under Kinect noise scatter
  // beyond the angular threshold and the wall is not found.
  float normal_smoothing_size = 20.0f;
};

/// PCL's OrganizedMultiPlaneSegmentation with integral-image normals. Requires
/// an organized cloud (height > 1).
PlaneRemovalResult remove_planes_organized(const PointsView& points,
                                           const OrganizedPlaneParams& params);

/// Which planes hold the scene up (docs/algorithms.md, "Support planes").
///
/// A point lies over a plane when it is more than min_height above it on the
/// sensor's side and at least `margin` inside the convex outline of the plane's
/// inliers projected onto it. Planes are taken largest first:
///  * a plane most of whose inliers lie over a support already accepted, at most
///    max_height above it, is an object's face: a box top, a box front facing
///    the sensor, a plane cut through several objects;
///  * any other plane is a support when most of its inliers lie below a support
///    (more than min_height: the floor under the table), or when at least
///    min_standing of the points in no plane lie over it at any height (the
///    objects on a table, a knife lying flat, objects in front of a wall). The face of an object alone (PCL's
///    milk_color.pcd) has nothing over it: the rest of the object lies behind it.
/// A wall rises beyond the table's far edge (outside its outline), and a table
/// stands higher over a floor than an object is tall: neither is a face.
struct SupportParams {
  float min_height = 0.02f;  ///< metres above a plane; lower is the plane's own band
  float max_height = 0.6f;   ///< metres; the tallest object (plausibility.py's max_size)
  float margin = 0.03f;      ///< metres inside a plane's outline
  int min_standing = 100;    ///< points over a support (a cluster's default minimum)
};

/// Drops every plane of `removal` that is not a support, moving its inliers
/// back into removal.remaining (kept ascending).
void keep_support_planes(const PointsView& points, PlaneRemovalResult& removal,
                         const SupportParams& params);

/// Least-squares plane through points[indices], oriented toward the origin.
Eigen::Vector4f fit_plane(const PointsView& points, const Indices& indices);

}  // namespace affordpcl
