#include "affordpcl/filters.h"

#include "numpy_views.h"

namespace affordpcl::bindings {

void bind_filters(py::module_& m) {
  m.def(
      "finite_indices",
      [](const FloatArray& points) {
        const PointsView view = points_view(points);
        Indices out;
        {
          py::gil_scoped_release release;
          out = finite_indices(view);
        }
        return to_array(out);
      },
      py::arg("points").noconvert());

  m.def(
      "voxel_grid",
      [](const FloatArray& points, const std::optional<ByteArray>& colors,
         const std::optional<IndexArray>& indices, float leaf_size) {
        const PointsView view = points_view(points);
        const ColorsView colour_view = colors_view(colors, view);
        Indices subset = indices ? indices_from(indices, view) : finite_indices(view);
        VoxelGrid grid;
        {
          py::gil_scoped_release release;
          grid = voxel_grid(view, colour_view, subset, leaf_size);
        }
        const auto n = static_cast<py::ssize_t>(grid.voxels());
        py::object grid_colors = py::none();
        if (!grid.colors.empty()) grid_colors = to_array(grid.colors, {n, 3});
        return py::make_tuple(to_array(grid.centroids, {n, 3}), grid_colors,
                              to_array(grid.voxel_of, {static_cast<py::ssize_t>(subset.size())}),
                              to_array(subset));
      },
      py::arg("points").noconvert(), py::arg("colors").noconvert() = py::none(),
      py::arg("indices").noconvert() = py::none(), py::arg("leaf_size"));
}

}  // namespace affordpcl::bindings
