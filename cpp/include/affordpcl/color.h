// Colour-space conversions used by object properties (HSV) and by merging
// supervoxel segments (CIELAB, where Euclidean distance tracks perceived difference).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

namespace affordpcl {

struct Hsv {
  float h;  ///< degrees in [0, 360)
  float s;  ///< [0, 1]
  float v;  ///< [0, 1]
};

inline Hsv to_hsv(const std::uint8_t* rgb) {
  const float r = rgb[0] / 255.0f, g = rgb[1] / 255.0f, b = rgb[2] / 255.0f;
  const float mx = std::max({r, g, b}), mn = std::min({r, g, b});
  const float delta = mx - mn;
  float h = 0.0f;
  if (delta > 0) {
    if (mx == r)
      h = 60.0f * std::fmod((g - b) / delta + 6.0f, 6.0f);
    else if (mx == g)
      h = 60.0f * ((b - r) / delta + 2.0f);
    else
      h = 60.0f * ((r - g) / delta + 4.0f);
  }
  return {h, mx > 0 ? delta / mx : 0.0f, mx};
}

/// sRGB in [0, 255] to CIELAB (D65 white).
inline Eigen::Vector3f to_lab(const Eigen::Vector3f& rgb) {
  auto linear = [](float c) {
    c /= 255.0f;
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
  };
  const Eigen::Vector3f l(linear(rgb[0]), linear(rgb[1]), linear(rgb[2]));
  Eigen::Matrix3f to_xyz;
  to_xyz << 0.4124f, 0.3576f, 0.1805f, 0.2126f, 0.7152f, 0.0722f, 0.0193f, 0.1192f, 0.9505f;
  const Eigen::Vector3f xyz = (to_xyz * l).cwiseQuotient(Eigen::Vector3f(0.9505f, 1.0f, 1.089f));
  auto f = [](float t) { return t > 0.008856f ? std::cbrt(t) : 7.787f * t + 16.0f / 116.0f; };
  const float fx = f(xyz[0]), fy = f(xyz[1]), fz = f(xyz[2]);
  return {116.0f * fy - 16.0f, 500.0f * (fx - fy), 200.0f * (fy - fz)};
}

}  // namespace affordpcl
