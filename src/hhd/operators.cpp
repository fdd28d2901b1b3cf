#include "hhd/operators.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <string>
#include <vector>

#include "core/error.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace gh::hhd {

namespace {

// Node → incident cells in CSR form (offsets N+1, cells).
struct Incidence {
  std::vector<Eigen::Index> offset;
  std::vector<int> cell;
};

Incidence node_cells(const mesh::SimplexMesh& mesh) {
  const int d = mesh.dim;
  Incidence inc;
  inc.offset.assign(static_cast<std::size_t>(mesh.node_count()) + 1, 0);
  for (Eigen::Index t = 0; t < mesh.cell_count(); ++t)
    for (int k = 0; k <= d; ++k) ++inc.offset[static_cast<std::size_t>(mesh.cells(k, t)) + 1];
  for (std::size_t i = 1; i < inc.offset.size(); ++i) inc.offset[i] += inc.offset[i - 1];
  inc.cell.resize(static_cast<std::size_t>(inc.offset.back()));
  std::vector<Eigen::Index> fill(inc.offset.begin(), inc.offset.end() - 1);
  for (Eigen::Index t = 0; t < mesh.cell_count(); ++t)
    for (int k = 0; k <= d; ++k) inc.cell[static_cast<std::size_t>(fill[static_cast<std::size_t>(mesh.cells(k, t))]++)] = static_cast<int>(t);
  return inc;
}

// Local index of node i within cell t.
inline int local_index(const mesh::SimplexMesh& mesh, int t, int i) {
  for (int k = 0; k <= mesh.dim; ++k)
    if (mesh.cells(k, t) == i) return k;
  return -1;
}

// |T| and the hat-function gradients of cell t into g[0 .. D*(D+1)); false if |T| ≤ 0.
template <int D>
bool cell_p1(const mesh::SimplexMesh& mesh, Eigen::Index t, double& volume, double* g) {
  // E = [x1−x0, …, x_D−x0]; the gradients of φ_1..φ_D are the rows of E⁻¹, and φ_0 = 1 − Σφ_k.
  Eigen::Matrix<double, D, D> e;
  for (int k = 0; k < D; ++k) e.col(k) = mesh.points.col(mesh.cells(k + 1, t)) - mesh.points.col(mesh.cells(0, t));
  const double det = e.determinant();
  if (!(det > 0)) return false;
  const Eigen::Matrix<double, D, D> inv = e.inverse();
  volume = det / (D == 3 ? 6.0 : 2.0);
  Eigen::Map<Eigen::Matrix<double, D*(D + 1), 1>> out(g);
  Eigen::Matrix<double, 1, D> sum = inv.row(0);
  for (int k = 0; k < D; ++k) {
    out.template segment<D>(D * (k + 1)) = inv.row(k).transpose();
    if (k > 0) sum += inv.row(k);
  }
  out.template segment<D>(0) = -sum.transpose();
  return true;
}

bool cell_p1(const mesh::SimplexMesh& mesh, Eigen::Index t, double& volume, double* g) {
  return mesh.dim == 3 ? cell_p1<3>(mesh, t, volume, g) : cell_p1<2>(mesh, t, volume, g);
}

// Calls f(t, k, i) for node k (global index i) of every cell t. Serial, in cell order, for sums
// into the nodes (their order of summation is part of the result); CellLoop::parallel splits the cells
// among threads, for results per cell only.
enum class CellLoop { serial, parallel };
template <CellLoop Loop, class F>
void for_each_cell_node(const mesh::SimplexMesh& mesh, F&& f) {
  const int d = mesh.dim;
  const Eigen::Index cells = mesh.cell_count();
  if constexpr (Loop == CellLoop::parallel) {
#pragma omp parallel for schedule(static)
    for (Eigen::Index t = 0; t < cells; ++t)
      for (int k = 0; k <= d; ++k) f(t, k, mesh.cells(k, t));
  } else {
    for (Eigen::Index t = 0; t < cells; ++t)
      for (int k = 0; k <= d; ++k) f(t, k, mesh.cells(k, t));
  }
}

}  // namespace

P1Geometry p1_geometry(const mesh::SimplexMesh& mesh, bool use_patterns) {
  const int d = mesh.dim;
  const int per_cell = d * (d + 1);
  const Eigen::Index nt = mesh.cell_count();
  const mesh::CellPatterns patterns = use_patterns ? mesh::cell_patterns(mesh) : mesh::CellPatterns{};
  const bool patterned = !patterns.count.empty();
  P1Geometry geo;
  geo.dim = d;
  geo.first_patterned = patterned ? mesh.first_patterned_cell : nt;
  geo.volume.resize(nt);
  geo.grad.resize(per_cell, geo.first_patterned);
  Eigen::Index bad = -1;
#pragma omp parallel for schedule(static)
  for (Eigen::Index t = 0; t < geo.first_patterned; ++t)
    if (!cell_p1(mesh, t, geo.volume(t), geo.grad.col(t).data())) {
#pragma omp critical
      bad = t;
    }
  if (patterned) {
    // Each pattern's constants from its first cell; the pattern's other cells are its translates.
    geo.pattern = mesh.cell_pattern;
    const auto count = static_cast<Eigen::Index>(patterns.count.size());
    geo.pattern_grad.resize(per_cell, count);
    Eigen::VectorXd pattern_volume = Eigen::VectorXd::Zero(count);
    for (Eigen::Index p = 0; p < count; ++p) {
      const Eigen::Index first = patterns.first_cell[static_cast<std::size_t>(p)];
      if (first >= 0 && !cell_p1(mesh, first, pattern_volume(p), geo.pattern_grad.col(p).data())) bad = first;
    }
#pragma omp parallel for schedule(static)
    for (Eigen::Index i = 0; i < geo.pattern.size(); ++i) geo.volume(geo.first_patterned + i) = pattern_volume(geo.pattern(i));
  }
  if (bad >= 0) throw RuntimeFailure("mesh cell " + std::to_string(bad) + " has non-positive volume");
  return geo;
}

SparseMatrix stiffness(const mesh::SimplexMesh& mesh, const P1Geometry& geo) {
  const int d = mesh.dim;
  const Eigen::Index n = mesh.node_count();
  const Incidence inc = node_cells(mesh);
  // One pass over the rows, in contiguous blocks per thread: row i gathers the local stiffness rows
  // of its incident cells into a dense scratch (position of column j in the row, −1 if absent), then
  // sorts its few (≈15) columns. Each entry sums its cells in incidence order, as before.
  int threads = 1;
#ifdef _OPENMP
  threads = omp_get_max_threads();
#endif
  std::vector<std::vector<int>> block_cols(static_cast<std::size_t>(threads));
  std::vector<std::vector<double>> block_vals(static_cast<std::size_t>(threads));
  std::vector<int> row_nnz(static_cast<std::size_t>(n), 0);
#pragma omp parallel num_threads(threads)
  {
    int tid = 0, nt = 1;
#ifdef _OPENMP
    tid = omp_get_thread_num();
    nt = omp_get_num_threads();
#endif
    const Eigen::Index lo = n * tid / nt, hi = n * (tid + 1) / nt;
    std::vector<int>& cols_out = block_cols[static_cast<std::size_t>(tid)];
    std::vector<double>& vals_out = block_vals[static_cast<std::size_t>(tid)];
    cols_out.reserve(static_cast<std::size_t>((hi - lo) * 16));
    vals_out.reserve(static_cast<std::size_t>((hi - lo) * 16));
    std::vector<int> pos(static_cast<std::size_t>(n), -1);
    std::vector<std::pair<int, double>> row;
    for (Eigen::Index i = lo; i < hi; ++i) {
      row.clear();
      for (auto p = inc.offset[static_cast<std::size_t>(i)]; p < inc.offset[static_cast<std::size_t>(i) + 1]; ++p) {
        const int t = inc.cell[static_cast<std::size_t>(p)];
        const int a = local_index(mesh, t, static_cast<int>(i));
        const double* g = geo.gradients(t);
        const double vol = geo.volume(t);
        for (int b = 0; b <= d; ++b) {
          double dot = 0;
          for (int c = 0; c < d; ++c) dot += g[a * d + c] * g[b * d + c];
          const int j = mesh.cells(b, t);
          int& slot = pos[static_cast<std::size_t>(j)];
          if (slot < 0) {
            slot = static_cast<int>(row.size());
            row.emplace_back(j, 0.0);
          }
          row[static_cast<std::size_t>(slot)].second += vol * dot;
        }
      }
      if (row.empty()) row.emplace_back(static_cast<int>(i), 0.0);  // a node in no cell keeps a (zero) diagonal
      for (const auto& e : row) pos[static_cast<std::size_t>(e.first)] = -1;
      // Insertion sort: rows are short.
      for (std::size_t x = 1; x < row.size(); ++x)
        for (std::size_t y = x; y > 0 && row[y - 1].first > row[y].first; --y) std::swap(row[y - 1], row[y]);
      row_nnz[static_cast<std::size_t>(i)] = static_cast<int>(row.size());
      for (const auto& e : row) {
        cols_out.push_back(e.first);
        vals_out.push_back(e.second);
      }
    }
  }
  SparseMatrix L(n, n);
  Eigen::Index nnz = 0;
  for (auto c : row_nnz) nnz += c;
  L.resizeNonZeros(nnz);
  int* outer = L.outerIndexPtr();
  outer[0] = 0;
  for (Eigen::Index i = 0; i < n; ++i) outer[i + 1] = outer[i] + row_nnz[static_cast<std::size_t>(i)];
  std::size_t offset = 0;
  for (int t = 0; t < threads; ++t) {
    auto& c = block_cols[static_cast<std::size_t>(t)];
    auto& v = block_vals[static_cast<std::size_t>(t)];
    std::copy(c.begin(), c.end(), L.innerIndexPtr() + offset);
    std::copy(v.begin(), v.end(), L.valuePtr() + offset);
    offset += c.size();
    std::vector<int>().swap(c);
    std::vector<double>().swap(v);
  }
  return L;
}

StiffnessSigns stiffness_signs(const SparseMatrix& L) {
  StiffnessSigns s;
  Eigen::Index offdiag = 0, positive = 0;
  double diag_sum = 0, max_positive = 0;
#pragma omp parallel for schedule(static) reduction(+ : offdiag, positive, diag_sum) reduction(max : max_positive)
  for (Eigen::Index i = 0; i < L.outerSize(); ++i) {
    double diag = 0;
    for (SparseMatrix::InnerIterator it(L, i); it; ++it)
      if (it.col() == i) diag = it.value();
    for (SparseMatrix::InnerIterator it(L, i); it; ++it) {
      if (it.col() == i) {
        diag_sum += it.value();
        continue;
      }
      ++offdiag;
      // Entries that are round-off zeros (right-angled cells of a grid) are not violations.
      if (it.value() > 1e-12 * std::abs(diag)) {
        ++positive;
        max_positive = std::max(max_positive, it.value());
      }
    }
  }
  if (offdiag) s.positive_offdiag_fraction = static_cast<double>(positive) / static_cast<double>(offdiag);
  if (diag_sum > 0) s.max_positive_over_mean_diag = max_positive / (diag_sum / static_cast<double>(L.rows()));
  return s;
}

Eigen::VectorXd weak_divergence(const mesh::SimplexMesh& mesh, const P1Geometry& geo, const Eigen::MatrixXd& xi) {
  const int d = mesh.dim;
  Eigen::VectorXd b = Eigen::VectorXd::Zero(mesh.node_count());
  for_each_cell_node<CellLoop::serial>(mesh, [&](Eigen::Index t, int k, int i) {
    b(i) += geo.volume(t) * Eigen::Map<const Eigen::VectorXd>(geo.gradients(t) + k * d, d).dot(xi.col(t));
  });
  return b;
}

Eigen::MatrixXd weak_curl_rhs(const mesh::SimplexMesh& mesh, const P1Geometry& geo, const Eigen::MatrixXd& xi) {
  const int d = mesh.dim;
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(d == 3 ? 3 : 1, mesh.node_count());
  for_each_cell_node<CellLoop::serial>(mesh, [&](Eigen::Index t, int k, int i) {
    if (d == 3) {
      const Eigen::Vector3d g = Eigen::Map<const Eigen::Vector3d>(geo.gradients(t) + 3 * k);
      b.col(i) += geo.volume(t) * Eigen::Vector3d(xi.col(t)).cross(g);
    } else {
      const double gx = geo.gradients(t)[2 * k], gy = geo.gradients(t)[2 * k + 1];
      b(0, i) += geo.volume(t) * (xi(0, t) * gy - xi(1, t) * gx);
    }
  });
  return b;
}

Eigen::MatrixXd cell_gradient(const mesh::SimplexMesh& mesh, const P1Geometry& geo, const Eigen::VectorXd& u) {
  const int d = mesh.dim;
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(d, mesh.cell_count());
  for_each_cell_node<CellLoop::parallel>(mesh, [&](Eigen::Index t, int k, int i) {
    g.col(t) += u(i) * Eigen::Map<const Eigen::VectorXd>(geo.gradients(t) + k * d, d);
  });
  return g;
}

Eigen::MatrixXd cell_curl(const mesh::SimplexMesh& mesh, const P1Geometry& geo, const Eigen::MatrixXd& v) {
  const int d = mesh.dim;
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(d, mesh.cell_count());
  for_each_cell_node<CellLoop::parallel>(mesh, [&](Eigen::Index t, int k, int i) {
    if (d == 3) {
      const Eigen::Vector3d g = Eigen::Map<const Eigen::Vector3d>(geo.gradients(t) + 3 * k);
      r.col(t) += g.cross(Eigen::Vector3d(v.col(i)));  // ∇×(φ_i v_i) = ∇φ_i × v_i
    } else {
      r(0, t) += v(0, i) * geo.gradients(t)[2 * k + 1];
      r(1, t) -= v(0, i) * geo.gradients(t)[2 * k];
    }
  });
  return r;
}

Eigen::MatrixXd apply_curl_curl(const mesh::SimplexMesh& mesh, const P1Geometry& geo, const Eigen::MatrixXd& v) {
  if (mesh.dim != 3 || v.rows() != 3 || v.cols() != mesh.node_count()) throw InputError("apply_curl_curl: 3D, v must be 3 × nodes");
  const Eigen::Index n = mesh.node_count(), cells = mesh.cell_count();
  int threads = 1;
#ifdef _OPENMP
  threads = std::max(1, omp_get_max_threads());
#endif
  std::vector<Eigen::MatrixXd> parts(static_cast<std::size_t>(threads));
#pragma omp parallel num_threads(threads)
  {
    int id = 0;
#ifdef _OPENMP
    id = omp_get_thread_num();
#endif
    Eigen::MatrixXd& q = parts[static_cast<std::size_t>(id)];
    q = Eigen::MatrixXd::Zero(3, n);
#pragma omp for schedule(static)
    for (Eigen::Index t = 0; t < cells; ++t) {
      const double* g = geo.gradients(t);
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (int k = 0; k < 4; ++k) c += Eigen::Vector3d(g[3 * k], g[3 * k + 1], g[3 * k + 2]).cross(Eigen::Vector3d(v.col(mesh.cells(k, t))));
      c *= geo.volume(t);
      for (int k = 0; k < 4; ++k) q.col(mesh.cells(k, t)) += c.cross(Eigen::Vector3d(g[3 * k], g[3 * k + 1], g[3 * k + 2]));
    }
  }
  for (std::size_t k = 1; k < parts.size(); ++k) parts[0] += parts[k];
  return std::move(parts[0]);
}

Eigen::MatrixXd cell_means(const mesh::SimplexMesh& mesh, const Eigen::MatrixXd& nodal) {
  const int d = mesh.dim;
  Eigen::MatrixXd xi = Eigen::MatrixXd::Zero(nodal.rows(), mesh.cell_count());
  for_each_cell_node<CellLoop::parallel>(mesh, [&](Eigen::Index t, int k, int i) {
    xi.col(t) += nodal.col(i);
    if (k == d) xi.col(t) /= d + 1;
  });
  return xi;
}

double mass_inner(const Eigen::VectorXd& volume, const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                  const Mask& cell_mask) {
  double s = 0;
  for (Eigen::Index t = 0; t < volume.size(); ++t)
    if (cell_mask.size() == 0 || cell_mask(t)) s += volume(t) * a.col(t).dot(b.col(t));
  return s;
}

}  // namespace gh::hhd
