#include "mesh/simplex_mesh.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "core/error.hpp"

namespace gh::mesh {

double cell_volume(const SimplexMesh& mesh, Eigen::Index t) {
  const int d = mesh.dim;
  Eigen::Matrix3d e = Eigen::Matrix3d::Identity();
  for (int k = 0; k < d; ++k)
    e.col(k).head(d) = mesh.points.col(mesh.cells(k + 1, t)) - mesh.points.col(mesh.cells(0, t));
  return d == 3 ? e.determinant() / 6.0 : e.topLeftCorner<2, 2>().determinant() / 2.0;
}

double cell_quality(const SimplexMesh& mesh, Eigen::Index t) {
  const int d = mesh.dim;
  double sum_sq = 0;
  int edges = 0;
  for (int a = 0; a <= d; ++a)
    for (int b = a + 1; b <= d; ++b, ++edges)
      sum_sq += (mesh.points.col(mesh.cells(a, t)) - mesh.points.col(mesh.cells(b, t))).squaredNorm();
  const double rms_sq = sum_sq / edges;
  const double v = cell_volume(mesh, t);
  if (rms_sq <= 0) return 0;
  return d == 3 ? 6.0 * std::sqrt(2.0) * v / std::pow(rms_sq, 1.5) : 4.0 * std::sqrt(3.0) * v / (3.0 * rms_sq);
}

Eigen::MatrixXi boundary_facets(const SimplexMesh& mesh) {
  const int d = mesh.dim;
  Eigen::Index count = 0;
  for (Eigen::Index t = 0; t < mesh.cell_count(); ++t)
    for (int k = 0; k <= d; ++k) count += mesh.neighbours(k, t) < 0;
  Eigen::MatrixXi facets(d, count);
  Eigen::Index f = 0;
  for (Eigen::Index t = 0; t < mesh.cell_count(); ++t)
    for (int k = 0; k <= d; ++k) {
      if (mesh.neighbours(k, t) >= 0) continue;
      // Take the remaining nodes in order and swap two of them if the opposite node (inside the
      // mesh) lies on the positive side of the facet's normal.
      int idx[3];
      int m = 0;
      for (int j = 0; j <= d; ++j)
        if (j != k) idx[m++] = mesh.cells(j, t);
      Eigen::Vector3d normal = Eigen::Vector3d::Zero(), apex = Eigen::Vector3d::Zero(), base = Eigen::Vector3d::Zero();
      base.head(d) = mesh.points.col(idx[0]);
      apex.head(d) = mesh.points.col(mesh.cells(k, t));
      if (d == 3) {
        Eigen::Vector3d p1 = mesh.points.col(idx[1]), p2 = mesh.points.col(idx[2]);
        normal = (p1 - base).cross(p2 - base);
      } else {
        const Eigen::Vector2d e = mesh.points.col(idx[1]) - mesh.points.col(idx[0]);
        normal << e.y(), -e.x(), 0.0;  // edge direction turned clockwise
      }
      if (normal.dot(apex - base) > 0) std::swap(idx[0], idx[1]);
      for (int j = 0; j < d; ++j) facets(j, f) = idx[j];
      ++f;
    }
  return facets;
}

void mark_boundary_nodes(SimplexMesh& mesh) {
  const int d = mesh.dim;
  mesh.is_boundary.setOnes(mesh.node_count());
  // A node is interior iff it lies in some cell and on no boundary facet.
  Mask in_cell = Mask::Zero(mesh.node_count());
  for (Eigen::Index t = 0; t < mesh.cell_count(); ++t)
    for (int k = 0; k <= d; ++k) in_cell(mesh.cells(k, t)) = 1;
  for (Eigen::Index i = 0; i < mesh.node_count(); ++i) mesh.is_boundary(i) = in_cell(i) ? 0 : 1;
  for (Eigen::Index t = 0; t < mesh.cell_count(); ++t)
    for (int k = 0; k <= d; ++k)
      if (mesh.neighbours(k, t) < 0)
        for (int j = 0; j <= d; ++j)
          if (j != k) mesh.is_boundary(mesh.cells(j, t)) = 1;
}

CellPatterns cell_patterns(const SimplexMesh& mesh) {
  CellPatterns p;
  if (mesh.cell_pattern.size() == 0) return p;
  if (mesh.first_patterned_cell + mesh.cell_pattern.size() != mesh.cell_count())
    throw RuntimeFailure("mesh: the cell patterns do not cover the cells from first_patterned_cell to the end");
  for (Eigen::Index i = 0; i < mesh.cell_pattern.size(); ++i) {
    const std::size_t id = mesh.cell_pattern(i);
    if (id >= p.count.size()) {
      p.count.resize(id + 1, 0);
      p.first_cell.resize(id + 1, -1);
    }
    if (p.count[id]++ == 0) p.first_cell[id] = mesh.first_patterned_cell + i;
  }
  return p;
}

}  // namespace gh::mesh
