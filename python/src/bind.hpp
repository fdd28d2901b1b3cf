#pragma once
// Helpers shared by the binding's files: numpy arrays from and to the library's Eigen matrices.
//
// The library stores a set of d-vectors as a d × N column-major matrix (x, y, z of one item next
// to each other), which is exactly the memory of a C-ordered N × d numpy array: views need no copy.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>

#include "core/geometry.hpp"
#include "dem/engine.hpp"

namespace gh::python {

namespace py = pybind11;

// A view (no copy) of the d × N matrix `m` as an N × d array whose memory stays alive as long as
// `owner` (the Python object that holds `m`) does. Read-only unless `writeable`.
inline py::array rows_view(const Eigen::MatrixXd& m, py::handle owner, bool writeable = false) {
  const auto d = static_cast<py::ssize_t>(m.rows());
  py::array a(py::dtype::of<double>(), {static_cast<py::ssize_t>(m.cols()), d},
              {d * static_cast<py::ssize_t>(sizeof(double)), static_cast<py::ssize_t>(sizeof(double))}, m.data(), owner);
  if (!writeable) a.attr("setflags")(py::arg("write") = false);
  return a;
}
inline py::array rows_view(const Vec3Array& m, py::handle owner, bool writeable = false) {
  py::array a(py::dtype::of<double>(), {static_cast<py::ssize_t>(m.cols()), py::ssize_t{3}},
              {3 * static_cast<py::ssize_t>(sizeof(double)), static_cast<py::ssize_t>(sizeof(double))}, m.data(), owner);
  if (!writeable) a.attr("setflags")(py::arg("write") = false);
  return a;
}
// A view of a vector (N) or of any contiguous array of scalars; read-only unless `writeable`.
template <class T>
py::array vector_view(const T* data, Eigen::Index n, py::handle owner, bool writeable = false) {
  py::array a(py::dtype::of<T>(), {static_cast<py::ssize_t>(n)}, {static_cast<py::ssize_t>(sizeof(T))}, data, owner);
  if (!writeable) a.attr("setflags")(py::arg("write") = false);
  return a;
}

// Copies of library matrices (d × N → N × d), for values computed on demand.
template <class Derived>
py::array_t<typename Derived::Scalar> rows_copy(const Eigen::DenseBase<Derived>& m) {
  using T = typename Derived::Scalar;
  py::array_t<T> a({static_cast<py::ssize_t>(m.cols()), static_cast<py::ssize_t>(m.rows())});
  auto w = a.template mutable_unchecked<2>();
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) w(j, i) = m(i, j);
  return a;
}
template <class Derived>
py::array_t<typename Derived::Scalar> vector_copy(const Eigen::DenseBase<Derived>& v) {
  using T = typename Derived::Scalar;
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  auto w = a.template mutable_unchecked<1>();
  for (Eigen::Index i = 0; i < v.size(); ++i) w(i) = v(i);
  return a;
}

// An N × d array of finite numbers as a d × N matrix (a copy). InputError naming `what` for another
// shape, a non-numeric dtype, NaN or Inf. `n` ≥ 0: the row count it must have.
Eigen::MatrixXd matrix_from_rows(const py::handle& array, int d, const std::string& what, Eigen::Index n = -1);
// An array of N finite numbers (`n` ≥ 0: exactly n).
Eigen::VectorXd vector_from(const py::handle& array, const std::string& what, Eigen::Index n = -1);

// The engine inside a running CompressionTest, seen from Python (engine.cpp: read-only views).
// `keep` owns what holds the engine, so views stay valid after the test object is closed.
struct EngineState {
  std::shared_ptr<const void> keep;
  const gh::dem::Engine* engine;
};

void register_engine(py::module_& m);
void register_compression(py::module_& m);
void register_hhd(py::module_& m);

}  // namespace gh::python
