// Synthetic clouds with known ground truth, shared by the C++ tests.
//
// A Scene is a list of primitive surfaces in a world frame (z up, metres) plus
// the pose of a sensor. It becomes a cloud in the sensor's optical frame
// (x right, y down, z forward, sensor at the origin) in one of two ways:
//  * sample_surfaces: an unorganized cloud, every surface sampled on a regular
//    grid of a given spacing whether the sensor sees it or not;
//  * render: an organized H x W cloud ray-cast through a pinhole camera, NaN
//    where a ray hits nothing.
// Every point carries the label of the surface it came from, and every planar
// surface its exact plane coefficients in the sensor frame, so tests can compare
// what the core finds against what is really there.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "affordpcl/cloud.h"

namespace affordpcl::synthetic {

/// Label of a pixel whose ray hits nothing (its point is NaN).
constexpr int kNoHit = -1;
/// Planes are labelled 0, 1, ... in the order they are added; objects from here on.
constexpr int kFirstObject = 100;

struct Rgb {
  std::uint8_t r = 200, g = 200, b = 200;
};

struct Shape {
  enum class Kind { Rect, Box, Sphere, Cylinder };
  Kind kind = Kind::Rect;
  int label = 0;
  Rgb color;
  // Rect: centre. Box: centre. Sphere: centre. Cylinder: centre of its base.
  Eigen::Vector3f center = Eigen::Vector3f::Zero();
  // Rect: unit axes u, v (normal u x v) and half extents half.x() along u,
  // half.y() along v. Box: half side lengths.
  Eigen::Vector3f u = Eigen::Vector3f::UnitX(), v = Eigen::Vector3f::UnitY();
  Eigen::Vector3f half = Eigen::Vector3f::Zero();
  float yaw = 0.0f;      ///< Box: rotation about the vertical axis, radians
  bool closed = false;   ///< Box: sample the bottom face too (it is hidden on a table)
  float radius = 0.0f;   ///< Sphere, Cylinder
  float height = 0.0f;   ///< Cylinder (vertical, top cap included, bottom omitted)
};

struct Scene {
  std::vector<Shape> shapes;
  /// Maps world points into the sensor's optical frame; identity by default.
  Eigen::Isometry3f camera_from_world = Eigen::Isometry3f::Identity();
  int planes = 0;
  int objects = 0;

  /// A rectangle centred at center spanning +-half_u along u and +-half_v along v.
  int add_rect(const Eigen::Vector3f& center, const Eigen::Vector3f& u, const Eigen::Vector3f& v,
               float half_u, float half_v, Rgb color = {});
  /// A box of the given side lengths whose bottom face is centred at base.
  int add_box(const Eigen::Vector3f& base, const Eigen::Vector3f& sides, float yaw = 0.0f,
              Rgb color = {}, bool closed = false);
  int add_sphere(const Eigen::Vector3f& center, float radius, Rgb color = {});
  int add_cylinder(const Eigen::Vector3f& base, float radius, float height, Rgb color = {});

  /// Points the sensor from eye toward target (world frame, z up).
  void look_at(const Eigen::Vector3f& eye, const Eigen::Vector3f& target);
};

/// A cloud with per-point ground truth.
struct Cloud {
  std::vector<float> points;         ///< float[size][3], NaN where nothing was hit
  std::vector<std::uint8_t> colors;  ///< uint8[size][3]
  std::vector<int> labels;           ///< per point: plane number, kFirstObject + k, or kNoHit
  std::size_t width = 0;
  std::size_t height = 1;
  /// Exact plane of each plane label in the sensor frame (unit normal, d >= 0).
  std::vector<Eigen::Vector4f> planes;

  std::size_t size() const { return labels.size(); }
  PointsView view() const;
  ColorsView color_view() const;
  /// The same buffers seen as an unorganized (N, 3) cloud.
  PointsView flat_view() const;
  Eigen::Vector3f point(std::size_t i) const { return Eigen::Vector3f::Map(&points[3 * i]); }

  Indices with_label(int label) const;
  /// Finite points of any object (not of a plane).
  Indices object_points() const;
  std::vector<int> object_labels() const;  ///< ascending, objects with at least one point
  bool is_plane(std::size_t i) const { return labels[i] >= 0 && labels[i] < kFirstObject; }
  /// Ground-truth labels of points[subset], in order.
  std::vector<int> labels_of(const Indices& subset) const;
  /// Distance of point i to ground-truth plane number `plane`.
  float plane_distance(std::size_t i, int plane) const;
  /// Smallest distance of point i to any ground-truth plane.
  float nearest_plane_distance(std::size_t i) const;
};

/// Unorganized cloud: every surface sampled on a grid of the given spacing (metres).
/// noise_std adds isotropic Gaussian noise (metres per axis) from std::mt19937(seed).
Cloud sample_surfaces(const Scene& scene, float spacing, float noise_std = 0.0f,
                      unsigned seed = 1);

struct Camera {
  int width = 320;
  int height = 240;
  float fx = 290.0f, fy = 290.0f;
  float cx = 159.5f, cy = 119.5f;
};

/// Organized cloud ray-cast through camera; noise_std is Gaussian depth noise (metres).
Cloud render(const Scene& scene, const Camera& camera = {}, float noise_std = 0.0f,
             unsigned seed = 1);

// ---- single objects ------------------------------------------------------
// Stratified samples: one uniformly random point in each spacing x spacing cell
// of the surface. Unlike a lattice they do not alias with the cubic grids of
// texlets and area estimates, and unlike plain random samples their density is
// even. All points get label kFirstObject and the given colour.

/// A square of the given side in the plane spanned by rotation's first two
/// columns (normal = third column), centred at center.
Cloud jittered_square(const Eigen::Matrix3f& rotation, const Eigen::Vector3f& center, float side,
                      float spacing, unsigned seed, Rgb color = {});
/// A disc, oriented like jittered_square.
Cloud jittered_disc(const Eigen::Matrix3f& rotation, const Eigen::Vector3f& center, float radius,
                    float spacing, unsigned seed, Rgb color = {});
/// n points of an isotropic Gaussian blob: no surface at all.
Cloud gaussian_blob(const Eigen::Vector3f& center, float sigma, int n, unsigned seed, Rgb color = {});

// ---- ready-made scenes ----------------------------------------------------

/// A 0.8 x 0.6 m table (label 0) and a 0.8 x 0.4 m wall behind it (label 1), with
/// four objects standing on the table: a red box, a green sphere, a blue
/// cylinder and a yellow cube, 10 cm or more apart. Seen from above and in front.
Scene table_and_wall();

/// A 0.8 x 0.6 m table (label 0) over a floor 0.75 m lower (label 1) with the
/// objects of table_and_wall on it, for a camera 0.55 m above the table.
Scene tabletop();

/// Two boxes touching side by side on a 0.6 x 0.5 m table (label 0): a red 10 cm
/// cube and a blue 4 cm cube, seen from the front right so that the concave
/// junction between them is in view.
Scene touching_boxes();

// ---- evaluation -----------------------------------------------------------

/// Adjusted Rand index of two labelings of the same points (1 = identical partitions).
double adjusted_rand_index(const std::vector<int>& a, const std::vector<int>& b);

/// Per-point cluster number for points[subset]: k for clusters[k], -1 for none.
std::vector<int> cluster_labels(const Indices& subset, const std::vector<Indices>& clusters);

/// Intersection over union of two ascending index sets.
double iou(const Indices& a, const Indices& b);

/// Angle in degrees between the normals of two planes whose signs were normalised.
double normal_angle_deg(const Eigen::Vector4f& a, const Eigen::Vector4f& b);

/// a, oriented to the repository's convention: unit normal, d >= 0.
Eigen::Vector4f canonical_plane(Eigen::Vector4f a);

/// A uniformly random rotation.
Eigen::Matrix3f random_rotation(std::mt19937& rng);

}  // namespace affordpcl::synthetic
