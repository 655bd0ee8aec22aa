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

/// Raises `type` with a message that may hold a path in the file system's
/// encoding: decoded as os.fsdecode does, so that a path which is not UTF-8
/// reads back as the path the caller gave.
[[noreturn]] void raise_with_path(PyObject* type, const char* message) {
  PyObject* text = PyUnicode_DecodeFSDefault(message);
  if (text != nullptr) {
    PyErr_SetObject(type, text);
    Py_DECREF(text);
  }
  throw py::error_already_set();
}

// path (here and in the savers): bytes (os.fsencode) or str.
template <typename Loader>
void bind_loader(py::module_& m, const char* name, Loader loader) {
  m.def(
      name,
      [loader](const std::string& path) {
        LoadedCloud cloud;
        try {
          py::gil_scoped_release release;
          cloud = loader(path);
        } catch (const std::ios_base::failure& error) {
          raise_with_path(PyExc_OSError, error.what());
        } catch (const std::invalid_argument& error) {
          raise_with_path(PyExc_ValueError, error.what());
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
        try {
          py::gil_scoped_release release;
          saver(path, view, colour_view, binary);
        } catch (const std::ios_base::failure& error) {
          raise_with_path(PyExc_OSError, error.what());
        }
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
