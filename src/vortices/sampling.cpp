#include "vortices/sampling.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "core/error.hpp"

namespace gh::vortices {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Barycentric coordinates may come out slightly negative for points on a shared face; this much is
// accepted so that such points are not lost between two simplices (P1 is continuous, either one
// gives the same value).
constexpr double kBarycentricTolerance = 1e-12;

bool is_virtual_node(const Mask& is_virtual, Eigen::Index node) {
  return is_virtual.size() != 0 && is_virtual(node);
}

template <int N>
bool all_nodes_virtual(const Mask& is_virtual, const Eigen::Matrix<int, N, 1>& simplex) {
  if (is_virtual.size() == 0) return false;
  for (int k = 0; k < N; ++k)
    if (!is_virtual(simplex(k))) return false;
  return true;
}

void check_mesh(Eigen::Index n_points, const Eigen::Ref<const Eigen::MatrixXi>& cells, const Eigen::VectorXd& values,
                const Mask& is_virtual) {
  if (values.size() != n_points)
    throw InputError("vortex sampling: " + std::to_string(values.size()) + " nodal values for " +
                     std::to_string(n_points) + " nodes");
  if (is_virtual.size() != 0 && is_virtual.size() != n_points)
    throw InputError("vortex sampling: virtual flags for " + std::to_string(is_virtual.size()) + " of " +
                     std::to_string(n_points) + " nodes");
  if (cells.size() != 0 && (cells.minCoeff() < 0 || cells.maxCoeff() >= n_points))
    throw InputError("vortex sampling: a cell refers to a node that does not exist");
}

// Index range [lo, hi] of grid nodes with coordinate in [a, b] on a 1D grid origin + k·h, k < n.
std::pair<Eigen::Index, Eigen::Index> grid_range(double a, double b, double origin, double h, Eigen::Index n) {
  // The small slack admits nodes that lie on the simplex's bounding box up to rounding.
  const double lo = std::ceil((a - origin) / h - 1e-9);
  const double hi = std::floor((b - origin) / h + 1e-9);
  return {static_cast<Eigen::Index>(std::max(lo, 0.0)),
          static_cast<Eigen::Index>(std::min(hi, static_cast<double>(n - 1)))};
}

// Writes into `map` the linear interpolation of one simplex's nodal values at every grid point of the
// plane z = map.z (D = 3) or of the xy plane (D = 2) that the simplex contains. `xy_lo`/`xy_hi` bound
// the part of the simplex in that plane. Already assigned grid points are left alone.
template <int D>
void rasterise_simplex(const Eigen::Matrix<double, D, D + 1>& corners, const Eigen::Matrix<double, D + 1, 1>& nodal,
                       const Eigen::Matrix<double, D, D>& edges_inverse, const Eigen::Vector2d& xy_lo,
                       const Eigen::Vector2d& xy_hi, GridMap& map) {
  const GridSpec& g = map.grid;
  const auto [i_lo, i_hi] = grid_range(xy_lo.x(), xy_hi.x(), g.x0, g.spacing, g.nx);
  const auto [j_lo, j_hi] = grid_range(xy_lo.y(), xy_hi.y(), g.y0, g.spacing, g.ny);
  for (Eigen::Index j = j_lo; j <= j_hi; ++j)
    for (Eigen::Index i = i_lo; i <= i_hi; ++i) {
      if (!std::isnan(map.values(i, j))) continue;
      double q[D];
      q[0] = map.x(i) - corners(0, 0);
      q[1] = map.y(j) - corners(1, 0);
      if constexpr (D == 3) q[2] = map.z - corners(2, 0);
      // The barycentric coordinates and the interpolation as plain loops in a fixed order: Eigen's
      // small products and reductions follow the build's SIMD width (its last bits differed
      // between the portable and the -DGH_NATIVE=ON build).
      double lambda_sum = 0.0, lambda_min = 0.0, value = 0.0;
      for (int k = 0; k < D; ++k) {
        double l = 0.0;
        for (int m = 0; m < D; ++m) l += edges_inverse(k, m) * q[m];
        lambda_sum += l;
        lambda_min = k == 0 ? l : std::min(lambda_min, l);
        value += l * nodal(k + 1);
      }
      const double lambda0 = 1.0 - lambda_sum;
      if (lambda0 < -kBarycentricTolerance || lambda_min < -kBarycentricTolerance) continue;
      map.values(i, j) = lambda0 * nodal(0) + value;
    }
}

// Inverse of the simplex's edge matrix [p1−p0, …, pD−p0], or false for a degenerate (flat) simplex,
// which covers no area of a section that its neighbours do not already cover.
template <int D>
bool edge_matrix_inverse(const Eigen::Matrix<double, D, D + 1>& corners, Eigen::Matrix<double, D, D>& inverse) {
  Eigen::Matrix<double, D, D> edges;
  for (int k = 0; k < D; ++k) edges.col(k) = corners.col(k + 1) - corners.col(0);
  const double scale = (corners.rowwise().maxCoeff() - corners.rowwise().minCoeff()).maxCoeff();
  const double det = edges.determinant();
  if (!(std::abs(det) > 1e-12 * std::pow(scale, D))) return false;
  inverse = edges.inverse();
  return true;
}

}  // namespace

Eigen::Index GridMap::valid_count() const { return values.array().isFinite().count(); }

GridSpec grid_covering_true_nodes(const Eigen::MatrixXd& xy, const Mask& is_virtual, double spacing) {
  if (!(spacing > 0) || !std::isfinite(spacing)) throw InputError("vortex grid: spacing must be a positive number");
  if (xy.rows() < 2) throw InputError("vortex grid: points need x and y rows");
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (Eigen::Index n = 0; n < xy.cols(); ++n) {
    if (is_virtual_node(is_virtual, n)) continue;
    lo = lo.cwiseMin(xy.col(n).head<2>());
    hi = hi.cwiseMax(xy.col(n).head<2>());
  }
  if (!(lo.array() <= hi.array()).all()) throw InputError("vortex grid: the mesh has no true (non-virtual) node");
  const Eigen::Vector2d extent = hi - lo;
  const double cells_x = std::ceil(extent.x() / spacing - 1e-9), cells_y = std::ceil(extent.y() / spacing - 1e-9);
  if (cells_x * cells_y > 1e9) throw InputError("vortex grid: spacing too small for the specimen (over 10^9 points)");
  GridSpec g;
  g.x0 = lo.x();
  g.y0 = lo.y();
  g.spacing = spacing;
  g.nx = static_cast<Eigen::Index>(cells_x) + 1;
  g.ny = static_cast<Eigen::Index>(cells_y) + 1;
  return g;
}

std::pair<double, double> true_depth_range(const Eigen::Matrix3Xd& points, const Mask& is_virtual) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (Eigen::Index n = 0; n < points.cols(); ++n) {
    if (is_virtual_node(is_virtual, n)) continue;
    lo = std::min(lo, points(2, n));
    hi = std::max(hi, points(2, n));
  }
  if (!(lo <= hi)) throw InputError("vortex sections: the mesh has no true (non-virtual) node");
  return {lo, hi};
}

std::vector<double> paper_sections(double z_min, double z_max, double inset) { return even_sections(z_min, z_max, 3, inset); }

std::vector<double> even_sections(double z_min, double z_max, int n, double inset) {
  if (n < 1) throw InputError("vortex sections: the number of sections must be at least 1");
  if (!(inset >= 0)) throw InputError("vortex sections: the face inset must be ≥ 0");
  const double a = z_min + inset, b = z_max - inset;
  if (!(a <= b)) throw InputError("vortex sections: the face inset is larger than half the specimen depth");
  if (n == 1) return {0.5 * (a + b)};
  std::vector<double> z(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) z[static_cast<std::size_t>(k)] = a + (b - a) * k / (n - 1);
  return z;
}

std::vector<GridMap> sample_sections(const Eigen::Matrix3Xd& points, const Tets& tets, const Eigen::VectorXd& values,
                                     const Mask& is_virtual, const std::vector<double>& depths,
                                     const GridSpec& grid) {
  check_mesh(points.cols(), tets, values, is_virtual);
  std::vector<GridMap> maps(depths.size());
  for (std::size_t k = 0; k < depths.size(); ++k) {
    if (!std::isfinite(depths[k])) throw InputError("vortex sections: a section depth is not finite");
    maps[k].grid = grid;
    maps[k].z = depths[k];
    maps[k].values.setConstant(grid.nx, grid.ny, kNaN);
  }
  // Sections sorted by depth, so that each tetrahedron finds the ones it crosses by binary search.
  std::vector<std::size_t> order(depths.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return depths[a] < depths[b]; });
  std::vector<double> sorted(depths.size());
  for (std::size_t k = 0; k < order.size(); ++k) sorted[k] = depths[order[k]];

  for (Eigen::Index t = 0; t < tets.cols(); ++t) {
    const Eigen::Matrix<int, 4, 1> tet = tets.col(t);
    if (all_nodes_virtual<4>(is_virtual, tet)) continue;
    Eigen::Matrix<double, 3, 4> corners;
    Eigen::Matrix<double, 4, 1> nodal;
    for (int k = 0; k < 4; ++k) {
      corners.col(k) = points.col(tet(k));
      nodal(k) = values(tet(k));
    }
    const double z_lo = corners.row(2).minCoeff(), z_hi = corners.row(2).maxCoeff();
    auto first = std::lower_bound(sorted.begin(), sorted.end(), z_lo);
    if (first == sorted.end() || *first > z_hi) continue;
    Eigen::Matrix3d inverse;
    if (!edge_matrix_inverse<3>(corners, inverse)) continue;
    for (auto it = first; it != sorted.end() && *it <= z_hi; ++it) {
      const double c = *it;
      // Bounding box of the cross-section polygon: the corners on the plane and the points where the
      // edges cross it.
      Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
      for (int a = 0; a < 4; ++a) {
        const double za = corners(2, a) - c;
        if (za == 0) {
          lo = lo.cwiseMin(corners.col(a).head<2>());
          hi = hi.cwiseMax(corners.col(a).head<2>());
        }
        for (int b = a + 1; b < 4; ++b) {
          const double zb = corners(2, b) - c;
          if ((za < 0 && zb > 0) || (za > 0 && zb < 0)) {
            const Eigen::Vector2d p =
                corners.col(a).head<2>() + (za / (za - zb)) * (corners.col(b) - corners.col(a)).head<2>();
            lo = lo.cwiseMin(p);
            hi = hi.cwiseMax(p);
          }
        }
      }
      GridMap& map = maps[order[static_cast<std::size_t>(it - sorted.begin())]];
      rasterise_simplex<3>(corners, nodal, inverse, lo, hi, map);
    }
  }
  return maps;
}

GridMap sample_plane(const Eigen::Matrix2Xd& points, const Triangles& triangles, const Eigen::VectorXd& values,
                     const Mask& is_virtual, const GridSpec& grid) {
  check_mesh(points.cols(), triangles, values, is_virtual);
  GridMap map;
  map.grid = grid;
  map.z = 0;
  map.values.setConstant(grid.nx, grid.ny, kNaN);
  for (Eigen::Index t = 0; t < triangles.cols(); ++t) {
    const Eigen::Matrix<int, 3, 1> tri = triangles.col(t);
    if (all_nodes_virtual<3>(is_virtual, tri)) continue;
    Eigen::Matrix<double, 2, 3> corners;
    Eigen::Matrix<double, 3, 1> nodal;
    for (int k = 0; k < 3; ++k) {
      corners.col(k) = points.col(tri(k));
      nodal(k) = values(tri(k));
    }
    Eigen::Matrix2d inverse;
    if (!edge_matrix_inverse<2>(corners, inverse)) continue;
    rasterise_simplex<2>(corners, nodal, inverse, corners.rowwise().minCoeff(), corners.rowwise().maxCoeff(), map);
  }
  return map;
}

double median_nearest_true_neighbour(const Eigen::MatrixXd& points, const Eigen::MatrixXi& cells,
                                     const Mask& is_virtual) {
  if (cells.size() != 0 && (cells.minCoeff() < 0 || cells.maxCoeff() >= points.cols()))
    throw InputError("vortex grid: a cell refers to a node that does not exist");
  Eigen::VectorXd nearest = Eigen::VectorXd::Constant(points.cols(), std::numeric_limits<double>::infinity());
  for (Eigen::Index c = 0; c < cells.cols(); ++c)
    for (Eigen::Index a = 0; a < cells.rows(); ++a)
      for (Eigen::Index b = a + 1; b < cells.rows(); ++b) {
        const int na = cells(a, c), nb = cells(b, c);
        if (is_virtual_node(is_virtual, na) || is_virtual_node(is_virtual, nb)) continue;
        const double d = (points.col(na) - points.col(nb)).norm();
        if (d <= 0) continue;  // duplicate nodes say nothing about the grain size
        nearest(na) = std::min(nearest(na), d);
        nearest(nb) = std::min(nearest(nb), d);
      }
  std::vector<double> finite;
  for (Eigen::Index n = 0; n < nearest.size(); ++n)
    if (std::isfinite(nearest(n))) finite.push_back(nearest(n));
  if (finite.empty()) throw InputError("vortex grid: no mesh edge joins two true nodes");
  auto mid = finite.begin() + static_cast<std::ptrdiff_t>(finite.size() / 2);
  std::nth_element(finite.begin(), mid, finite.end());
  return *mid;
}

}  // namespace gh::vortices
