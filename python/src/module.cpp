// SPDX-License-Identifier: MIT
// pggpm._core: the compiled part of the Python package (python/pggpm/). Library errors
// (pggpm::Error, raised by PGGPM_ENSURE for bad input) arrive in Python as ValueError
// with the library's message.

#define PGGPM_NUMPY_IMPORT
#include "common.hpp"
#include "pggpm/core/assert.hpp"
#include "pggpm/version.hpp"

NB_MODULE(_core, m) {
  namespace nb = nanobind;
  m.doc() = "pggpm's C++ core: environments, the sparse online GP, frozen policies, the experiment";
  m.attr("__version__") = pggpm::version_string();
  if (_import_array() < 0) throw nb::python_error();
  nb::register_exception_translator([](const std::exception_ptr& p, void*) {
    try {
      std::rethrow_exception(p);
    } catch (const pggpm::Error& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  pggpm::python::bind_envs(m);
  pggpm::python::bind_vector_envs(m);
  pggpm::python::bind_gp(m);
  pggpm::python::bind_transition_reward_gp(m);
  pggpm::python::bind_policy(m);
  pggpm::python::bind_train(m);
}
