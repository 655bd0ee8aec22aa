#include "affordpcl/relations.h"

#include <algorithm>
#include <cmath>

namespace affordpcl {

// Both relations are binned without acos or sqrt: an angle bin is the number of
// bin edges cos(e) the cosine falls below, a distance bin the number of squared
// edges the squared distance reaches. The inner loops are then comparisons only,
// which the compiler vectorises with plain SSE2.
std::vector<float> relation_histogram(const float* positions, const float* normals, std::size_t k,
                                      int angle_bins, int distance_bins) {
  require(k >= 2, "a relation histogram needs at least 2 texlets");
  require(angle_bins >= 1 && distance_bins >= 1, "bin counts must be >= 1");
  require(angle_bins <= 1024 && distance_bins <= 1024, "bin counts must be <= 1024");

  float max_squared = 0.0f;
  for (std::size_t i = 0; i < k; ++i) {
    const float* p = positions + 3 * i;
    for (std::size_t j = i + 1; j < k; ++j) {
      const float* q = positions + 3 * j;
      const float dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
      max_squared = std::max(max_squared, dx * dx + dy * dy + dz * dz);
    }
  }

  // Interior edges only: values below the first edge land in bin 0, values at or
  // beyond the last edge in the last bin.
  std::vector<float> cos_edges(angle_bins - 1), squared_edges(distance_bins - 1);
  for (int e = 1; e < angle_bins; ++e)
    cos_edges[e - 1] = static_cast<float>(std::cos(M_PI * e / angle_bins));
  for (int e = 1; e < distance_bins; ++e) {
    const double edge = static_cast<double>(e) / distance_bins;
    squared_edges[e - 1] = static_cast<float>(edge * edge * max_squared);
  }

  std::vector<double> counts(static_cast<std::size_t>(angle_bins) * distance_bins, 0.0);
  std::vector<int> angle_bin(k), distance_bin(k);
  for (std::size_t i = 0; i + 1 < k; ++i) {
    const float* p = positions + 3 * i;
    const float* n = normals + 3 * i;
    const std::size_t m = k - i - 1;
    for (std::size_t t = 0; t < m; ++t) {
      const std::size_t j = i + 1 + t;
      const float* q = positions + 3 * j;
      const float* o = normals + 3 * j;
      const float c = n[0] * o[0] + n[1] * o[1] + n[2] * o[2];
      const float dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
      const float d2 = dx * dx + dy * dy + dz * dz;
      int a = 0, d = 0;
      for (float edge : cos_edges) a += (c < edge);
      for (float edge : squared_edges) d += (d2 >= edge);
      angle_bin[t] = a;
      distance_bin[t] = d;
    }
    for (std::size_t t = 0; t < m; ++t) counts[angle_bin[t] * distance_bins + distance_bin[t]] += 1.0;
  }

  const double pairs = 0.5 * static_cast<double>(k) * static_cast<double>(k - 1);
  std::vector<float> histogram(counts.size());
  for (std::size_t b = 0; b < counts.size(); ++b)
    histogram[b] = static_cast<float>(counts[b] / pairs);
  return histogram;
}

}  // namespace affordpcl
