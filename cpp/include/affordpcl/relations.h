// The relation histogram: paper 1's 144-D global shape descriptor.
//
// For every unordered pair of texlets (i, j) two relations are measured: the
// angle between their normals, in [0, pi], and the distance between their
// centres divided by the largest such distance of the object, in [0, 1] (scale
// invariance). The pairs are binned into an angle_bins x distance_bins histogram
// (row = angle bin) that is normalised to sum to 1.
//
// Angles and distances are the same for a sphere seen from outside and a bowl
// seen from inside. The optional convexity split tells them apart: with normals
// facing the sensor, (n_i - n_j) . (p_i - p_j) > 0 when the surface between the
// texlets bulges towards the sensor (convex), and <= 0 when it is concave or
// flat. Each sign gets its own angle x distance block, concave/flat first; the
// two blocks add up to the plain histogram.
#pragma once

#include <vector>

#include "affordpcl/texlets.h"

namespace affordpcl {

/// positions and normals are float[k][3]; needs k >= 2 and bins >= 1.
/// Returns angle_bins * distance_bins values, row-major; twice as many (the
/// concave/flat block, then the convex one) with `convexity`.
std::vector<float> relation_histogram(const float* positions, const float* normals, std::size_t k,
                                      int angle_bins = 12, int distance_bins = 12,
                                      bool convexity = false);

}  // namespace affordpcl
