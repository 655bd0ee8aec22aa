// Conversions between numpy arrays and the core's views, shared by every binding.
//
// Bindings take arrays with py::arg(...).noconvert(): the Python layer
// (affordpcl.perception) validates and converts once, so the core reads the
// caller's buffer in place and a wrong dtype or layout is a TypeError here
// rather than a silent copy.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "affordpcl/cloud.h"

namespace affordpcl::bindings {

namespace py = pybind11;

using FloatArray = py::array_t<float, py::array::c_style>;
using ByteArray = py::array_t<std::uint8_t, py::array::c_style>;
using IndexArray = py::array_t<std::int64_t, py::array::c_style>;

/// (N, 3) or organized (H, W, 3) float32 points.
inline PointsView points_view(const FloatArray& points, const char* name = "points") {
  const auto nd = points.ndim();
  if (!((nd == 2 && points.shape(1) == 3) || (nd == 3 && points.shape(2) == 3)))
    throw InvalidArgument(std::string(name) + " must have shape (N, 3) or (H, W, 3)");
  PointsView view;
  view.data = points.data();
  if (nd == 2) {
    view.size = static_cast<std::size_t>(points.shape(0));
    view.width = view.size;
    view.height = 1;
  } else {
    view.height = static_cast<std::size_t>(points.shape(0));
    view.width = static_cast<std::size_t>(points.shape(1));
    view.size = view.width * view.height;
  }
  return view;
}

/// Optional uint8 colours with the same leading shape as the points.
inline ColorsView colors_view(const std::optional<ByteArray>& colors, const PointsView& points) {
  if (!colors) return {};
  if (colors->ndim() < 2 || colors->shape(colors->ndim() - 1) != 3 ||
      static_cast<std::size_t>(colors->size()) != 3 * points.size)
    throw InvalidArgument("colors must be uint8 with the same shape as points");
  return {colors->data(), points.size};
}

/// Optional int64 indices into points, each checked to lie in range.
inline Indices indices_from(const std::optional<IndexArray>& indices, const PointsView& points) {
  Indices out;
  if (!indices) return out;
  if (indices->ndim() != 1) throw InvalidArgument("indices must be one-dimensional");
  out.resize(static_cast<std::size_t>(indices->shape(0)));
  const std::int64_t* data = indices->data();
  for (std::size_t k = 0; k < out.size(); ++k) {
    if (data[k] < 0 || static_cast<std::size_t>(data[k]) >= points.size)
      throw InvalidArgument("indices must lie in [0, number of points)");
    out[k] = static_cast<int>(data[k]);
  }
  return out;
}

inline IndexArray to_array(const Indices& indices) {
  IndexArray out(static_cast<py::ssize_t>(indices.size()));
  std::int64_t* data = out.mutable_data();
  for (std::size_t k = 0; k < indices.size(); ++k) data[k] = indices[k];
  return out;
}

template <typename T>
py::array_t<T> to_array(const std::vector<T>& values, std::vector<py::ssize_t> shape) {
  py::array_t<T> out(shape);
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

inline py::list to_list(const std::vector<Indices>& sets) {
  py::list out;
  for (const Indices& s : sets) out.append(to_array(s));
  return out;
}

}  // namespace affordpcl::bindings
