// Non-owning views of point and colour buffers, and their conversion to PCL clouds.
//
// Python hands us numpy buffers laid out as float[n][3] (an (N,3) cloud or an
// (H,W,3) organized one) and uint8[n][3] colours. Our own kernels read these
// buffers in place; PCL algorithms need pcl::PointCloud, which is built once per
// call by the to_pcl_* functions.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace affordpcl {

using Indices = pcl::Indices;

/// Points as a row-major float[size][3] buffer. height > 1 means organized
/// (size == width * height, NaN marks missing depth).
struct PointsView {
  const float* data = nullptr;
  std::size_t size = 0;
  std::size_t width = 0;
  std::size_t height = 1;

  bool organized() const { return height > 1; }
  Eigen::Map<const Eigen::Vector3f> operator[](std::size_t i) const {
    return Eigen::Map<const Eigen::Vector3f>(data + 3 * i);
  }
  bool finite(std::size_t i) const {
    const float* p = data + 3 * i;
    return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
  }
};

/// Colours as a row-major uint8[size][3] buffer; data == nullptr means "no colours".
struct ColorsView {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;

  bool empty() const { return data == nullptr; }
  const std::uint8_t* operator[](std::size_t i) const { return data + 3 * i; }
};

/// Invalid user input detected inside the core. Bound to Python's ValueError.
class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Throws InvalidArgument(message) unless condition holds.
inline void require(bool condition, const std::string& message) {
  if (!condition) throw InvalidArgument(message);
}

/// The points as a pcl::PointXYZ cloud, keeping the organized layout.
pcl::PointCloud<pcl::PointXYZ>::Ptr to_pcl_xyz(const PointsView& points);

/// The points with their colours (white when there are none), keeping the layout.
pcl::PointCloud<pcl::PointXYZRGBA>::Ptr to_pcl_xyzrgba(const PointsView& points,
                                                      const ColorsView& colors);

/// Indices of the points whose three coordinates are finite.
Indices finite_indices(const PointsView& points);

/// Mean and population covariance of points[indices] (non-empty), in double
/// precision (two passes: single precision loses millimetres at metres range).
struct Moments {
  Eigen::Vector3d mean;
  Eigen::Matrix3d covariance;
};
Moments moments(const PointsView& points, const Indices& indices);

}  // namespace affordpcl
