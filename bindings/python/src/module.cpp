// The extension module `sightline._sightline`; the package `sightline` re-exports it.
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "sightline/types.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_sightline, m) {
  m.doc() =
      "Sightline's compiled core: backend registry and kernels (use the package 'sightline').";
  m.attr("__version__") = SIGHTLINE_VERSION;

  // sightline::Error means a bad argument (its message names it), hence a ValueError. The
  // availability error derives from both Error and RuntimeError, so `except sightline.Error`
  // catches everything the library raises.
  static py::exception<sightline::Error> error(m, "Error", PyExc_ValueError);
  error.attr("__doc__") =
      "A bad argument to Sightline (a ValueError); the message names the argument and the value.";
  static py::exception<sightline::python::BackendUnavailable> unavailable(
      m, "BackendUnavailableError", py::make_tuple(error, py::handle(PyExc_RuntimeError)));
  unavailable.attr("__doc__") =
      "A requested backend (or the OpenCL device) is not available on this machine, or the "
      "environment (SIGHTLINE_SIMD_TARGET) configures it wrongly. A sightline.Error and a "
      "RuntimeError.";
  // Translators run newest first; the two C++ types are unrelated, so the order does not matter.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const sightline::python::BackendUnavailable& e) {
      unavailable(e.what());
    } catch (const sightline::Error& e) {
      error(e.what());
    }
  });

  sightline::python::bind_backend(m);
  sightline::python::bind_harris(m);
  sightline::python::bind_tracking(m);
  sightline::python::bind_geometry(m);
  sightline::python::bind_mapping(m);
  sightline::python::bind_guidance(m);
  sightline::python::bind_sim(m);
  sightline::python::bind_replay(m);
  sightline::python::bind_pipeline(m);
  sightline::python::bind_cli(m);
}
