// The native half of the Python package sfd: thin functions over the C++
// library. The Python half (sfd/*.py) checks every argument, so these trust
// shapes and dtypes; sfd::Error (any bad value the library finds) arrives in
// Python as ValueError with the library's message.

#include <stdexcept>

#include <nanobind/nanobind.h>

#include "bindings.hpp"
#include "sfd/error.hpp"

NB_MODULE(_sfd, m) {
  namespace nb = nanobind;
  m.doc() = "Native part of sfd; use the package sfd, which checks arguments first.";
  m.attr("__version__") = SFD_VERSION;  // the CMake project's version, which pyproject.toml repeats
  nb::register_exception_translator([](const std::exception_ptr& p, void*) {
    try {
      std::rethrow_exception(p);
    } catch (const sfd::Error& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  sfd::python::bind_analysis(m);
  sfd::python::bind_simulation(m);
  sfd::python::bind_design(m);
}
