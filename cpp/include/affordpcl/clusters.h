// Grouping the points left after plane removal into object hypotheses.
//
// * euclidean_clusters: kd-tree Euclidean cluster extraction (PCL), any cloud.
// * organized_clusters: connected components over the pixel grid with a
//   Euclidean distance comparator (PCL), organized clouds only; much faster.
// * supervoxel_clusters: VCCS supervoxels merged by local convexity (LCCP), as in
//   paper 2 section 3.1. Unlike distance alone it separates objects that touch.
//
// Every function returns clusters as ascending indices into the input cloud,
// largest cluster first.
#pragma once

#include <vector>

#include "affordpcl/cloud.h"

namespace affordpcl {

struct EuclideanClusterParams {
  float tolerance = 0.02f;   ///< metres between neighbouring points of one cluster
  int min_size = 100;        ///< points; smaller clusters are dropped
  int max_size = 10000000;   ///< points; larger clusters are dropped
};

std::vector<Indices> euclidean_clusters(const PointsView& points, const Indices& indices,
                                        const EuclideanClusterParams& params);

/// indices are the points that may belong to clusters (e.g. those left after
/// plane removal); the others only separate.
std::vector<Indices> organized_clusters(const PointsView& points, const Indices& indices,
                                        const EuclideanClusterParams& params);

struct SupervoxelParams {
  float voxel_resolution = 0.008f;   ///< metres, VCCS voxel size
  float seed_resolution = 0.03f;     ///< metres, distance between supervoxel seeds
  float color_importance = 1.0f;   ///< high: supervoxels do not cross colour edges
  float spatial_importance = 0.4f;
  float normal_importance = 1.0f;
  // LCCP merging:
  float concavity_tolerance = 0.35f;  ///< radians; flatter concave joints still merge
  float smoothness_threshold = 0.1f;
  bool sanity_check = true;
  bool extended_convexity = false;    ///< LCCP's k factor 1 instead of 0
  int min_segment_size = 3;           ///< supervoxels; smaller segments merge into a neighbour
  // LCCP also cuts single objects at concave joints (a duck's neck, a mug's
  // handle). Adjacent segments whose mean colours differ by less than this
  // CIELAB distance are joined again; touching objects of different colour stay
  // apart. 0 disables the merge (LCCP alone); ignored without colours.
  float color_merge_distance = 20.0f;
  int min_size = 100;                 ///< points per output cluster
  int max_size = 10000000;
};

std::vector<Indices> supervoxel_clusters(const PointsView& points, const ColorsView& colors,
                                         const Indices& indices, const SupervoxelParams& params);

}  // namespace affordpcl
