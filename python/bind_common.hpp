// Shared by the binding files of ripsnav._ripsnav: conversions between numpy arrays and the
// library's points, and the registration functions of each part.
#pragma once
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <span>
#include <string>
#include <vector>

#include "geometry/types.hpp"
#include "maps/input_error.hpp"

namespace ripsnav::py_bind {

namespace py = pybind11;

using F64 = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A float64 array of `shape` over a copy of `data`, marked read-only.
inline py::array readonly_array(std::span<const double> data, std::vector<py::ssize_t> shape) {
  py::array_t<double> a(shape);
  std::copy(data.begin(), data.end(), a.mutable_data());
  a.attr("flags").attr("writeable") = false;
  return a;
}
inline py::array readonly_ints(std::span<const int> data, std::vector<py::ssize_t> shape) {
  py::array_t<std::int64_t> a(shape);
  std::copy(data.begin(), data.end(), a.mutable_data());
  a.attr("flags").attr("writeable") = false;
  return a;
}

// Points from a (N, D) array (or nested lists); InputError naming `what` for a wrong shape or a
// non-finite coordinate.
template <int D>
std::vector<Vec<D>> points_of(const py::handle& obj, const std::string& what) {
  F64 a = F64::ensure(obj);
  if (!a || a.ndim() != 2 || a.shape(1) != D)
    throw InputError(what, "expected an array of shape (N, " + std::to_string(D) + ")");
  std::vector<Vec<D>> out(static_cast<std::size_t>(a.shape(0)));
  const double* p = a.data();
  for (std::size_t i = 0; i < out.size(); ++i)
    for (int d = 0; d < D; ++d) {
      const double v = p[i * D + d];
      if (!std::isfinite(v))
        throw InputError(what, "row " + std::to_string(i) + ": expected finite coordinates");
      out[i][d] = v;
    }
  return out;
}

// One point of D coordinates; InputError naming `what`.
template <int D>
Vec<D> point_of(const py::handle& obj, const std::string& what) {
  F64 a = F64::ensure(obj);
  if (!a || a.ndim() != 1 || a.shape(0) != D)
    throw InputError(what, "expected " + std::to_string(D) + " coordinates");
  Vec<D> p;
  for (int d = 0; d < D; ++d) {
    p[d] = a.data()[d];
    if (!std::isfinite(p[d])) throw InputError(what, "expected finite coordinates");
  }
  return p;
}

// The number of columns of a 2D array-like (0 when it is not one).
inline int columns_of(const py::handle& obj) {
  F64 a = F64::ensure(obj);
  if (!a || a.ndim() != 2) return 0;
  return static_cast<int>(a.shape(1));
}

void bind_scenario(py::module_& m);
void bind_world(py::module_& m);
void bind_mission(py::module_& m);
void bind_tools(py::module_& m);

}  // namespace ripsnav::py_bind
