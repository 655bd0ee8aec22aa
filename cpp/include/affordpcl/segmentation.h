// The whole scene pipeline of paper 1 section 4.6 / paper 2 section 3.1:
// finite points -> optional voxel grid -> support planes removed -> object clusters
// -> per object: properties, texlets and the relation-histogram descriptor.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "affordpcl/clusters.h"
#include "affordpcl/planes.h"
#include "affordpcl/properties.h"
#include "affordpcl/texlets.h"

namespace affordpcl {

enum class PlaneMethod { None, Ransac, Organized };
enum class ClusterMethod { Euclidean, Organized, Supervoxel };

struct SceneParams {
  // Voxel edge in metres; 0 keeps full resolution. With a voxel grid, planes and
  // clusters are found on voxel centroids and mapped back to the input points.
  float voxel_size = 0.0f;
  PlaneMethod plane_method = PlaneMethod::Ransac;
  RansacPlaneParams ransac;
  OrganizedPlaneParams organized;
  // Of the planes found, remove only those that hold the scene up; a plane that
  // is an object's face goes back to the objects (planes.h, keep_support_planes).
  // false removes every plane found, as PCL's classic tabletop pipeline does.
  bool supports_only = true;
  SupportParams support;
  ClusterMethod cluster_method = ClusterMethod::Supervoxel;
  EuclideanClusterParams euclidean;
  SupervoxelParams supervoxel;
  // Plane inliers above a plane and under an object's footprint (cells of this
  // size, metres) are the object's bottom and go back to it; 0 disables.
  float bottom_cell_size = 0.005f;
  bool describe = true;  ///< compute texlets and the relation histogram per object
  TexletParams texlets;
  int angle_bins = 12;
  int distance_bins = 12;
  bool convexity = false;  ///< split the histogram by pair convexity (relations.h)
  PropertyParams properties;
};

struct SceneObject {
  Indices indices;                 ///< into the input cloud, ascending
  ObjectProperties properties;
  std::vector<float> descriptor;   ///< (2 with convexity) * angle_bins * distance_bins; NaN when < 2 texlets
  std::size_t n_texlets = 0;
  float texlet_cell_size = 0;      ///< metres, the cell the texlets used (texlets.h)
};

struct SceneSegmentation {
  std::vector<Plane> planes;
  std::vector<SceneObject> objects;  ///< largest first
  std::vector<std::pair<std::string, double>> timings_ms;  ///< per stage, in pipeline order
};

SceneSegmentation segment_objects(const PointsView& points, const ColorsView& colors,
                                  const SceneParams& params);

}  // namespace affordpcl
