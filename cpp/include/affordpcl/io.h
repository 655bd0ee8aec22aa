// Reading and writing clouds through PCL's PCD and PLY readers and writers.
#pragma once

#include <string>
#include <vector>

#include "affordpcl/cloud.h"

namespace affordpcl {

/// An owning cloud as read from a file: float[size][3] points (NaN kept; x, y,
/// z fields of float or double), uint8[size][3] colours when the file has a
/// packed rgb/rgba field (typed F, U or I). Other fields (label, intensity,
/// normals) are skipped.
struct LoadedCloud {
  std::vector<float> points;
  std::vector<std::uint8_t> colors;
  std::size_t width = 0;
  std::size_t height = 1;
  std::size_t size() const { return points.size() / 3; }
};

/// Throws std::ios_base::failure (OSError in Python) when the file cannot be
/// opened and InvalidArgument when it is not a regular file, has no x/y/z
/// fields, or its header disagrees with itself or with the data that follows
/// (checked before PCL parses it or allocates anything).
LoadedCloud load_pcd(const std::string& path);
LoadedCloud load_ply(const std::string& path);

void save_pcd(const std::string& path, const PointsView& points, const ColorsView& colors,
              bool binary);
void save_ply(const std::string& path, const PointsView& points, const ColorsView& colors,
              bool binary);

}  // namespace affordpcl
