// Kinect-like depth noise in C++: the model of python/affordpcl/sim/noise.py.
//
// The numpy version draws three full-frame Gaussian images per frame (~35 ms
// at 640 x 480); a training view only needs the noise on the few thousand
// pixels around one object. The model is the same, step for step: each pixel
// takes the exact depth of the pixel at a rounded Gaussian offset (lateral
// jitter, clipped to the image), depth outside the working range is dropped,
// axial Gaussian noise with sigma = sigma_base + sigma_quad (z - z_ref)^2 is
// added, and disparity is optionally quantised.
//
// Random numbers are counter-based: the draws of pixel p are a hash of
// (seed, p), not the next numbers of a shared stream. So the noise of a pixel
// does not depend on which other pixels were processed, a region of interest
// gives exactly the pixels a full frame would, and no generator state is shared
// between threads. The numbers differ from numpy's (another generator); the
// distributions are the same, which tests/test_views.py checks.
#pragma once

#include <cstdint>

#include "affordpcl/render.h"

namespace affordpcl {

struct KinectNoiseParams {
  float sigma_base = 0.0012f;    ///< metres
  float sigma_quad = 0.0019f;    ///< metres per square metre
  float z_ref = 0.4f;            ///< metres
  float lateral_px = 0.5f;       ///< pixels; 0 disables the lateral jitter
  float disparity_step = 0.0f;   ///< 1/m; 0 disables quantisation
  float min_depth = 0.5f;        ///< metres
  float max_depth = 4.5f;        ///< metres
};

/// Pixels [u0, u1) x [v0, v1) of an image.
struct PixelBox {
  int u0 = 0, v0 = 0, u1 = 0, v1 = 0;
  bool empty() const { return u1 <= u0 || v1 <= v0; }
};

/// The whole image of `camera`.
PixelBox full_box(const PinholeCamera& camera);

/// Bounding box of the pixels of `image` that see mesh `id` (all ids when id < 0)
/// with a depth, grown by `margin` pixels and clipped to the image; empty if none.
PixelBox covered_box(const PinholeCamera& camera, const DepthImage& image, std::int32_t id,
                     int margin);

/// How far (pixels) the lateral jitter can move a depth sample: beyond this
/// the probability of an offset is below 1e-12.
int lateral_reach(const KinectNoiseParams& params);

/// Writes the noisy depth and the id of each noisy pixel's source into `noisy`
/// for the pixels of `box` (pixels outside it are left as they are). `noisy`
/// must have been made by blank_image for `camera` and must not be `exact`.
void add_kinect_noise(const PinholeCamera& camera, const DepthImage& exact,
                      const KinectNoiseParams& params, std::uint64_t seed, const PixelBox& box,
                      DepthImage& noisy);

}  // namespace affordpcl
