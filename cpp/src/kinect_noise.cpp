#include "affordpcl/kinect_noise.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace affordpcl {

namespace {

constexpr std::uint64_t kGolden = 0x9e3779b97f4a7c15ULL;

// SplitMix64's output function: a bijective mix of a 64-bit counter.
std::uint64_t finalize(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Element `counter` of the SplitMix64 stream started at `key`: random access,
// so every pixel owns draws 4p .. 4p + 3 of the stream.
std::uint64_t draw(std::uint64_t key, std::uint64_t counter) {
  return finalize(key + (counter + 1) * kGolden);
}

// Uniform in (0, 1) from 32 random bits.
double unit32(std::uint32_t bits) { return (bits + 0.5) * (1.0 / 4294967296.0); }

// Uniform in (0, 1] from the top 53 bits.
double unit53(std::uint64_t bits) { return ((bits >> 11) + 1) * (1.0 / 9007199254740992.0); }

// Standard normal cumulative distribution function.
double phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// rint(N(0, sigma^2)) sampled exactly by inverting its discrete distribution:
// P(k) = Phi((k + 1/2) / sigma) - Phi((k - 1/2) / sigma) (numpy's rint rounds
// halves to even, a set of probability zero).
class RoundedGaussian {
 public:
  RoundedGaussian(double sigma, int reach) : reach_(reach) {
    for (int k = -reach; k < reach; ++k) upper_.push_back(sigma > 0 ? phi((k + 0.5) / sigma) : k < 0 ? 0.0 : 1.0);
    upper_.push_back(1.0);
  }
  int operator()(double uniform) const {
    const auto it = std::upper_bound(upper_.begin(), upper_.end(), uniform);
    return static_cast<int>(std::min<std::ptrdiff_t>(it - upper_.begin(), 2 * reach_)) - reach_;
  }

 private:
  int reach_;
  std::vector<double> upper_;  ///< P(offset <= k) for k = -reach .. reach
};

}  // namespace

PixelBox full_box(const PinholeCamera& camera) { return {0, 0, camera.width, camera.height}; }

PixelBox covered_box(const PinholeCamera& camera, const DepthImage& image, std::int32_t id,
                     int margin) {
  PixelBox box{camera.width, camera.height, 0, 0};
  for (int v = 0; v < camera.height; ++v) {
    const std::size_t row = static_cast<std::size_t>(v) * camera.width;
    for (int u = 0; u < camera.width; ++u) {
      const std::int32_t seen = image.ids[row + u];
      if (seen < 0 || (id >= 0 && seen != id) || std::isnan(image.depth[row + u])) continue;
      box.u0 = std::min(box.u0, u);
      box.u1 = std::max(box.u1, u + 1);
      box.v0 = std::min(box.v0, v);
      box.v1 = std::max(box.v1, v + 1);
    }
  }
  if (box.empty()) return {};
  return {std::max(0, box.u0 - margin), std::max(0, box.v0 - margin),
          std::min(camera.width, box.u1 + margin), std::min(camera.height, box.v1 + margin)};
}

int lateral_reach(const KinectNoiseParams& params) {
  // 7.1 standard deviations hold all but 1e-12 of a Gaussian's mass.
  return static_cast<int>(std::ceil(7.1 * params.lateral_px + 0.5));
}

void add_kinect_noise(const PinholeCamera& camera, const DepthImage& exact,
                      const KinectNoiseParams& params, std::uint64_t seed, const PixelBox& box,
                      DepthImage& noisy) {
  const std::size_t pixels = static_cast<std::size_t>(camera.width) * camera.height;
  require(exact.depth.size() == pixels && noisy.depth.size() == pixels &&
              exact.ids.size() == pixels && noisy.ids.size() == pixels,
          "the images do not match the camera");
  require(&exact != &noisy, "noise needs separate input and output images");
  require(params.sigma_base >= 0 && params.sigma_quad >= 0 && params.lateral_px >= 0 &&
              params.min_depth >= 0 && params.disparity_step >= 0,
          "noise parameters must be >= 0");
  require(params.max_depth > params.min_depth, "max_depth must exceed min_depth");
  require(params.lateral_px <= 100, "lateral_px must be at most 100 pixels");
  require(box.u0 >= 0 && box.v0 >= 0 && box.u1 <= camera.width && box.v1 <= camera.height,
          "the pixel box must lie inside the image");

  const RoundedGaussian lateral(params.lateral_px, lateral_reach(params));
  const std::uint64_t key = finalize(seed + kGolden);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = box.v0; v < box.v1; ++v) {
    for (int u = box.u0; u < box.u1; ++u) {
      const std::uint64_t pixel = static_cast<std::uint64_t>(v) * camera.width + u;
      const std::uint64_t offsets = draw(key, 4 * pixel);
      const int row = std::clamp(v + lateral(unit32(static_cast<std::uint32_t>(offsets))), 0,
                                 camera.height - 1);
      const int col = std::clamp(u + lateral(unit32(static_cast<std::uint32_t>(offsets >> 32))), 0,
                                 camera.width - 1);
      const std::size_t source = static_cast<std::size_t>(row) * camera.width + col;
      noisy.ids[pixel] = exact.ids[source];
      const float ideal = exact.depth[source];
      if (!(ideal >= params.min_depth && ideal <= params.max_depth)) {  // NaN fails too
        noisy.depth[pixel] = nan;
        continue;
      }
      // Box-Muller: one standard normal from two uniforms.
      const double radius = std::sqrt(-2.0 * std::log(unit53(draw(key, 4 * pixel + 1))));
      const double normal = radius * std::cos(2.0 * M_PI * unit53(draw(key, 4 * pixel + 2)));
      const double offset = ideal - params.z_ref;
      double depth = ideal + (params.sigma_base + params.sigma_quad * offset * offset) * normal;
      if (params.disparity_step > 0)
        depth = 1.0 / (std::nearbyint(1.0 / (depth * params.disparity_step)) * params.disparity_step);
      noisy.depth[pixel] = static_cast<float>(depth);
    }
  }
}

}  // namespace affordpcl
