#pragma once
// Test fixtures for the vortex stage: Delaunay meshes of random point clouds (built with CGAL here,
// independently of the library under test) and planted Gaussian stream functions.
//
// CGAL's exact predicates fall back to GMP unless told otherwise; the tests do not link GMP, so
// CGAL's own multiprecision types are used instead.
#ifndef CGAL_USE_GMP
#define CGAL_NO_GMP 1
#endif
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <Eigen/Core>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "vortices/sampling.hpp"

namespace planted {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

// n uniform random points in the box [lo, hi] plus its corners (so that the convex hull, and hence
// the mesh, is exactly the box).
inline Eigen::MatrixXd random_cloud(int dim, int n, unsigned seed, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int corners = 1 << dim;
  Eigen::MatrixXd p(dim, n + corners);
  for (int c = 0; c < corners; ++c)
    for (int a = 0; a < dim; ++a) p(a, c) = ((c >> a) & 1) != 0 ? hi(a) : lo(a);
  for (int k = 0; k < n; ++k)
    for (int a = 0; a < dim; ++a) p(a, corners + k) = lo(a) + (hi(a) - lo(a)) * u(rng);
  return p;
}

inline gh::vortices::Triangles delaunay_2d(const Eigen::Matrix2Xd& points) {
  using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;
  using Tds = CGAL::Triangulation_data_structure_2<Vb>;
  using Dt = CGAL::Delaunay_triangulation_2<Kernel, Tds>;
  std::vector<std::pair<Kernel::Point_2, int>> input;
  for (int i = 0; i < points.cols(); ++i) input.emplace_back(Kernel::Point_2(points(0, i), points(1, i)), i);
  Dt dt(input.begin(), input.end());
  gh::vortices::Triangles tris(3, static_cast<Eigen::Index>(dt.number_of_faces()));
  Eigen::Index t = 0;
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f, ++t)
    for (int k = 0; k < 3; ++k) tris(k, t) = f->vertex(k)->info();
  return tris;
}

inline gh::vortices::Tets delaunay_3d(const Eigen::Matrix3Xd& points) {
  using Vb = CGAL::Triangulation_vertex_base_with_info_3<int, Kernel>;
  using Tds = CGAL::Triangulation_data_structure_3<Vb>;
  using Dt = CGAL::Delaunay_triangulation_3<Kernel, Tds>;
  std::vector<std::pair<Kernel::Point_3, int>> input;
  for (int i = 0; i < points.cols(); ++i)
    input.emplace_back(Kernel::Point_3(points(0, i), points(1, i), points(2, i)), i);
  Dt dt(input.begin(), input.end());
  gh::vortices::Tets tets(4, static_cast<Eigen::Index>(dt.number_of_finite_cells()));
  Eigen::Index t = 0;
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c, ++t)
    for (int k = 0; k < 4; ++k) tets(k, t) = c->vertex(k)->info();
  return tets;
}

// ψ = sign · amplitude · exp(−|x − centre|² / (2 σ²)): a positive sign makes a maximum.
struct GaussianVortex {
  Eigen::Vector2d centre;
  double sign = 1;
  double amplitude = 1;
  double sigma = 0.1;
  double operator()(const Eigen::Vector2d& x) const {
    return sign * amplitude * std::exp(-(x - centre).squaredNorm() / (2 * sigma * sigma));
  }
};

inline double stream_function(const std::vector<GaussianVortex>& vortices, const Eigen::Vector2d& x) {
  double psi = 0;
  for (const auto& v : vortices) psi += v(x);
  return psi;
}

}  // namespace planted
