// Global shape descriptors from PCL, for comparison with the relation histogram.
//
// ESF (Wohlkinger and Vincze, "Ensemble of Shape Functions for 3D Object
// Classification", ROBIO 2011; pcl::ESFEstimation): 640 values, ten 64-bin
// histograms of distances, angles, areas and the in/out/mixed ratio of point
// pairs and triplets sampled from the cloud, voxelised into a 64^3 grid.
#pragma once

#include <array>
#include <cstdint>

#include "affordpcl/cloud.h"

namespace affordpcl {

constexpr std::size_t kEsfSize = 640;

/// ESF of the finite points of `points` (`indices` selects a subset; empty:
/// all). PCL samples its 20,000 triplets with rand(); here rand() draws from a
/// generator seeded with `seed`, so the same seed gives the same 640 values.
/// Needs at least 16 finite points that do not all lie on one line.
std::array<float, kEsfSize> esf_descriptor(const PointsView& points, const Indices& indices,
                                           std::uint64_t seed);

}  // namespace affordpcl
