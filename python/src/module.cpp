// grainhodge._core: the compiled half of the Python module (docs/python.md). The library's errors
// become Python exceptions with the CLI's messages; the conversions of arrays are in bind.hpp.
#include <omp.h>

#include <cmath>

#include "bind.hpp"
#include "core/error.hpp"

namespace gh::python {

Eigen::MatrixXd matrix_from_rows(const py::handle& array, int d, const std::string& what, Eigen::Index n) {
  py::array a = py::array::ensure(array);
  if (!a || !(a.dtype().kind() == 'f' || a.dtype().kind() == 'i' || a.dtype().kind() == 'u'))
    throw InputError(what + ": expected an array of numbers");
  const py::array_t<double, py::array::c_style | py::array::forcecast> c(a);
  if (c.ndim() != 2 || c.shape(1) != d)
    throw InputError(what + ": expected an array of shape (N, " + std::to_string(d) + "), got " +
                     std::string(py::str(a.attr("shape"))));
  if (n >= 0 && c.shape(0) != n)
    throw InputError(what + ": expected " + std::to_string(n) + " rows, got " + std::to_string(c.shape(0)));
  Eigen::MatrixXd m(d, c.shape(0));
  const auto r = c.unchecked<2>();
  for (py::ssize_t j = 0; j < c.shape(0); ++j)
    for (int i = 0; i < d; ++i) {
      const double v = r(j, i);
      if (!std::isfinite(v)) throw InputError(what + ": row " + std::to_string(j) + " holds " + (std::isnan(v) ? "NaN" : "Inf"));
      m(i, j) = v;
    }
  return m;
}

Eigen::VectorXd vector_from(const py::handle& array, const std::string& what, Eigen::Index n) {
  py::array a = py::array::ensure(array);
  if (!a || !(a.dtype().kind() == 'f' || a.dtype().kind() == 'i' || a.dtype().kind() == 'u'))
    throw InputError(what + ": expected an array of numbers");
  const py::array_t<double, py::array::c_style | py::array::forcecast> c(a);
  if (c.ndim() != 1) throw InputError(what + ": expected a one-dimensional array, got " + std::to_string(c.ndim()) + " dimensions");
  if (n >= 0 && c.shape(0) != n)
    throw InputError(what + ": expected " + std::to_string(n) + " values, got " + std::to_string(c.shape(0)));
  Eigen::VectorXd v(c.shape(0));
  const auto r = c.unchecked<1>();
  for (py::ssize_t j = 0; j < c.shape(0); ++j) {
    if (!std::isfinite(r(j))) throw InputError(what + ": value " + std::to_string(j) + " is " + (std::isnan(r(j)) ? "NaN" : "Inf"));
    v(j) = r(j);
  }
  return v;
}

}  // namespace gh::python

PYBIND11_MODULE(_core, m) {
  namespace py = pybind11;
  m.doc() = "grainhodge's C++ library (DEM, compression tests, HHD, vortices); use the package grainhodge";
  m.attr("__version__") = GH_VERSION;
  // The CLI's exit codes as exception types (core/error.hpp). pybind11 tries the translators from
  // the last registered, so the derived Stopped comes after RuntimeFailure.
  py::register_exception<gh::InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<gh::OutputError>(m, "OutputError", PyExc_OSError);
  py::register_exception<gh::RuntimeFailure>(m, "RuntimeFailure", PyExc_RuntimeError);
  py::register_exception<gh::Stopped>(m, "Stopped", PyExc_KeyboardInterrupt);
  m.def("set_threads", [](int n) {
    if (n < 1) throw gh::InputError("threads must be at least 1, not " + std::to_string(n));
    omp_set_num_threads(n);
  }, py::arg("n"), "OpenMP threads of every later call that does not name its own (the CLI's --threads)");
  m.def("threads", [] { return omp_get_max_threads(); }, "OpenMP threads a call uses by default");
  gh::python::register_engine(m);
  gh::python::register_compression(m);
  gh::python::register_hhd(m);
}
