#include "affordpcl/features.h"

#include "numpy_views.h"

namespace affordpcl::bindings {

void bind_features(py::module_& m) {
  m.def(
      "esf_descriptor",
      [](const FloatArray& points, const std::optional<IndexArray>& indices, const py::int_& seed) {
        if (seed < py::int_(0)) throw InvalidArgument("seed must be >= 0");
        const std::uint64_t key = seed.cast<std::uint64_t>();
        const PointsView view = points_view(points);
        const Indices subset = indices_from(indices, view);
        std::array<float, kEsfSize> descriptor;
        {
          py::gil_scoped_release release;
          descriptor = esf_descriptor(view, subset, key);
        }
        return to_array(std::vector<float>(descriptor.begin(), descriptor.end()),
                        {static_cast<py::ssize_t>(kEsfSize)});
      },
      py::arg("points").noconvert(), py::arg("indices"), py::arg("seed"));
}

}  // namespace affordpcl::bindings
