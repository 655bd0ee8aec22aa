#include "affordpcl/relations.h"

#include "numpy_views.h"

namespace affordpcl::bindings {

void bind_relations(py::module_& m) {
  m.def(
      "relation_histogram",
      [](const FloatArray& positions, const FloatArray& normals, int angle_bins,
         int distance_bins, bool convexity) {
        if (positions.ndim() != 2 || positions.shape(1) != 3)
          throw InvalidArgument("positions must have shape (K, 3)");
        if (normals.ndim() != 2 || normals.shape(1) != 3 || normals.shape(0) != positions.shape(0))
          throw InvalidArgument("normals must have the shape of positions");
        const auto k = static_cast<std::size_t>(positions.shape(0));
        std::vector<float> histogram;
        {
          py::gil_scoped_release release;
          histogram = relation_histogram(positions.data(), normals.data(), k, angle_bins,
                                         distance_bins, convexity);
        }
        if (convexity) return to_array(histogram, {2, angle_bins, distance_bins});
        return to_array(histogram, {angle_bins, distance_bins});
      },
      py::arg("positions").noconvert(), py::arg("normals").noconvert(),
      py::arg("angle_bins") = 12, py::arg("distance_bins") = 12, py::arg("convexity") = false);
}

}  // namespace affordpcl::bindings
