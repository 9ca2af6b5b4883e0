// SPDX-License-Identifier: MIT
#pragma once
// What the binding files share: the ndarray aliases and the conversions between NumPy
// arrays and the library's Eigen types. Array shapes and dtypes are checked in the
// Python layer (python/pggpm/_arrays.py) before they get here; these helpers check
// sizes again, so a direct call into pggpm._core with a wrong shape raises ValueError
// too, never reads out of bounds.

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

// NumPy's C API, imported once by module.cpp (PGGPM_NUMPY_IMPORT) for every file.
#define PY_ARRAY_UNIQUE_SYMBOL pggpm_numpy_api
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#ifndef PGGPM_NUMPY_IMPORT
#define NO_IMPORT_ARRAY
#endif
#include <numpy/arrayobject.h>

#include <Eigen/Core>
#include <cstddef>
#include <cstring>
#include <string>
#include <type_traits>

namespace pggpm::python {

namespace nb = nanobind;

/// A read-only C-contiguous float64 array of any shape, converted by nanobind if needed.
using InF64 = nb::ndarray<const double, nb::c_contig, nb::device::cpu>;
/// The same for float32 (observations for a policy).
using InF32 = nb::ndarray<const float, nb::c_contig, nb::device::cpu>;

/// A new, uninitialised NumPy array of T (float, double or bool) and its data, made with
/// NumPy's C API: about 0.1 µs, against about 1 µs for an nb::ndarray exported to NumPy,
/// which matters for an environment step of 0.1 µs.
template <class T>
struct NewArray {
  nb::object array;
  T* data;
};

template <class T>
constexpr int numpy_type() {
  static_assert(std::is_same_v<T, float> || std::is_same_v<T, double> || std::is_same_v<T, bool>,
                "float, double or bool");
  if constexpr (std::is_same_v<T, float>) return NPY_FLOAT32;
  if constexpr (std::is_same_v<T, double>) return NPY_FLOAT64;
  return NPY_BOOL;
}

template <class T>
NewArray<T> new_array(std::initializer_list<std::size_t> shape) {
  npy_intp dims[4];
  int nd = 0;
  for (std::size_t s : shape) dims[nd++] = static_cast<npy_intp>(s);
  PyObject* a = PyArray_SimpleNew(nd, dims, numpy_type<T>());
  if (a == nullptr) throw nb::python_error();
  return {nb::steal(a), static_cast<T*>(PyArray_DATA(reinterpret_cast<PyArrayObject*>(a)))};
}

/// Raises ValueError (through pggpm::Error's translator) unless `ok`.
[[noreturn]] inline void value_error(const std::string& message) { throw nb::value_error(message.c_str()); }

inline void expect_size(std::size_t got, std::size_t want, const char* what) {
  if (got != want)
    value_error(std::string(what) + ": expected " + std::to_string(want) + " values, got " + std::to_string(got));
}

/// The rows of a C-contiguous (n, d) array as the columns of a d × n Eigen matrix (no copy).
inline Eigen::Map<const Eigen::MatrixXd> columns(const InF64& a, std::size_t d, const char* what) {
  std::size_t n = 1;
  if (a.ndim() == 2) {
    n = a.shape(0);
    expect_size(a.shape(1), d, what);
  } else if (a.ndim() == 1) {
    expect_size(a.shape(0), d, what);
  } else {
    value_error(std::string(what) + ": expected a 1- or 2-dimensional array, got " + std::to_string(a.ndim()) +
                " dimensions");
  }
  return Eigen::Map<const Eigen::MatrixXd>(a.data(), static_cast<Eigen::Index>(d), static_cast<Eigen::Index>(n));
}

void bind_envs(nb::module_& m);
void bind_vector_envs(nb::module_& m);
void bind_gp(nb::module_& m);
void bind_transition_reward_gp(nb::module_& m);
void bind_policy(nb::module_& m);
void bind_train(nb::module_& m);  // train.cpp

}  // namespace pggpm::python
