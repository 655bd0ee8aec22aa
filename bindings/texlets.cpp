#include "affordpcl/texlets.h"

#include "numpy_views.h"

namespace affordpcl::bindings {

void bind_texlets(py::module_& m) {
  py::class_<TexletParams>(m, "TexletParams")
      .def(py::init<>())
      .def_readwrite("cell_size", &TexletParams::cell_size)
      .def_readwrite("min_points", &TexletParams::min_points)
      .def_readwrite("min_planarity", &TexletParams::min_planarity)
      .def_readwrite("adapt_to_spacing", &TexletParams::adapt_to_spacing)
      .def_property(
          "viewpoint",
          [](const TexletParams& p) { return std::vector<float>(p.viewpoint.data(), p.viewpoint.data() + 3); },
          [](TexletParams& p, const std::vector<float>& v) {
            if (v.size() != 3) throw InvalidArgument("viewpoint must have 3 coordinates");
            p.viewpoint = Eigen::Vector3f(v[0], v[1], v[2]);
          });

  m.def(
      "texlets",
      [](const FloatArray& points, const std::optional<ByteArray>& colors,
         const std::optional<IndexArray>& indices, const TexletParams& params) {
        const PointsView view = points_view(points);
        const ColorsView colour_view = colors_view(colors, view);
        const Indices subset = indices_from(indices, view);
        Texlets t;
        {
          py::gil_scoped_release release;
          t = extract_texlets(view, colour_view, subset, params);
        }
        const auto k = static_cast<py::ssize_t>(t.size());
        py::dict out;
        out["positions"] = to_array(t.positions, {k, 3});
        out["normals"] = to_array(t.normals, {k, 3});
        out["colors"] = t.colors.empty() ? py::object(py::none()) : py::object(to_array(t.colors, {k, 3}));
        out["planarity"] = to_array(t.planarity, {k});
        out["counts"] = to_array(t.counts, {k});
        out["cell_size"] = t.cell_size;
        return out;
      },
      py::arg("points").noconvert(), py::arg("colors").noconvert() = py::none(),
      py::arg("indices").noconvert() = py::none(), py::arg("params"));
}

}  // namespace affordpcl::bindings
