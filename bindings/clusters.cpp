#include "affordpcl/clusters.h"

#include "numpy_views.h"

namespace affordpcl::bindings {

void bind_clusters(py::module_& m) {
  py::class_<EuclideanClusterParams>(m, "EuclideanClusterParams")
      .def(py::init<>())
      .def_readwrite("tolerance", &EuclideanClusterParams::tolerance)
      .def_readwrite("min_size", &EuclideanClusterParams::min_size)
      .def_readwrite("max_size", &EuclideanClusterParams::max_size);

  py::class_<SupervoxelParams>(m, "SupervoxelParams")
      .def(py::init<>())
      .def_readwrite("voxel_resolution", &SupervoxelParams::voxel_resolution)
      .def_readwrite("seed_resolution", &SupervoxelParams::seed_resolution)
      .def_readwrite("color_importance", &SupervoxelParams::color_importance)
      .def_readwrite("spatial_importance", &SupervoxelParams::spatial_importance)
      .def_readwrite("normal_importance", &SupervoxelParams::normal_importance)
      .def_readwrite("concavity_tolerance", &SupervoxelParams::concavity_tolerance)
      .def_readwrite("smoothness_threshold", &SupervoxelParams::smoothness_threshold)
      .def_readwrite("sanity_check", &SupervoxelParams::sanity_check)
      .def_readwrite("extended_convexity", &SupervoxelParams::extended_convexity)
      .def_readwrite("min_segment_size", &SupervoxelParams::min_segment_size)
      .def_readwrite("color_merge_distance", &SupervoxelParams::color_merge_distance)
      .def_readwrite("min_size", &SupervoxelParams::min_size)
      .def_readwrite("max_size", &SupervoxelParams::max_size);

  auto bind_distance_clustering = [&m](const char* name, auto function) {
    m.def(
        name,
        [function](const FloatArray& points, const IndexArray& indices,
                   const EuclideanClusterParams& params) {
          const PointsView view = points_view(points);
          const Indices subset = indices_from(indices, view);
          std::vector<Indices> clusters;
          {
            py::gil_scoped_release release;
            clusters = function(view, subset, params);
          }
          return to_list(clusters);
        },
        py::arg("points").noconvert(), py::arg("indices").noconvert(), py::arg("params"));
  };
  bind_distance_clustering("euclidean_clusters", &euclidean_clusters);
  bind_distance_clustering("organized_clusters", &organized_clusters);

  m.def(
      "supervoxel_clusters",
      [](const FloatArray& points, const std::optional<ByteArray>& colors,
         const IndexArray& indices, const SupervoxelParams& params) {
        const PointsView view = points_view(points);
        const ColorsView colour_view = colors_view(colors, view);
        const Indices subset = indices_from(indices, view);
        std::vector<Indices> clusters;
        {
          py::gil_scoped_release release;
          clusters = supervoxel_clusters(view, colour_view, subset, params);
        }
        return to_list(clusters);
      },
      py::arg("points").noconvert(), py::arg("colors").noconvert(),
      py::arg("indices").noconvert(), py::arg("params"));
}

}  // namespace affordpcl::bindings
