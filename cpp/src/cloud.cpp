#include "affordpcl/cloud.h"

#include <cmath>

namespace affordpcl {

pcl::PointCloud<pcl::PointXYZ>::Ptr to_pcl_xyz(const PointsView& points) {
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->resize(points.size);
  for (std::size_t i = 0; i < points.size; ++i) {
    const float* p = points.data + 3 * i;
    (*cloud)[i].getVector3fMap() = Eigen::Vector3f(p[0], p[1], p[2]);
  }
  cloud->width = static_cast<std::uint32_t>(points.organized() ? points.width : points.size);
  cloud->height = static_cast<std::uint32_t>(points.organized() ? points.height : 1);
  cloud->is_dense = false;
  return cloud;
}

pcl::PointCloud<pcl::PointXYZRGBA>::Ptr to_pcl_xyzrgba(const PointsView& points,
                                                      const ColorsView& colors) {
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZRGBA>>();
  cloud->resize(points.size);
  for (std::size_t i = 0; i < points.size; ++i) {
    const float* p = points.data + 3 * i;
    auto& q = (*cloud)[i];
    q.getVector3fMap() = Eigen::Vector3f(p[0], p[1], p[2]);
    if (colors.empty()) {
      q.r = q.g = q.b = 255;
    } else {
      const std::uint8_t* c = colors[i];
      q.r = c[0];
      q.g = c[1];
      q.b = c[2];
    }
    q.a = 255;
  }
  cloud->width = static_cast<std::uint32_t>(points.organized() ? points.width : points.size);
  cloud->height = static_cast<std::uint32_t>(points.organized() ? points.height : 1);
  cloud->is_dense = false;
  return cloud;
}

Indices finite_indices(const PointsView& points) {
  Indices out;
  out.reserve(points.size);
  for (std::size_t i = 0; i < points.size; ++i)
    if (points.finite(i)) out.push_back(static_cast<int>(i));
  return out;
}

Moments moments(const PointsView& points, const Indices& indices) {
  Moments m{Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero()};
  for (int i : indices) m.mean += points[i].cast<double>();
  m.mean /= static_cast<double>(indices.size());
  for (int i : indices) {
    const Eigen::Vector3d d = points[i].cast<double>() - m.mean;
    m.covariance.noalias() += d * d.transpose();
  }
  m.covariance /= static_cast<double>(indices.size());
  return m;
}

}  // namespace affordpcl
