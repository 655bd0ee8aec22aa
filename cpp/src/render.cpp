#include "affordpcl/render.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace affordpcl {

DepthImage blank_image(const PinholeCamera& camera) {
  require(camera.width > 0 && camera.height > 0 && camera.width <= 16384 &&
              camera.height <= 16384,
          "image size must be in 1..16384 pixels");
  require(camera.fx > 0 && camera.fy > 0, "focal lengths must be positive");
  require(camera.near > 0, "near must be positive");
  const std::size_t n = static_cast<std::size_t>(camera.width) * camera.height;
  return {std::vector<float>(n, std::numeric_limits<float>::quiet_NaN()),
          std::vector<std::int32_t>(n, -1)};
}

void rasterize(const PinholeCamera& camera, const float* vertices, std::size_t n_vertices,
               const std::int64_t* faces, std::size_t n_faces, std::int32_t id, DepthImage& image) {
  const std::size_t pixels = static_cast<std::size_t>(camera.width) * camera.height;
  require(image.depth.size() == pixels && image.ids.size() == pixels,
          "the image does not match the camera");
  for (std::size_t f = 0; f < 3 * n_faces; ++f)
    require(faces[f] >= 0 && static_cast<std::size_t>(faces[f]) < n_vertices,
            "face indices must refer to vertices");

  // Screen position (u, v) and inverse depth of every vertex.
  std::vector<float> u(n_vertices), v(n_vertices), inverse_z(n_vertices);
  for (std::size_t i = 0; i < n_vertices; ++i) {
    const float x = vertices[3 * i], y = vertices[3 * i + 1], z = vertices[3 * i + 2];
    inverse_z[i] = z > camera.near ? 1.0f / z : 0.0f;
    u[i] = camera.fx * x * inverse_z[i] + camera.cx;
    v[i] = camera.fy * y * inverse_z[i] + camera.cy;
  }

  for (std::size_t f = 0; f < n_faces; ++f) {
    const std::int64_t a = faces[3 * f], b = faces[3 * f + 1], c = faces[3 * f + 2];
    if (inverse_z[a] == 0 || inverse_z[b] == 0 || inverse_z[c] == 0) continue;  // behind near
    // Twice the signed area; either winding is drawn (meshes need not be consistent).
    const float area = (u[b] - u[a]) * (v[c] - v[a]) - (u[c] - u[a]) * (v[b] - v[a]);
    if (std::abs(area) < 1e-12f) continue;
    const float inverse_area = 1.0f / area;
    // Pixel centres are at integer coordinates (pixel k spans [k - 0.5, k + 0.5]).
    const int u0 = std::max(0, static_cast<int>(std::ceil(std::min({u[a], u[b], u[c]}))));
    const int u1 = std::min(camera.width - 1, static_cast<int>(std::floor(std::max({u[a], u[b], u[c]}))));
    const int v0 = std::max(0, static_cast<int>(std::ceil(std::min({v[a], v[b], v[c]}))));
    const int v1 = std::min(camera.height - 1, static_cast<int>(std::floor(std::max({v[a], v[b], v[c]}))));
    for (int py = v0; py <= v1; ++py) {
      for (int px = u0; px <= u1; ++px) {
        // Barycentric weights from edge functions.
        const float wa = ((u[b] - px) * (v[c] - py) - (u[c] - px) * (v[b] - py)) * inverse_area;
        const float wb = ((u[c] - px) * (v[a] - py) - (u[a] - px) * (v[c] - py)) * inverse_area;
        const float wc = 1.0f - wa - wb;
        if (wa < 0 || wb < 0 || wc < 0) continue;
        const float depth = 1.0f / (wa * inverse_z[a] + wb * inverse_z[b] + wc * inverse_z[c]);
        const std::size_t pixel = static_cast<std::size_t>(py) * camera.width + px;
        float& stored = image.depth[pixel];
        if (std::isnan(stored) || depth < stored) {
          stored = depth;
          image.ids[pixel] = id;
        }
      }
    }
  }
}

}  // namespace affordpcl
