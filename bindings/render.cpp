#include "affordpcl/render.h"

#include "numpy_views.h"

namespace affordpcl::bindings {

void bind_render(py::module_& m) {
  py::class_<PinholeCamera>(m, "PinholeCamera")
      .def(py::init<>())
      .def_readwrite("width", &PinholeCamera::width)
      .def_readwrite("height", &PinholeCamera::height)
      .def_readwrite("fx", &PinholeCamera::fx)
      .def_readwrite("fy", &PinholeCamera::fy)
      .def_readwrite("cx", &PinholeCamera::cx)
      .def_readwrite("cy", &PinholeCamera::cy)
      .def_readwrite("near", &PinholeCamera::near);

  // meshes: list of (vertices (V, 3) float32 in the optical frame, faces (F, 3) int64, id)
  m.def(
      "render_depth",
      [](const PinholeCamera& camera, const py::list& meshes) {
        struct Part {
          FloatArray vertices;
          IndexArray faces;
          std::int32_t id;
        };
        std::vector<Part> parts;
        for (const py::handle& entry : meshes) {
          const auto t = entry.cast<py::tuple>();
          Part part{t[0].cast<FloatArray>(), t[1].cast<IndexArray>(), t[2].cast<std::int32_t>()};
          if (part.vertices.ndim() != 2 || part.vertices.shape(1) != 3)
            throw InvalidArgument("vertices must have shape (V, 3)");
          if (part.faces.ndim() != 2 || part.faces.shape(1) != 3)
            throw InvalidArgument("faces must have shape (F, 3)");
          parts.push_back(std::move(part));
        }
        DepthImage image = blank_image(camera);
        {
          py::gil_scoped_release release;
          for (const Part& part : parts)
            rasterize(camera, part.vertices.data(), static_cast<std::size_t>(part.vertices.shape(0)),
                      part.faces.data(), static_cast<std::size_t>(part.faces.shape(0)), part.id, image);
        }
        const std::vector<py::ssize_t> shape{camera.height, camera.width};
        return py::make_tuple(to_array(image.depth, shape), to_array(image.ids, shape));
      },
      py::arg("camera"), py::arg("meshes"));
}

}  // namespace affordpcl::bindings
