#include "affordpcl/segmentation.h"

#include "numpy_views.h"

namespace affordpcl::bindings {

py::dict properties_to_python(const ObjectProperties& p);  // properties.cpp
py::list planes_to_python(const std::vector<Plane>& planes);  // planes.cpp

void bind_segmentation(py::module_& m) {
  py::enum_<PlaneMethod>(m, "PlaneMethod")
      .value("none", PlaneMethod::None)
      .value("ransac", PlaneMethod::Ransac)
      .value("organized", PlaneMethod::Organized);
  py::enum_<ClusterMethod>(m, "ClusterMethod")
      .value("euclidean", ClusterMethod::Euclidean)
      .value("organized", ClusterMethod::Organized)
      .value("supervoxel", ClusterMethod::Supervoxel);

  py::class_<SceneParams>(m, "SceneParams")
      .def(py::init<>())
      .def_readwrite("voxel_size", &SceneParams::voxel_size)
      .def_readwrite("plane_method", &SceneParams::plane_method)
      .def_readwrite("ransac", &SceneParams::ransac)
      .def_readwrite("organized", &SceneParams::organized)
      .def_readwrite("supports_only", &SceneParams::supports_only)
      .def_readwrite("support", &SceneParams::support)
      .def_readwrite("cluster_method", &SceneParams::cluster_method)
      .def_readwrite("euclidean", &SceneParams::euclidean)
      .def_readwrite("supervoxel", &SceneParams::supervoxel)
      .def_readwrite("bottom_cell_size", &SceneParams::bottom_cell_size)
      .def_readwrite("describe", &SceneParams::describe)
      .def_readwrite("texlets", &SceneParams::texlets)
      .def_readwrite("angle_bins", &SceneParams::angle_bins)
      .def_readwrite("distance_bins", &SceneParams::distance_bins)
      .def_readwrite("convexity", &SceneParams::convexity)
      .def_readwrite("properties", &SceneParams::properties);

  m.def(
      "segment_objects",
      [](const FloatArray& points, const std::optional<ByteArray>& colors,
         const SceneParams& params) {
        const PointsView view = points_view(points);
        const ColorsView colour_view = colors_view(colors, view);
        SceneSegmentation scene;
        {
          py::gil_scoped_release release;
          scene = segment_objects(view, colour_view, params);
        }
        py::list objects;
        for (const SceneObject& object : scene.objects) {
          py::dict entry;
          entry["indices"] = to_array(object.indices);
          entry["properties"] = properties_to_python(object.properties);
          entry["n_texlets"] = object.n_texlets;
          entry["texlet_cell_size"] = object.texlet_cell_size;
          entry["descriptor"] = object.descriptor.empty()
                                    ? py::object(py::none())
                                    : py::object(to_array(object.descriptor,
                                                          {static_cast<py::ssize_t>(object.descriptor.size())}));
          objects.append(entry);
        }
        py::dict timings;
        for (const auto& [stage, ms] : scene.timings_ms) timings[py::str(stage)] = ms;
        py::dict out;
        out["planes"] = planes_to_python(scene.planes);
        out["objects"] = objects;
        out["timings_ms"] = timings;
        return out;
      },
      py::arg("points").noconvert(), py::arg("colors").noconvert() = py::none(),
      py::arg("params"));
}

}  // namespace affordpcl::bindings
