#include "affordpcl/planes.h"

#include "numpy_views.h"

namespace affordpcl::bindings {

py::list planes_to_python(const std::vector<Plane>& planes) {
  py::list out;
  for (const Plane& plane : planes) {
    py::dict entry;
    entry["coefficients"] = to_array(std::vector<float>(plane.coefficients.data(),
                                                        plane.coefficients.data() + 4), {4});
    entry["inliers"] = to_array(plane.inliers);
    out.append(entry);
  }
  return out;
}

namespace {

py::dict to_python(const PlaneRemovalResult& result) {
  py::dict out;
  out["planes"] = planes_to_python(result.planes);
  out["remaining"] = to_array(result.remaining);
  return out;
}

}  // namespace

void bind_planes(py::module_& m) {
  py::class_<RansacPlaneParams>(m, "RansacPlaneParams")
      .def(py::init<>())
      .def_readwrite("max_planes", &RansacPlaneParams::max_planes)
      .def_readwrite("distance_threshold", &RansacPlaneParams::distance_threshold)
      .def_readwrite("threshold_range", &RansacPlaneParams::threshold_range)
      .def_readwrite("min_inliers", &RansacPlaneParams::min_inliers)
      .def_readwrite("max_iterations", &RansacPlaneParams::max_iterations)
      .def_readwrite("sample_size", &RansacPlaneParams::sample_size)
      .def_readwrite("seed", &RansacPlaneParams::seed);

  py::class_<OrganizedPlaneParams>(m, "OrganizedPlaneParams")
      .def(py::init<>())
      .def_readwrite("max_planes", &OrganizedPlaneParams::max_planes)
      .def_readwrite("distance_threshold", &OrganizedPlaneParams::distance_threshold)
      .def_readwrite("angular_threshold", &OrganizedPlaneParams::angular_threshold)
      .def_readwrite("threshold_range", &OrganizedPlaneParams::threshold_range)
      .def_readwrite("min_inliers", &OrganizedPlaneParams::min_inliers)
      .def_readwrite("max_curvature", &OrganizedPlaneParams::max_curvature)
      .def_readwrite("max_depth_change_factor", &OrganizedPlaneParams::max_depth_change_factor)
      .def_readwrite("normal_smoothing_size", &OrganizedPlaneParams::normal_smoothing_size);

  py::class_<SupportParams>(m, "SupportParams")
      .def(py::init<>())
      .def_readwrite("min_height", &SupportParams::min_height)
      .def_readwrite("max_height", &SupportParams::max_height)
      .def_readwrite("margin", &SupportParams::margin)
      .def_readwrite("min_standing", &SupportParams::min_standing);

  m.def(
      "remove_planes_ransac",
      [](const FloatArray& points, const std::optional<IndexArray>& indices,
         const RansacPlaneParams& params) {
        const PointsView view = points_view(points);
        const Indices candidates = indices_from(indices, view);
        PlaneRemovalResult result;
        {
          py::gil_scoped_release release;
          result = remove_planes_ransac(view, candidates, params);
        }
        return to_python(result);
      },
      py::arg("points").noconvert(), py::arg("indices").noconvert() = py::none(),
      py::arg("params"));

  m.def(
      "remove_planes_organized",
      [](const FloatArray& points, const OrganizedPlaneParams& params) {
        const PointsView view = points_view(points);
        PlaneRemovalResult result;
        {
          py::gil_scoped_release release;
          result = remove_planes_organized(view, params);
        }
        return to_python(result);
      },
      py::arg("points").noconvert(), py::arg("params"));
}

}  // namespace affordpcl::bindings
