#include "affordpcl/io.h"

#include "numpy_views.h"

namespace affordpcl::bindings {
namespace {

py::tuple loaded_to_python(LoadedCloud cloud) {
  std::vector<py::ssize_t> shape;
  if (cloud.height > 1)
    shape = {static_cast<py::ssize_t>(cloud.height), static_cast<py::ssize_t>(cloud.width), 3};
  else
    shape = {static_cast<py::ssize_t>(cloud.size()), 3};
  py::object colors = py::none();
  if (!cloud.colors.empty()) colors = to_array(cloud.colors, shape);
  return py::make_tuple(to_array(cloud.points, shape), colors);
}

template <typename Loader>
void bind_loader(py::module_& m, const char* name, Loader loader) {
  m.def(
      name,
      [loader](const std::string& path) {
        LoadedCloud cloud;
        {
          py::gil_scoped_release release;
          cloud = loader(path);
        }
        return loaded_to_python(std::move(cloud));
      },
      py::arg("path"));
}

template <typename Saver>
void bind_saver(py::module_& m, const char* name, Saver saver) {
  m.def(
      name,
      [saver](const std::string& path, const FloatArray& points,
              const std::optional<ByteArray>& colors, bool binary) {
        const PointsView view = points_view(points);
        const ColorsView colour_view = colors_view(colors, view);
        py::gil_scoped_release release;
        saver(path, view, colour_view, binary);
      },
      py::arg("path"), py::arg("points").noconvert(), py::arg("colors").noconvert() = py::none(),
      py::arg("binary") = true);
}

}  // namespace

void bind_io(py::module_& m) {
  bind_loader(m, "load_pcd", &load_pcd);
  bind_loader(m, "load_ply", &load_ply);
  bind_saver(m, "save_pcd", &save_pcd);
  bind_saver(m, "save_ply", &save_ply);
}

}  // namespace affordpcl::bindings
