#include "synthetic.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <utility>

namespace affordpcl::synthetic {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kPi = 3.14159265358979f;

// Ray parameter of the nearest hit in front of the origin, or +inf.
constexpr float kMiss = std::numeric_limits<float>::infinity();
constexpr float kEpsilon = 1e-6f;

Eigen::Matrix3f yaw_rotation(float yaw) {
  return Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ()).toRotationMatrix();
}

// Grid of n cell centres across [-half, half]: no sample lies on an edge, so
// faces of a box share no points and no sample sits exactly on a cell boundary
// chosen by the caller.
std::vector<float> centres(float half, float spacing) {
  const int n = std::max(1, static_cast<int>(std::lround(2.0f * half / spacing)));
  const float step = 2.0f * half / n;
  std::vector<float> out(n);
  for (int i = 0; i < n; ++i) out[i] = -half + (i + 0.5f) * step;
  return out;
}

// Points of one shape in the world frame.
std::vector<Eigen::Vector3f> sample_shape(const Shape& s, float spacing) {
  std::vector<Eigen::Vector3f> out;
  switch (s.kind) {
    case Shape::Kind::Rect:
      for (float a : centres(s.half.x(), spacing))
        for (float b : centres(s.half.y(), spacing)) out.push_back(s.center + a * s.u + b * s.v);
      break;
    case Shape::Kind::Box: {
      const Eigen::Matrix3f r = yaw_rotation(s.yaw);
      const Eigen::Vector3f& h = s.half;
      // For each face: the fixed axis, its sign, and the two in-face axes.
      for (int axis = 0; axis < 3; ++axis) {
        const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
        for (float sign : {-1.0f, 1.0f}) {
          if (axis == 2 && sign < 0 && !s.closed) continue;  // resting on the table
          for (float p : centres(h[a1], spacing))
            for (float q : centres(h[a2], spacing)) {
              Eigen::Vector3f local;
              local[axis] = sign * h[axis];
              local[a1] = p;
              local[a2] = q;
              out.push_back(s.center + r * local);
            }
        }
      }
      break;
    }
    case Shape::Kind::Sphere: {
      // Fibonacci lattice: near-uniform spacing over the whole sphere.
      const int n = static_cast<int>(std::ceil(4.0f * kPi * s.radius * s.radius /
                                               (spacing * spacing)));
      const float golden = kPi * (3.0f - std::sqrt(5.0f));
      for (int i = 0; i < n; ++i) {
        const float z = 1.0f - (2.0f * i + 1.0f) / n;
        const float rho = std::sqrt(std::max(0.0f, 1.0f - z * z));
        const float phi = golden * i;
        out.push_back(s.center + s.radius * Eigen::Vector3f(rho * std::cos(phi),
                                                            rho * std::sin(phi), z));
      }
      break;
    }
    case Shape::Kind::Cylinder: {
      const int around = std::max(3, static_cast<int>(std::ceil(2 * kPi * s.radius / spacing)));
      for (float z : centres(0.5f * s.height, spacing))
        for (int k = 0; k < around; ++k) {
          const float phi = 2 * kPi * (k + 0.5f) / around;
          out.push_back(s.center + Eigen::Vector3f(s.radius * std::cos(phi),
                                                   s.radius * std::sin(phi), 0.5f * s.height + z));
        }
      for (float x : centres(s.radius, spacing))
        for (float y : centres(s.radius, spacing))
          if (x * x + y * y <= s.radius * s.radius)
            out.push_back(s.center + Eigen::Vector3f(x, y, s.height));
      break;
    }
  }
  return out;
}

// Nearest positive t with origin + t * dir on the shape (world frame).
float intersect(const Shape& s, const Eigen::Vector3f& origin, const Eigen::Vector3f& dir) {
  switch (s.kind) {
    case Shape::Kind::Rect: {
      const Eigen::Vector3f n = s.u.cross(s.v);
      const float denom = dir.dot(n);
      if (std::abs(denom) < kEpsilon) return kMiss;
      const float t = (s.center - origin).dot(n) / denom;
      if (t <= kEpsilon) return kMiss;
      const Eigen::Vector3f q = origin + t * dir - s.center;
      return std::abs(q.dot(s.u)) <= s.half.x() && std::abs(q.dot(s.v)) <= s.half.y() ? t : kMiss;
    }
    case Shape::Kind::Box: {
      // Slab method in the box's own frame.
      const Eigen::Matrix3f r = yaw_rotation(s.yaw).transpose();
      const Eigen::Vector3f o = r * (origin - s.center), d = r * dir;
      float near = -kMiss, far = kMiss;
      for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < kEpsilon) {
          if (std::abs(o[a]) > s.half[a]) return kMiss;
          continue;
        }
        float t0 = (-s.half[a] - o[a]) / d[a], t1 = (s.half[a] - o[a]) / d[a];
        if (t0 > t1) std::swap(t0, t1);
        near = std::max(near, t0);
        far = std::min(far, t1);
      }
      return near <= far && near > kEpsilon ? near : kMiss;
    }
    case Shape::Kind::Sphere: {
      const Eigen::Vector3f oc = origin - s.center;
      const float b = oc.dot(dir), a = dir.squaredNorm();
      const float disc = b * b - a * (oc.squaredNorm() - s.radius * s.radius);
      if (disc < 0) return kMiss;
      const float t = (-b - std::sqrt(disc)) / a;
      return t > kEpsilon ? t : kMiss;
    }
    case Shape::Kind::Cylinder: {
      float best = kMiss;
      const Eigen::Vector2f oc = (origin - s.center).head<2>(), d = dir.head<2>();
      const float a = d.squaredNorm();
      if (a > kEpsilon) {
        const float b = oc.dot(d), disc = b * b - a * (oc.squaredNorm() - s.radius * s.radius);
        if (disc >= 0) {
          const float t = (-b - std::sqrt(disc)) / a;
          const float z = origin.z() + t * dir.z() - s.center.z();
          if (t > kEpsilon && z >= 0 && z <= s.height) best = t;
        }
      }
      if (std::abs(dir.z()) > kEpsilon) {
        const float t = (s.center.z() + s.height - origin.z()) / dir.z();
        const Eigen::Vector2f q = oc + t * d;
        if (t > kEpsilon && q.squaredNorm() <= s.radius * s.radius) best = std::min(best, t);
      }
      return best;
    }
  }
  return kMiss;
}

void push_rgb(std::vector<std::uint8_t>& colors, Rgb c) {
  colors.push_back(c.r);
  colors.push_back(c.g);
  colors.push_back(c.b);
}

// Exact plane of every Rect in the sensor frame, indexed by plane label.
std::vector<Eigen::Vector4f> sensor_planes(const Scene& scene) {
  std::vector<Eigen::Vector4f> planes(scene.planes, Eigen::Vector4f::Zero());
  const Eigen::Matrix3f r = scene.camera_from_world.linear();
  const Eigen::Vector3f t = scene.camera_from_world.translation();
  for (const Shape& s : scene.shapes) {
    if (s.kind != Shape::Kind::Rect) continue;
    const Eigen::Vector3f n_world = s.u.cross(s.v).normalized();
    // n_w . p_w + d_w = 0 with p_w = R^T (p_c - t) gives (R n_w) . p_c + d_w - (R n_w) . t = 0.
    const Eigen::Vector3f n = r * n_world;
    const float d = -n_world.dot(s.center) - n.dot(t);
    planes[s.label] = canonical_plane(Eigen::Vector4f(n.x(), n.y(), n.z(), d));
  }
  return planes;
}

}  // namespace

// ---- Scene -----------------------------------------------------------------

int Scene::add_rect(const Eigen::Vector3f& center, const Eigen::Vector3f& u,
                    const Eigen::Vector3f& v, float half_u, float half_v, Rgb color) {
  Shape s;
  s.kind = Shape::Kind::Rect;
  s.label = planes++;
  s.color = color;
  s.center = center;
  s.u = u.normalized();
  s.v = v.normalized();
  s.half = Eigen::Vector3f(half_u, half_v, 0);
  shapes.push_back(s);
  return s.label;
}

int Scene::add_box(const Eigen::Vector3f& base, const Eigen::Vector3f& sides, float yaw,
                   Rgb color, bool closed) {
  Shape s;
  s.kind = Shape::Kind::Box;
  s.label = kFirstObject + objects++;
  s.color = color;
  s.half = 0.5f * sides;
  s.center = base + Eigen::Vector3f(0, 0, s.half.z());
  s.yaw = yaw;
  s.closed = closed;
  shapes.push_back(s);
  return s.label;
}

int Scene::add_sphere(const Eigen::Vector3f& center, float radius, Rgb color) {
  Shape s;
  s.kind = Shape::Kind::Sphere;
  s.label = kFirstObject + objects++;
  s.color = color;
  s.center = center;
  s.radius = radius;
  shapes.push_back(s);
  return s.label;
}

int Scene::add_cylinder(const Eigen::Vector3f& base, float radius, float height, Rgb color) {
  Shape s;
  s.kind = Shape::Kind::Cylinder;
  s.label = kFirstObject + objects++;
  s.color = color;
  s.center = base;
  s.radius = radius;
  s.height = height;
  shapes.push_back(s);
  return s.label;
}

void Scene::look_at(const Eigen::Vector3f& eye, const Eigen::Vector3f& target) {
  // Optical frame: z forward, x right, y down (= z x x).
  const Eigen::Vector3f z = (target - eye).normalized();
  const Eigen::Vector3f x = z.cross(Eigen::Vector3f::UnitZ()).normalized();
  const Eigen::Vector3f y = z.cross(x);
  Eigen::Matrix3f world_from_camera;
  world_from_camera << x, y, z;
  camera_from_world.linear() = world_from_camera.transpose();
  camera_from_world.translation() = -world_from_camera.transpose() * eye;
}

// ---- Cloud -----------------------------------------------------------------

PointsView Cloud::view() const { return {points.data(), size(), width, height}; }
PointsView Cloud::flat_view() const { return {points.data(), size(), size(), 1}; }
ColorsView Cloud::color_view() const { return {colors.data(), size()}; }

Indices Cloud::with_label(int label) const {
  Indices out;
  for (std::size_t i = 0; i < size(); ++i)
    if (labels[i] == label) out.push_back(static_cast<int>(i));
  return out;
}

Indices Cloud::object_points() const {
  Indices out;
  for (std::size_t i = 0; i < size(); ++i)
    if (labels[i] >= kFirstObject) out.push_back(static_cast<int>(i));
  return out;
}

std::vector<int> Cloud::object_labels() const {
  std::set<int> seen;
  for (int l : labels)
    if (l >= kFirstObject) seen.insert(l);
  return {seen.begin(), seen.end()};
}

std::vector<int> Cloud::labels_of(const Indices& subset) const {
  std::vector<int> out;
  out.reserve(subset.size());
  for (int i : subset) out.push_back(labels[i]);
  return out;
}

float Cloud::plane_distance(std::size_t i, int plane) const {
  const Eigen::Vector4f& q = planes[plane];
  return std::abs(q.head<3>().dot(point(i)) + q[3]);
}

float Cloud::nearest_plane_distance(std::size_t i) const {
  float best = std::numeric_limits<float>::infinity();
  for (std::size_t p = 0; p < planes.size(); ++p)
    best = std::min(best, plane_distance(i, static_cast<int>(p)));
  return best;
}

// ---- clouds from scenes ----------------------------------------------------

Cloud sample_surfaces(const Scene& scene, float spacing, float noise_std, unsigned seed) {
  Cloud cloud;
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, noise_std);
  for (const Shape& s : scene.shapes)
    for (const Eigen::Vector3f& w : sample_shape(s, spacing)) {
      Eigen::Vector3f p = scene.camera_from_world * w;
      if (noise_std > 0) p += Eigen::Vector3f(noise(rng), noise(rng), noise(rng));
      cloud.points.insert(cloud.points.end(), p.data(), p.data() + 3);
      push_rgb(cloud.colors, s.color);
      cloud.labels.push_back(s.label);
    }
  cloud.width = cloud.size();
  cloud.planes = sensor_planes(scene);
  return cloud;
}

Cloud render(const Scene& scene, const Camera& camera, float noise_std, unsigned seed) {
  Cloud cloud;
  cloud.width = camera.width;
  cloud.height = camera.height;
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, noise_std);
  const Eigen::Isometry3f world_from_camera = scene.camera_from_world.inverse();
  const Eigen::Vector3f eye = world_from_camera.translation();
  for (int row = 0; row < camera.height; ++row)
    for (int col = 0; col < camera.width; ++col) {
      // Ray through the pixel centre with z = 1 in the optical frame: t is the depth.
      const Eigen::Vector3f ray((col - camera.cx) / camera.fx, (row - camera.cy) / camera.fy, 1);
      const Eigen::Vector3f dir = world_from_camera.linear() * ray;
      float best = kMiss;
      const Shape* hit = nullptr;
      for (const Shape& s : scene.shapes) {
        const float t = intersect(s, eye, dir);
        if (t < best) {
          best = t;
          hit = &s;
        }
      }
      if (hit == nullptr) {
        cloud.points.insert(cloud.points.end(), {kNaN, kNaN, kNaN});
        push_rgb(cloud.colors, {0, 0, 0});
        cloud.labels.push_back(kNoHit);
        continue;
      }
      const float depth = noise_std > 0 ? best + noise(rng) : best;
      const Eigen::Vector3f p = depth * ray;
      cloud.points.insert(cloud.points.end(), p.data(), p.data() + 3);
      push_rgb(cloud.colors, hit->color);
      cloud.labels.push_back(hit->label);
    }
  cloud.planes = sensor_planes(scene);
  return cloud;
}

// ---- single objects -----------------------------------------------------------

namespace {

Cloud single_object(const std::vector<Eigen::Vector3f>& points, Rgb color) {
  Cloud cloud;
  for (const Eigen::Vector3f& p : points) {
    cloud.points.insert(cloud.points.end(), p.data(), p.data() + 3);
    push_rgb(cloud.colors, color);
    cloud.labels.push_back(kFirstObject);
  }
  cloud.width = cloud.size();
  return cloud;
}

// Stratified points over [-half, half]^2 whose local (x, y) passes `keep`.
template <typename Keep>
std::vector<Eigen::Vector3f> stratified(const Eigen::Matrix3f& rotation, const Eigen::Vector3f& center,
                                        float half, float spacing, unsigned seed, Keep keep) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  const int n = static_cast<int>(std::lround(2 * half / spacing));
  const float step = 2 * half / n;
  std::vector<Eigen::Vector3f> out;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const float x = -half + (i + unit(rng)) * step, y = -half + (j + unit(rng)) * step;
      if (keep(x, y)) out.push_back(center + rotation.col(0) * x + rotation.col(1) * y);
    }
  return out;
}

}  // namespace

Cloud jittered_square(const Eigen::Matrix3f& rotation, const Eigen::Vector3f& center, float side,
                      float spacing, unsigned seed, Rgb color) {
  return single_object(
      stratified(rotation, center, 0.5f * side, spacing, seed, [](float, float) { return true; }),
      color);
}

Cloud jittered_disc(const Eigen::Matrix3f& rotation, const Eigen::Vector3f& center, float radius,
                    float spacing, unsigned seed, Rgb color) {
  return single_object(stratified(rotation, center, radius, spacing, seed,
                                  [&](float x, float y) { return x * x + y * y <= radius * radius; }),
                       color);
}

Cloud gaussian_blob(const Eigen::Vector3f& center, float sigma, int n, unsigned seed, Rgb color) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, sigma);
  std::vector<Eigen::Vector3f> points;
  for (int k = 0; k < n; ++k) points.push_back(center + Eigen::Vector3f(g(rng), g(rng), g(rng)));
  return single_object(points, color);
}

// ---- ready-made scenes -------------------------------------------------------

namespace {

// Four objects on a table whose top is the world plane z = 0.
void add_table_objects(Scene& scene) {
  scene.add_box({-0.2f, -0.05f, 0}, {0.12f, 0.08f, 0.10f}, 0.35f, {220, 30, 30});
  scene.add_sphere({0.0f, 0.12f, 0.05f}, 0.05f, {30, 200, 40});
  scene.add_cylinder({0.2f, -0.02f, 0}, 0.035f, 0.12f, {40, 60, 220});
  scene.add_box({0.02f, -0.15f, 0}, {0.06f, 0.06f, 0.06f}, -0.5f, {230, 210, 30});
}

}  // namespace

Scene table_and_wall() {
  Scene scene;
  scene.add_rect({0, 0, 0}, Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY(), 0.4f, 0.3f,
                 {150, 110, 70});
  scene.add_rect({0, 0.35f, 0.2f}, Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitZ(), 0.4f, 0.2f,
                 {240, 240, 235});
  add_table_objects(scene);
  scene.look_at({0, -0.7f, 0.6f}, {0, 0, 0});
  return scene;
}

Scene tabletop() {
  Scene scene;
  scene.add_rect({0, 0, 0}, Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY(), 0.4f, 0.3f,
                 {150, 110, 70});
  scene.add_rect({0, 0, -0.75f}, Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY(), 2.0f, 2.0f,
                 {90, 90, 90});
  add_table_objects(scene);
  scene.look_at({0, -0.8f, 0.5f}, {0, 0.1f, -0.15f});
  return scene;
}

Scene touching_boxes() {
  Scene scene;
  scene.add_rect({0, 0, 0}, Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY(), 0.3f, 0.25f,
                 {150, 110, 70});
  // The small box stands against the big box's +x face, centred on it.
  scene.add_box({0, 0, 0}, {0.10f, 0.10f, 0.10f}, 0.0f, {200, 40, 40});
  scene.add_box({0.07f, 0, 0}, {0.04f, 0.04f, 0.04f}, 0.0f, {40, 60, 220});
  // From the front right, so that the concave junction (small top against big
  // side) is in view rather than edge-on.
  scene.look_at({0.45f, -0.45f, 0.4f}, {0.05f, 0, 0.03f});
  return scene;
}

// ---- evaluation -----------------------------------------------------------

double adjusted_rand_index(const std::vector<int>& a, const std::vector<int>& b) {
  const std::size_t n = a.size();
  if (n != b.size()) return std::numeric_limits<double>::quiet_NaN();
  auto pairs = [](double c) { return 0.5 * c * (c - 1.0); };
  std::map<std::pair<int, int>, double> joint;
  std::map<int, double> rows, cols;
  for (std::size_t i = 0; i < n; ++i) {
    joint[{a[i], b[i]}] += 1;
    rows[a[i]] += 1;
    cols[b[i]] += 1;
  }
  double index = 0, sum_rows = 0, sum_cols = 0;
  for (const auto& j : joint) index += pairs(j.second);
  for (const auto& r : rows) sum_rows += pairs(r.second);
  for (const auto& c : cols) sum_cols += pairs(c.second);
  const double expected = sum_rows * sum_cols / pairs(static_cast<double>(n));
  const double maximum = 0.5 * (sum_rows + sum_cols);
  if (maximum == expected) return 1.0;  // both labelings trivial (one cluster or all singletons)
  return (index - expected) / (maximum - expected);
}

std::vector<int> cluster_labels(const Indices& subset, const std::vector<Indices>& clusters) {
  std::map<int, int> owner;
  for (std::size_t k = 0; k < clusters.size(); ++k)
    for (int i : clusters[k]) owner[i] = static_cast<int>(k);
  std::vector<int> out;
  out.reserve(subset.size());
  for (int i : subset) {
    const auto it = owner.find(i);
    out.push_back(it == owner.end() ? -1 : it->second);
  }
  return out;
}

double iou(const Indices& a, const Indices& b) {
  Indices both;
  std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(both));
  const double united = static_cast<double>(a.size() + b.size() - both.size());
  return united > 0 ? both.size() / united : 0.0;
}

Eigen::Vector4f canonical_plane(Eigen::Vector4f a) {
  a /= a.head<3>().norm();
  if (a[3] < 0) a = -a;
  return a;
}

double normal_angle_deg(const Eigen::Vector4f& a, const Eigen::Vector4f& b) {
  const double c = a.head<3>().normalized().dot(b.head<3>().normalized());
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI;
}

Eigen::Matrix3f random_rotation(std::mt19937& rng) {
  std::normal_distribution<float> g(0.0f, 1.0f);
  return Eigen::Quaternionf(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
}

}  // namespace affordpcl::synthetic
