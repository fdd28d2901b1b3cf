#include "mesh/triangulate.hpp"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_2.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <chrono>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "core/error.hpp"

namespace gh::mesh {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

// Vertices carry their node index, cells their position in the exported array.
using Dt3 = CGAL::Delaunay_triangulation_3<
    K, CGAL::Triangulation_data_structure_3<
           CGAL::Triangulation_vertex_base_with_info_3<int, K>,
           CGAL::Triangulation_cell_base_with_info_3<int, K, CGAL::Delaunay_triangulation_cell_base_3<K>>>>;
using Rt3 = CGAL::Regular_triangulation_3<
    K, CGAL::Triangulation_data_structure_3<
           CGAL::Triangulation_vertex_base_with_info_3<int, K, CGAL::Regular_triangulation_vertex_base_3<K>>,
           CGAL::Triangulation_cell_base_with_info_3<int, K, CGAL::Regular_triangulation_cell_base_3<K>>>>;
using Dt2 = CGAL::Delaunay_triangulation_2<
    K, CGAL::Triangulation_data_structure_2<CGAL::Triangulation_vertex_base_with_info_2<int, K>,
                                            CGAL::Triangulation_face_base_with_info_2<int, K>>>;
using Rt2 = CGAL::Regular_triangulation_2<
    K, CGAL::Triangulation_data_structure_2<
           CGAL::Triangulation_vertex_base_with_info_2<int, K, CGAL::Regular_triangulation_vertex_base_2<K>>,
           CGAL::Triangulation_face_base_with_info_2<int, K, CGAL::Regular_triangulation_face_base_2<K>>>>;

template <class Tr>
constexpr bool is_regular = std::is_same_v<Tr, Rt3> || std::is_same_v<Tr, Rt2>;

template <class Tr, int D>
auto make_point(const Eigen::MatrixXd& p, const Eigen::VectorXd& r, Eigen::Index i) {
  if constexpr (D == 3) {
    const typename K::Point_3 q(p(0, i), p(1, i), p(2, i));
    if constexpr (is_regular<Tr>) return typename K::Weighted_point_3(q, r(i) * r(i));
    else return q;
  } else {
    const typename K::Point_2 q(p(0, i), p(1, i));
    if constexpr (is_regular<Tr>) return typename K::Weighted_point_2(q, r(i) * r(i));
    else return q;
  }
}

[[noreturn]] void duplicate_error(Eigen::Index a, Eigen::Index b, double distance) {
  if (a > b) std::swap(a, b);
  throw InputError("duplicate points: node " + std::to_string(a) + " and node " + std::to_string(b) +
                   " (0-based input rows) are " + std::to_string(distance) + " m apart");
}

// Cells (3D) / faces (2D) are exported in CGAL's iteration order; handle → index through the info.
template <class Tr, int D>
SimplexMesh build(const Eigen::MatrixXd& points, const Eigen::VectorXd& radii, double tolerance,
                  Eigen::Index& hidden) {
  const Eigen::Index n = points.cols();
  std::vector<std::pair<decltype(make_point<Tr, D>(points, radii, 0)), int>> input;
  input.reserve(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) input.emplace_back(make_point<Tr, D>(points, radii, i), static_cast<int>(i));
  Tr tr;
  tr.insert(input.begin(), input.end());  // spatially sorted insertion
  if (tr.dimension() < D)
    throw InputError(D == 3 ? "all points lie on one plane (need 4 non-coplanar points for a 3D mesh)"
                            : "all points lie on one line (need 3 non-collinear points for a 2D mesh)");

  SimplexMesh mesh;
  mesh.dim = D;
  mesh.points = points;
  mesh.host_cell = Eigen::VectorXi::Constant(n, -1);
  std::vector<std::uint8_t> is_vertex(static_cast<std::size_t>(n), 0);
  for (auto v = tr.finite_vertices_begin(); v != tr.finite_vertices_end(); ++v) is_vertex[static_cast<std::size_t>(v->info())] = 1;

  Eigen::Index ncells = 0;
  if constexpr (D == 3) {
    for (auto c = tr.finite_cells_begin(); c != tr.finite_cells_end(); ++c) c->info() = static_cast<int>(ncells++);
  } else {
    for (auto f = tr.finite_faces_begin(); f != tr.finite_faces_end(); ++f) f->info() = static_cast<int>(ncells++);
  }
  mesh.cells.resize(D + 1, ncells);
  mesh.neighbours.resize(D + 1, ncells);
  auto export_cell = [&](auto c) {
    const int t = c->info();
    for (int k = 0; k <= D; ++k) {
      mesh.cells(k, t) = c->vertex(k)->info();
      mesh.neighbours(k, t) = tr.is_infinite(c->neighbor(k)) ? -1 : c->neighbor(k)->info();
    }
  };
  if constexpr (D == 3) {
    for (auto c = tr.finite_cells_begin(); c != tr.finite_cells_end(); ++c) export_cell(c);
  } else {
    for (auto f = tr.finite_faces_begin(); f != tr.finite_faces_end(); ++f) export_cell(f);
  }

  // Near duplicates among vertices: a nearest neighbour is always joined by a Delaunay edge (for
  // the regular triangulation this check covers its edges, and hidden nodes are checked below).
  // Every finite edge lies in a finite cell, so the cells' edges are checked (an edge once per cell
  // that holds it) rather than through CGAL's edge iterator, which circulates around each edge to
  // visit it once (≈30 % of the meshing time at 5·10⁴ nodes).
  const double diag = (points.rowwise().maxCoeff() - points.rowwise().minCoeff()).norm();
  const double min_distance = tolerance * diag;
  for (Eigen::Index t = 0; t < ncells; ++t)
    for (int a = 0; a < D; ++a)
      for (int b = a + 1; b <= D; ++b) {
        const int i = mesh.cells(a, t), j = mesh.cells(b, t);
        const double dist = (points.col(i) - points.col(j)).norm();
        if (dist <= min_distance) duplicate_error(i, j, dist);
      }
  // Nodes that are not vertices: an exact duplicate (Delaunay merges it) or a hidden weighted point.
  hidden = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (is_vertex[static_cast<std::size_t>(i)]) continue;
    const auto q = input[static_cast<std::size_t>(i)].first;
    auto c = tr.locate(q);
    for (int k = 0; k <= D; ++k) {
      if (tr.is_infinite(c->vertex(k))) continue;
      const int j = c->vertex(k)->info();
      const double dist = (points.col(i) - points.col(j)).norm();
      if (dist <= min_distance) duplicate_error(i, j, dist);
    }
    if (!is_regular<Tr>) duplicate_error(i, i, 0.0);  // unreachable: Delaunay only drops duplicates
    mesh.host_cell(i) = tr.is_infinite(c) ? -1 : c->info();
    ++hidden;
  }
  return mesh;
}

}  // namespace

Eigen::Index peel_hull_slivers(SimplexMesh& mesh, double min_quality, double max_fraction) {
  if (min_quality <= 0) return 0;
  const int d = mesh.dim;
  const Eigen::Index ncells = mesh.cell_count();
  std::vector<std::uint8_t> removed(static_cast<std::size_t>(ncells), 0);
  std::vector<Eigen::Index> queue;
  for (Eigen::Index t = 0; t < ncells; ++t)
    for (int k = 0; k <= d; ++k)
      if (mesh.neighbours(k, t) < 0) {
        queue.push_back(t);
        break;
      }
  // The budget is volume, not a count: nodes on a flat wall rotated off the axes (no longer exactly
  // coplanar in floating point) leave a layer of zero-volume cells under a coarse hull, measured
  // as 1 120 of 4 578 cells of a rotated 9³ cube, which cost nothing to remove; only a small
  // fraction of the mesh's volume may go.
  double total_volume = 0;
  for (Eigen::Index t = 0; t < ncells; ++t) total_volume += std::abs(cell_volume(mesh, t));
  double budget = max_fraction * total_volume;
  Eigen::Index count = 0;
  // Each removal exposes the neighbours, which are then examined in turn (a sliver can hide
  // behind another one on a rough hull).
  while (!queue.empty()) {
    const Eigen::Index t = queue.back();
    queue.pop_back();
    if (removed[static_cast<std::size_t>(t)] || cell_quality(mesh, t) >= min_quality) continue;
    bool on_hull = false;
    for (int k = 0; k <= d; ++k) on_hull = on_hull || mesh.neighbours(k, t) < 0;
    if (!on_hull) continue;
    const double volume = std::abs(cell_volume(mesh, t));
    if (volume > budget) continue;
    budget -= volume;
    removed[static_cast<std::size_t>(t)] = 1;
    ++count;
    for (int k = 0; k <= d; ++k) {
      const int nb = mesh.neighbours(k, t);
      if (nb < 0) continue;
      for (int j = 0; j <= d; ++j)
        if (mesh.neighbours(j, nb) == t) mesh.neighbours(j, nb) = -1;
      queue.push_back(nb);
    }
  }
  if (count == 0) return 0;
  // Compact the arrays and renumber the neighbour references.
  Eigen::VectorXi new_index = Eigen::VectorXi::Constant(ncells, -1);
  Eigen::Index kept = 0;
  for (Eigen::Index t = 0; t < ncells; ++t)
    if (!removed[static_cast<std::size_t>(t)]) new_index(t) = static_cast<int>(kept++);
  Eigen::MatrixXi cells(d + 1, kept), neighbours(d + 1, kept);
  for (Eigen::Index t = 0; t < ncells; ++t) {
    if (new_index(t) < 0) continue;
    cells.col(new_index(t)) = mesh.cells.col(t);
    for (int k = 0; k <= d; ++k) {
      const int nb = mesh.neighbours(k, t);
      neighbours(k, new_index(t)) = nb < 0 ? -1 : new_index(nb);
    }
  }
  mesh.cells = std::move(cells);
  mesh.neighbours = std::move(neighbours);
  for (Eigen::Index i = 0; i < mesh.host_cell.size(); ++i)
    if (mesh.host_cell(i) >= 0) mesh.host_cell(i) = new_index(mesh.host_cell(i));
  return count;
}

SimplexMesh triangulate(const Eigen::MatrixXd& points, const Eigen::VectorXd& radii,
                        const Mask& is_virtual,
                        const TriangulateOptions& options, TriangulateReport* report) {
  const auto start = std::chrono::steady_clock::now();
  const int dim = static_cast<int>(points.rows());
  if (dim != 2 && dim != 3) throw InputError("triangulate: points must have 2 or 3 rows, got " + std::to_string(dim));
  if (!points.allFinite()) throw InputError("triangulate: a point coordinate is not finite");
  if (points.cols() < dim + 1)
    throw InputError("triangulate: " + std::to_string(points.cols()) + " points; a " + std::to_string(dim) +
                     "D mesh needs at least " + std::to_string(dim + 1));
  if (options.kind == Kind::regular) {
    if (radii.size() != points.cols()) throw InputError("triangulate: the regular triangulation needs one radius per point");
    if (!radii.allFinite() || (radii.array() < 0).any()) throw InputError("triangulate: radii must be finite and non-negative");
  }
  if (is_virtual.size() != 0 && is_virtual.size() != points.cols())
    throw InputError("triangulate: is_virtual must have one entry per point");

  Eigen::Index hidden = 0;
  SimplexMesh mesh;
  if (dim == 3)
    mesh = options.kind == Kind::regular ? build<Rt3, 3>(points, radii, options.duplicate_tolerance, hidden)
                                         : build<Dt3, 3>(points, radii, options.duplicate_tolerance, hidden);
  else
    mesh = options.kind == Kind::regular ? build<Rt2, 2>(points, radii, options.duplicate_tolerance, hidden)
                                         : build<Dt2, 2>(points, radii, options.duplicate_tolerance, hidden);
  mesh.is_virtual = is_virtual.size() ? is_virtual : Mask::Zero(points.cols());
  const Eigen::Index peeled = peel_hull_slivers(mesh, options.hull_sliver_quality, options.max_peeled_fraction);
  mark_boundary_nodes(mesh);

  if (report) {
    report->input_nodes = points.cols();
    report->hidden_nodes = hidden;
    report->peeled_cells = peeled;
    std::vector<std::uint8_t> used(static_cast<std::size_t>(points.cols()), 0);
    for (Eigen::Index t = 0; t < mesh.cell_count(); ++t)
      for (int k = 0; k <= dim; ++k) used[static_cast<std::size_t>(mesh.cells(k, t))] = 1;
    report->orphan_nodes = 0;
    for (auto u : used) report->orphan_nodes += u == 0;
    report->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return mesh;
}

}  // namespace gh::mesh
