#include "affordpcl/properties.h"

#include "numpy_views.h"

namespace affordpcl::bindings {

py::dict properties_to_python(const ObjectProperties& p) {
  auto vec = [](const Eigen::Vector3f& v) { return to_array(std::vector<float>(v.data(), v.data() + 3), {3}); };
  py::dict out;
  out["n_points"] = p.n_points;
  out["centroid"] = vec(p.centroid);
  out["extent"] = vec(p.extent);
  // Eigen stores columns contiguously, so column r (axis r) becomes numpy row r.
  out["axes"] = to_array(std::vector<float>(p.axes.data(), p.axes.data() + 9), {3, 3});
  out["area"] = p.area;
  out["eccentricity"] = p.eccentricity;
  out["hue"] = p.hue;
  out["saturation"] = p.saturation;
  out["value"] = p.value;
  out["dominant_rgb"] = vec(p.dominant_rgb);
  out["achromatic"] = p.achromatic;
  return out;
}

void bind_properties(py::module_& m) {
  py::class_<PropertyParams>(m, "PropertyParams")
      .def(py::init<>())
      .def_readwrite("area_cell_size", &PropertyParams::area_cell_size);

  m.def(
      "object_properties",
      [](const FloatArray& points, const std::optional<ByteArray>& colors,
         const std::optional<IndexArray>& indices, const PropertyParams& params) {
        const PointsView view = points_view(points);
        const ColorsView colour_view = colors_view(colors, view);
        const Indices subset = indices_from(indices, view);
        ObjectProperties p;
        {
          py::gil_scoped_release release;
          p = object_properties(view, colour_view, subset, params);
        }
        return properties_to_python(p);
      },
      py::arg("points").noconvert(), py::arg("colors").noconvert() = py::none(),
      py::arg("indices").noconvert() = py::none(), py::arg("params"));
}

}  // namespace affordpcl::bindings
