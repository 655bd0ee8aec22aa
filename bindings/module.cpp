// affordpcl._core: one binding file per C++ module (bindings/planes.cpp binds
// cpp/src/planes.cpp, ...), registered here.
#include <ios>

#include <pcl/exceptions.h>
#include <pybind11/pybind11.h>

namespace py = pybind11;

namespace affordpcl::bindings {
void bind_filters(py::module_& m);
void bind_planes(py::module_& m);
void bind_clusters(py::module_& m);
void bind_texlets(py::module_& m);
void bind_relations(py::module_& m);
void bind_properties(py::module_& m);
void bind_io(py::module_& m);
void bind_segmentation(py::module_& m);
void bind_render(py::module_& m);
void bind_features(py::module_& m);
}  // namespace affordpcl::bindings

PYBIND11_MODULE(_core, m) {
  m.doc() = "C++/PCL perception core of affordpcl (use affordpcl.perception instead)";
  // InvalidArgument derives from std::invalid_argument, which pybind11 maps to
  // ValueError. File errors become OSError; PCL's own exceptions RuntimeError.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const std::ios_base::failure& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const pcl::IOException& e) {
      PyErr_SetString(PyExc_OSError, e.detailedMessage());
    } catch (const pcl::PCLException& e) {
      PyErr_SetString(PyExc_RuntimeError, e.detailedMessage());
    }
  });
  using namespace affordpcl::bindings;
  bind_filters(m);
  bind_planes(m);
  bind_clusters(m);
  bind_texlets(m);
  bind_relations(m);
  bind_properties(m);
  bind_io(m);
  bind_segmentation(m);
  bind_render(m);
  bind_features(m);
}
