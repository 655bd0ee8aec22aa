// Reading and writing clouds through PCL's PCD and PLY readers and writers.
#pragma once

#include <string>
#include <vector>

#include "affordpcl/cloud.h"

namespace affordpcl {

/// An owning cloud as read from a file: float[size][3] points (NaN kept),
/// uint8[size][3] colours when the file has an rgb/rgba field.
struct LoadedCloud {
  std::vector<float> points;
  std::vector<std::uint8_t> colors;
  std::size_t width = 0;
  std::size_t height = 1;
  std::size_t size() const { return points.size() / 3; }
};

/// Throws std::ios_base::failure (OSError in Python) when the file cannot be
/// opened and InvalidArgument when PCL cannot parse it or it has no x/y/z fields.
LoadedCloud load_pcd(const std::string& path);
LoadedCloud load_ply(const std::string& path);

void save_pcd(const std::string& path, const PointsView& points, const ColorsView& colors,
              bool binary);
void save_ply(const std::string& path, const PointsView& points, const ColorsView& colors,
              bool binary);

}  // namespace affordpcl
