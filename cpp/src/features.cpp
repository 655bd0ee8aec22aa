#include "affordpcl/features.h"

// PCL's ESFEstimation::computeESF calls srand(time(NULL)) and then rand():
// the descriptor changes from one second to the next, cannot be cached or
// tested, and rand()'s hidden global state is shared by every thread (the
// binding releases the GIL). PCL offers no way to pass a generator, so its
// template implementation is compiled into this file with srand and rand
// redirected, by macro, to a generator owned by the calling thread and seeded
// by the caller. All headers that the implementation includes are included
// first, so the macros reach only esf.hpp's own code.
//
// The instantiation uses our own output type, not pcl::ESFSignature640:
// libpcl_features exports ESFEstimation<PointXYZ, ESFSignature640> with the
// time-seeded rand(), and two different definitions of one symbol would be
// an ODR violation whose winner depends on the dynamic linker.
#include <cstdlib>
#include <ctime>
#include <random>
#include <vector>

#include <Eigen/Eigenvalues>
#include <pcl/common/centroid.h>
#include <pcl/common/distances.h>
#include <pcl/common/transforms.h>
#include <pcl/features/esf.h>
#include <pcl/features/feature.h>
#include <pcl/features/impl/feature.hpp>

namespace affordpcl::esf_random {

// One generator per thread: concurrent calls neither race nor disturb each other.
thread_local std::mt19937 generator;

// PCL's srand(time(NULL)) is ignored: esf_descriptor seeds the generator.
inline void ignore_seed(unsigned int) {}

// Same range as glibc's rand(): [0, RAND_MAX] with RAND_MAX = 2^31 - 1.
inline int next() { return static_cast<int>(generator() >> 1); }

}  // namespace affordpcl::esf_random

#define srand(seed) ::affordpcl::esf_random::ignore_seed(seed)
#define rand() ::affordpcl::esf_random::next()
#include <pcl/features/impl/esf.hpp>
#undef rand
#undef srand

namespace affordpcl {

namespace {

struct EsfHistogram {
  float histogram[kEsfSize];
};

// PCA of the points: the triplet sampler loops forever on a cloud whose
// triangles all have (nearly) zero area, so collinear clouds are refused.
void require_not_collinear(const pcl::PointCloud<pcl::PointXYZ>& cloud) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : cloud) mean += p.getVector3fMap().cast<double>();
  mean /= static_cast<double>(cloud.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const auto& p : cloud) {
    const Eigen::Vector3d d = p.getVector3fMap().cast<double>() - mean;
    covariance += d * d.transpose();
  }
  const Eigen::Vector3d eigenvalues =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(covariance, Eigen::EigenvaluesOnly).eigenvalues();
  require(eigenvalues(2) > 0 && eigenvalues(1) > 1e-6 * eigenvalues(2),
          "ESF needs points that span a surface, not a line or a single point");
}

}  // namespace

std::array<float, kEsfSize> esf_descriptor(const PointsView& points, const Indices& indices,
                                           std::uint64_t seed) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  const auto add = [&](std::size_t i) {
    if (points.finite(i)) cloud->push_back(pcl::PointXYZ(points[i].x(), points[i].y(), points[i].z()));
  };
  if (indices.empty()) {
    for (std::size_t i = 0; i < points.size; ++i) add(i);
  } else {
    for (const int i : indices) add(static_cast<std::size_t>(i));
  }
  require(cloud->size() >= 16, "ESF needs at least 16 finite points, got " +
                                   std::to_string(cloud->size()));
  require_not_collinear(*cloud);

  std::seed_seq sequence{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)};
  esf_random::generator.seed(sequence);
  pcl::ESFEstimation<pcl::PointXYZ, EsfHistogram> estimation;
  estimation.setInputCloud(cloud);
  pcl::PointCloud<EsfHistogram> output;
  estimation.compute(output);
  require(output.size() == 1, "ESF estimation failed");
  std::array<float, kEsfSize> out;
  std::copy(output[0].histogram, output[0].histogram + kEsfSize, out.begin());
  return out;
}

}  // namespace affordpcl
