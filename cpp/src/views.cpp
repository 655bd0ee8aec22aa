#include "affordpcl/views.h"

#include <cmath>
#include <limits>

namespace affordpcl {

namespace {

DepthImage exact_image(const PinholeCamera& camera, const std::vector<MeshRef>& meshes) {
  DepthImage image = blank_image(camera);
  for (const MeshRef& mesh : meshes) {
    require(mesh.id >= 0, "mesh ids must be >= 0 (-1 marks background)");
    rasterize(camera, mesh.vertices, mesh.n_vertices, mesh.faces, mesh.n_faces, mesh.id, image);
  }
  return image;
}

// Noise over `box` only: the rest of the returned image stays empty.
DepthImage noisy_image(const PinholeCamera& camera, const DepthImage& exact,
                       const KinectNoiseParams& noise, std::uint64_t seed, const PixelBox& box) {
  DepthImage noisy = blank_image(camera);
  add_kinect_noise(camera, exact, noise, seed, box, noisy);
  return noisy;
}

}  // namespace

DepthImage render_sensor_image(const PinholeCamera& camera, const std::vector<MeshRef>& meshes,
                               const KinectNoiseParams* noise, std::uint64_t seed) {
  DepthImage exact = exact_image(camera, meshes);
  if (noise == nullptr) return exact;
  // Pixels farther than the jitter's reach from every surface stay empty.
  const PixelBox box = covered_box(camera, exact, -1, lateral_reach(*noise));
  return noisy_image(camera, exact, *noise, seed, box);
}

ObjectView render_object_view(const PinholeCamera& camera, const std::vector<MeshRef>& meshes,
                              std::int32_t object_id, const KinectNoiseParams* noise,
                              std::uint64_t seed) {
  require(object_id >= 0, "object_id must be >= 0");
  const DepthImage exact = exact_image(camera, meshes);
  const int margin = noise == nullptr ? 0 : lateral_reach(*noise);
  const PixelBox box = covered_box(camera, exact, object_id, margin);
  ObjectView view;
  if (box.empty()) return view;
  const DepthImage noisy =
      noise == nullptr ? DepthImage{} : noisy_image(camera, exact, *noise, seed, box);
  const DepthImage& image = noise == nullptr ? exact : noisy;
  const float inverse_fx = 1.0f / camera.fx, inverse_fy = 1.0f / camera.fy;
  for (int v = box.v0; v < box.v1; ++v) {
    for (int u = box.u0; u < box.u1; ++u) {
      const std::size_t pixel = static_cast<std::size_t>(v) * camera.width + u;
      const float z = image.depth[pixel];
      if (image.ids[pixel] != object_id || std::isnan(z)) continue;
      view.points.insert(view.points.end(),
                         {(u - camera.cx) * inverse_fx * z, (v - camera.cy) * inverse_fy * z, z});
      view.pixels.push_back(static_cast<std::int64_t>(pixel));
    }
  }
  return view;
}

std::vector<float> organized_points(const PinholeCamera& camera, const DepthImage& image) {
  const std::size_t pixels = static_cast<std::size_t>(camera.width) * camera.height;
  require(image.depth.size() == pixels, "the image does not match the camera");
  std::vector<float> points(3 * pixels);
  const float inverse_fx = 1.0f / camera.fx, inverse_fy = 1.0f / camera.fy;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const std::size_t pixel = static_cast<std::size_t>(v) * camera.width + u;
      const float z = image.depth[pixel];  // NaN propagates to all three coordinates
      float* p = &points[3 * pixel];
      p[0] = (u - camera.cx) * inverse_fx * z;
      p[1] = (v - camera.cy) * inverse_fy * z;
      p[2] = z;
    }
  }
  return points;
}

}  // namespace affordpcl
