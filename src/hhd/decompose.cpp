#include "hhd/decompose.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/ordered_sum.hpp"
#include "hhd/concurrent.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace gh::hhd {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The process's peak resident set so far (Linux VmHWM), in GB; 0 where /proc is not available.
double peak_rss_gb() {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (!f) return 0;
  char line[256];
  double kb = 0;
  while (std::fgets(line, sizeof line, f))
    if (std::strncmp(line, "VmHWM:", 6) == 0) kb = std::atof(line + 6);
  std::fclose(f);
  return kb / 1e6;
}

Mask nodes_in_no_cell(const mesh::SimplexMesh& mesh) {
  Mask lonely = Mask::Ones(mesh.node_count());
  for (Eigen::Index t = 0; t < mesh.cell_count(); ++t)
    for (int k = 0; k <= mesh.dim; ++k) lonely(mesh.cells(k, t)) = 0;
  return lonely;
}

// ⟨a, b⟩_M of the four parts (ξ, ∇u, ∇×v, h) with each other, over all cells and over the true
// cells, in one pass over the cells (at the paper's padding the earlier 26 passes, 13 per mask, read
// ≈50 GB). Threads sum their own blocks of cells, combined in thread order: the same bits for a
// given thread count.
std::array<Eigen::Matrix4d, 2> part_products(const Decomposition& r) {
  const std::array<const Eigen::MatrixXd*, 4> f = {&r.xi, &r.grad_u, &r.curl_v, &r.harmonic};
  int threads = 1;
#ifdef _OPENMP
  threads = std::max(1, omp_get_max_threads());
#endif
  std::vector<std::array<double, 20>> sums(static_cast<std::size_t>(threads));
#pragma omp parallel num_threads(threads)
  {
    int id = 0;
#ifdef _OPENMP
    id = omp_get_thread_num();
#endif
    std::array<double, 20>& acc = sums[static_cast<std::size_t>(id)];
    acc.fill(0.0);
#pragma omp for schedule(static)
    for (Eigen::Index t = 0; t < r.volume.size(); ++t) {
      const bool is_true = r.true_cell(t) != 0;
      int k = 0;
      for (int a = 0; a < 4; ++a)
        for (int b = a; b < 4; ++b, ++k) {
          const double p = r.volume(t) * f[static_cast<std::size_t>(a)]->col(t).dot(f[static_cast<std::size_t>(b)]->col(t));
          acc[static_cast<std::size_t>(k)] += p;
          if (is_true) acc[static_cast<std::size_t>(10 + k)] += p;
        }
    }
  }
  std::array<Eigen::Matrix4d, 2> g;
  for (int m = 0; m < 2; ++m) {
    int k = 0;
    for (int a = 0; a < 4; ++a)
      for (int b = a; b < 4; ++b, ++k) {
        double total = 0;
        for (const auto& acc : sums) total += acc[static_cast<std::size_t>(10 * m + k)];
        g[static_cast<std::size_t>(m)](a, b) = g[static_cast<std::size_t>(m)](b, a) = total;
      }
  }
  return g;
}

// Norms, energy gap and cosines from the products of the parts (0 ξ, 1 ∇u, 2 ∇×v, 3 h).
void fill_diagnostics(const Eigen::Matrix4d& g, PartNorms& norms, Orthogonality& cos, double& gap) {
  auto cosine = [&](int a, int b) { return g(a, a) > 0 && g(b, b) > 0 ? g(a, b) / std::sqrt(g(a, a) * g(b, b)) : 0.0; };
  norms = {std::sqrt(g(0, 0)), std::sqrt(g(1, 1)), std::sqrt(g(2, 2)), std::sqrt(g(3, 3))};
  gap = g(0, 0) > 0 ? (g(0, 0) - g(1, 1) - g(2, 2) - g(3, 3)) / g(0, 0) : 0.0;
  cos.gradu_curlv = cosine(1, 2);
  cos.gradu_h = cosine(1, 3);
  cos.curlv_h = cosine(2, 3);
}

// Nodes hidden by the regular triangulation get their potentials by linear interpolation in the
// cell that contains them (they are not mesh vertices, so no equation holds them). `values` holds
// one row per potential (u, the components of v, further potentials), one column per node.
void interpolate_hidden(const mesh::SimplexMesh& mesh, Eigen::Ref<Eigen::MatrixXd> values) {
  const int d = mesh.dim;
  for (Eigen::Index i = 0; i < mesh.node_count(); ++i) {
    const int t = mesh.host_cell(i);
    if (t < 0) continue;
    Eigen::MatrixXd e(d, d);
    for (int k = 0; k < d; ++k) e.col(k) = mesh.points.col(mesh.cells(k + 1, t)) - mesh.points.col(mesh.cells(0, t));
    const Eigen::VectorXd lam = e.partialPivLu().solve(mesh.points.col(i) - mesh.points.col(mesh.cells(0, t)));
    Eigen::VectorXd value = (1 - lam.sum()) * values.col(mesh.cells(0, t));
    for (int k = 0; k < d; ++k) value += lam(k) * values.col(mesh.cells(k + 1, t));
    values.col(i) = value;
  }
}

// The curl–curl normal equations of min ‖∇×v − ξ‖²_M over the admissible P1 fields v (`space`):
// P C P v = P b with (C v)_i = Σ_T |T| (∇×v)_T × ∇φ_i (the adjoint of cell_curl, i.e. weak_curl_rhs
// of ∇×v), b = weak_curl_rhs(ξ) and P the projection onto the admissible set. On a box, the
// per-component Poisson solves minimise ‖∇×v − ξ‖² + ‖∇·v‖² instead, whose minimiser meets these
// equations only up to O(h²). PCG from the given v, preconditioned by the component solvers on the
// free components (L = C + D on a box, D the div–div form) and by the diagonal of C on the normal
// unknowns of a hull, makes ⟨∇×w, ξ − ∇×v⟩ = 0 for every admissible w to solver tolerance: ∇×v ⟂ h.
SolveReport refine_curl_curl(const mesh::SimplexMesh& mesh, const P1Geometry& geo, const Eigen::MatrixXd& b,
                             const VectorPotentialSpace& space, const std::array<DirichletSolver*, 3>& component,
                             const SolverOptions& options, Eigen::MatrixXd& v) {
  const auto start = Clock::now();
  auto apply_c = [&](const Eigen::MatrixXd& w) {
    Eigen::MatrixXd q = apply_curl_curl(mesh, geo, w);
    space.project(q);
    return q;
  };
  // C's diagonal in the normal direction: n_iᵀ C_ii n_i = Σ_T |T| |∇φ_i × n_i|².
  Eigen::VectorXd normal_diagonal;
  if (space.normal_dof.size()) {
    normal_diagonal = Eigen::VectorXd::Zero(mesh.node_count());
    for (Eigen::Index t = 0; t < mesh.cell_count(); ++t)
      for (int k = 0; k <= 3; ++k) {
        const int i = mesh.cells(k, t);
        if (space.normal_dof(i))
          normal_diagonal(i) += geo.volume(t) * Eigen::Map<const Eigen::Vector3d>(geo.gradients(t) + 3 * k).cross(Eigen::Vector3d(space.normal.col(i))).squaredNorm();
      }
  }
  // Three distinct component solvers (the box) are applied side by side, each on one thread; one
  // solver shared by the components (the hull) holds one set of work vectors: one after the other.
  const bool distinct = component[0] != component[1] && component[1] != component[2] && component[0] != component[2];
  int threads = 1;
#ifdef _OPENMP
  threads = std::clamp(omp_get_max_threads(), 1, 3);
#endif
  auto precondition = [&](const Eigen::MatrixXd& w) {
    Eigen::MatrixXd z(3, w.cols());
#pragma omp parallel for num_threads(threads) schedule(static, 1) if (distinct && threads > 1)
    for (int a = 0; a < 3; ++a) z.row(a) = component[static_cast<std::size_t>(a)]->precondition(w.row(a).transpose()).transpose();
    for (Eigen::Index i = 0; i < normal_diagonal.size(); ++i)
      if (space.normal_dof(i) && normal_diagonal(i) > 0) {
        const Eigen::Vector3d n = space.normal.col(i);
        z.col(i) = n * (n.dot(Eigen::Vector3d(w.col(i))) / normal_diagonal(i));
      }
    return z;
  };
  Eigen::MatrixXd bm = b;
  space.project(bm);
  // The PCG's sums in a fixed order, so that any build iterates alike (Eigen's follow its SIMD width).
  const double bnorm = ordered_norm(bm);
  space.project(v);
  Eigen::MatrixXd r = bm - apply_c(v);
  SolveReport rep;
  rep.name = "v (curl-curl)";
  rep.method = "pcg-curlcurl";
  rep.unknowns = space.unknowns();
  const double target = options.tolerance * bnorm;
  if (bnorm > 0 && ordered_norm(r) > target) {
    Eigen::MatrixXd z = precondition(r);
    Eigen::MatrixXd p = z;
    double rz = ordered_dot(r, z);
    for (rep.iterations = 1; rep.iterations <= options.max_iterations; ++rep.iterations) {
      const Eigen::MatrixXd q = apply_c(p);
      const double pq = ordered_dot(p, q);
      if (!(pq > 0)) break;  // p in the kernel of C (a discrete gradient): nothing left to gain
      const double alpha = rz / pq;
      v += alpha * p;
      r -= alpha * q;
      if (ordered_norm(r) <= target) break;
      z = precondition(r);
      const double rz_new = ordered_dot(r, z);
      p = z + (rz_new / rz) * p;
      rz = rz_new;
    }
    rep.iterations = std::min(rep.iterations, options.max_iterations);
  }
  rep.relative_residual = bnorm > 0 ? ordered_norm(bm - apply_c(v)) / bnorm : 0.0;
  rep.solve_seconds = since(start);
  if (!(rep.relative_residual <= 100 * options.tolerance))
    throw RuntimeFailure("curl-curl PCG for v did not converge: relative residual " + std::to_string(rep.relative_residual) + " after " +
                         std::to_string(rep.iterations) + " iterations");
  return rep;
}

}  // namespace

BoxBoundary classify_box_boundary(const mesh::SimplexMesh& mesh) {
  const int d = mesh.dim;
  BoxBoundary box;
  box.face_axes = Mask::Zero(mesh.node_count());
  const Eigen::MatrixXi facets = mesh::boundary_facets(mesh);
  double weighted = 0, area_sum = 0;
  for (Eigen::Index f = 0; f < facets.cols(); ++f) {
    Eigen::Vector3d normal;
    if (d == 3) {
      const Eigen::Vector3d p0 = mesh.points.col(facets(0, f));
      normal = (Eigen::Vector3d(mesh.points.col(facets(1, f))) - p0).cross(Eigen::Vector3d(mesh.points.col(facets(2, f))) - p0);
    } else {
      const Eigen::Vector2d e = mesh.points.col(facets(1, f)) - mesh.points.col(facets(0, f));
      normal << e.y(), -e.x(), 0.0;
    }
    const double area = normal.norm();
    if (!(area > 0)) continue;
    int axis = 0;
    normal.cwiseAbs().maxCoeff(&axis);
    const double c = std::min(1.0, std::abs(normal(axis)) / area);
    const double angle = std::acos(c) * 180.0 / M_PI;
    weighted += area * angle * angle;
    area_sum += area;
    for (int k = 0; k < d; ++k) box.face_axes(facets(k, f)) |= static_cast<std::uint8_t>(1u << axis);
  }
  box.rms_normal_angle_deg = area_sum > 0 ? std::sqrt(weighted / area_sum) : 0.0;
  return box;
}

Mask dirichlet_scalar(const mesh::SimplexMesh& mesh) { return mesh.is_boundary; }

Mask dirichlet_vector_component(const mesh::SimplexMesh& mesh, const BoxBoundary& box, int axis) {
  const Mask lonely = nodes_in_no_cell(mesh);
  const auto own = static_cast<std::uint8_t>(1u << axis);
  Mask fixed = Mask::Zero(mesh.node_count());
  for (Eigen::Index i = 0; i < mesh.node_count(); ++i)
    fixed(i) = lonely(i) || (box.face_axes(i) & static_cast<std::uint8_t>(~own)) ? 1 : 0;
  return fixed;
}

void VectorPotentialSpace::project(Eigen::MatrixXd& w) const {
  for (int a = 0; a < 3; ++a)
    for (Eigen::Index i = 0; i < w.cols(); ++i)
      if (fixed[static_cast<std::size_t>(a)](i) && !(normal_dof.size() && normal_dof(i))) w(a, i) = 0;
  for (Eigen::Index i = 0; i < normal_dof.size(); ++i)
    if (normal_dof(i)) {
      const Eigen::Vector3d n = normal.col(i);
      w.col(i) = n * n.dot(Eigen::Vector3d(w.col(i)));
    }
}

Eigen::Index VectorPotentialSpace::unknowns() const {
  Eigen::Index n = 0;
  for (const Mask& f : fixed) n += f.size() - f.cast<Eigen::Index>().sum();
  return n + (normal_dof.size() ? normal_dof.cast<Eigen::Index>().sum() : 0);
}

VectorPotentialSpace box_space(const mesh::SimplexMesh& mesh, const BoxBoundary& box) {
  VectorPotentialSpace s;
  for (int a = 0; a < 3; ++a) s.fixed[static_cast<std::size_t>(a)] = dirichlet_vector_component(mesh, box, a);
  return s;
}

VectorPotentialSpace hull_space(const mesh::SimplexMesh& mesh, double crease_angle) {
  if (mesh.dim != 3) throw InputError("hull_space: 3D meshes only");
  VectorPotentialSpace s;
  for (Mask& f : s.fixed) f = mesh.is_boundary;  // nodes in no cell included
  const Eigen::MatrixXi facets = mesh::boundary_facets(mesh);
  Eigen::Matrix3Xd facet_normal(3, facets.cols());
  s.normal = Eigen::Matrix3Xd::Zero(3, mesh.node_count());
  for (Eigen::Index f = 0; f < facets.cols(); ++f) {
    const Eigen::Vector3d p0 = mesh.points.col(facets(0, f));
    const Eigen::Vector3d n =
        (Eigen::Vector3d(mesh.points.col(facets(1, f))) - p0).cross(Eigen::Vector3d(mesh.points.col(facets(2, f))) - p0);  // 2·area, outward
    facet_normal.col(f) = n.norm() > 0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) s.normal.col(facets(k, f)) += n;  // area-weighted
  }
  s.normal_dof = Mask::Zero(mesh.node_count());
  for (Eigen::Index i = 0; i < mesh.node_count(); ++i) {
    const double len = s.normal.col(i).norm();
    if (len > 0) {  // on a boundary facet (nodes in no cell have none)
      s.normal.col(i) /= len;
      s.normal_dof(i) = 1;
    } else {
      s.normal.col(i).setZero();
    }
  }
  // A node whose facets turn away from its normal by more than the crease angle lies on an edge
  // or a corner of the hull: n×v = 0 for two independent normals there means v = 0.
  const double cos_crease = std::cos(crease_angle);
  for (Eigen::Index f = 0; f < facets.cols(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int i = facets(k, f);
      if (s.normal_dof(i) && facet_normal.col(f).dot(s.normal.col(i)) < cos_crease) s.normal_dof(i) = 0;
    }
  for (Eigen::Index i = 0; i < mesh.node_count(); ++i)
    if (!s.normal_dof(i)) s.normal.col(i).setZero();
  return s;
}

Decomposition decompose_field(const mesh::SimplexMesh& mesh, Eigen::MatrixXd xi, const SolverOptions& solver,
                             const BoundaryOptions& boundary, const PotentialOnly& extra) {
  const int d = mesh.dim;
  if (xi.rows() != d || xi.cols() != mesh.cell_count()) throw InputError("decompose_field: ξ must be dim × cells");
  if (!xi.allFinite()) throw InputError("decompose_field: ξ has non-finite values");
  Decomposition r;
  auto t0 = Clock::now();
  const P1Geometry geo = p1_geometry(mesh);
  r.seconds["geometry"] = since(t0);
  r.peak_rss_gb["geometry"] = peak_rss_gb();
  t0 = Clock::now();
  SparseMatrix L = stiffness(mesh, geo);
  r.diagnostics.stiffness = stiffness_signs(L);
  r.seconds["assembly"] = since(t0);
  r.peak_rss_gb["assembly"] = peak_rss_gb();
  t0 = Clock::now();
  const Eigen::VectorXd div = weak_divergence(mesh, geo, xi);
  const Eigen::MatrixXd curl = weak_curl_rhs(mesh, geo, xi);
  r.seconds["rhs"] = since(t0);

  t0 = Clock::now();
  r.v.resize(d == 3 ? 3 : 1, mesh.node_count());
  // One system per Dirichlet set. u (and ψ in 2D) share the all-boundary set: one factorisation /
  // AMG hierarchy. In 3D on a box each v component has its own set; the four systems are
  // independent and run concurrently where there are threads (solve.hpp: concurrent_systems). On a
  // hull the v components start from the all-boundary set too (v = 0 there, admissible) and the
  // curl–curl refinement frees their normal parts.
  struct System {
    Mask fixed;
    std::vector<std::pair<const char*, Eigen::VectorXd>> rhs;  // name, right-hand side
    std::vector<Eigen::VectorXd> x;
    std::vector<SolveReport> reports;
    std::unique_ptr<DirichletSolver> solver;  // kept as a preconditioner for the curl–curl refinement
  };
  const char* names[3] = {"v_x", "v_y", "v_z"};
  const bool hull = d == 3 && boundary.vector == VectorBoundary::hull;
  const bool refine = d == 3 && (solver.curl_curl_refinement || hull);
  if (extra.count > 0 && refine)
    throw InputError("the null model's surrogates are not available with the curl-curl refinement or the hull conditions "
                     "(v_z is coupled to v_x and v_y there)");
  std::vector<System> systems;
  systems.push_back({dirichlet_scalar(mesh), {{"u", div}}, {}, {}, nullptr});
  if (d == 2) systems.back().rhs.emplace_back("psi", curl.row(0).transpose());
  VectorPotentialSpace space;
  if (hull) {
    space = hull_space(mesh, boundary.hull_crease_angle);
    for (int a = 0; a < 3; ++a) systems[0].rhs.emplace_back(names[a], curl.row(a).transpose());
  } else if (d == 3) {
    const BoxBoundary box = classify_box_boundary(mesh);
    r.diagnostics.box_rms_normal_angle_deg = box.rms_normal_angle_deg;
    space = box_space(mesh, box);
    for (int a = 0; a < 3; ++a)
      systems.push_back({space.fixed[static_cast<std::size_t>(a)], {{names[a], curl.row(a).transpose()}}, {}, {}, nullptr});
  }
  // The system that holds the out-of-plane potential keeps its solver for the further fields.
  const std::size_t potential_system = d == 2 ? 0 : 3;
  bool any_amg = false;
  for (const System& s : systems)
    any_amg = any_amg || uses_amg(solver, s.fixed.size() - s.fixed.cast<Eigen::Index>().sum(), d);
  const int workers = concurrent_systems(solver, static_cast<int>(systems.size()), any_amg);
  auto run_system = [&](System& s) {
    auto ds = std::make_unique<DirichletSolver>(L, s.fixed, d, solver);
    s.x.resize(s.rhs.size());
    s.reports.resize(s.rhs.size());
    for (std::size_t k = 0; k < s.rhs.size(); ++k) s.x[k] = ds->solve(s.rhs[k].second, s.rhs[k].first, &s.reports[k]);
    if ((refine && (hull || &s != &systems[0])) || (extra.count > 0 && &s == &systems[potential_system])) s.solver = std::move(ds);
  };
  // The first free worker takes the next system (hhd/concurrent.hpp), largest first (free unknowns
  // times right-hand sides): with u first, the last v system started alone after the others and
  // its solve ran on one core at the end (3D box, 56 000 nodes, two threads: the solve stage
  // 0.68-0.82 s against 0.63-0.70 s largest first; docs/performance.md). Each system's result does
  // not depend on when it runs, so neither do the outputs.
  std::vector<std::size_t> order(systems.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  const auto work = [&](std::size_t k) {
    const System& s = systems[k];
    return (s.fixed.size() - s.fixed.cast<Eigen::Index>().sum()) * static_cast<Eigen::Index>(s.rhs.size());
  };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return work(a) > work(b); });
  run_concurrently(workers, systems.size(), [&](std::size_t k) { run_system(systems[order[k]]); });
  r.u = systems[0].x[0];
  if (d == 2) r.v.row(0) = systems[0].x[1].transpose();
  for (int a = 0; d == 3 && a < 3; ++a)
    r.v.row(a) = (hull ? systems[0].x[static_cast<std::size_t>(a) + 1] : systems[static_cast<std::size_t>(a) + 1].x[0]).transpose();
  for (System& s : systems)
    for (auto& rep : s.reports) r.solves.push_back(std::move(rep));
  if (refine) {
    std::array<DirichletSolver*, 3> component;
    for (int a = 0; a < 3; ++a) component[static_cast<std::size_t>(a)] = systems[hull ? 0 : static_cast<std::size_t>(a) + 1].solver.get();
    r.solves.push_back(refine_curl_curl(mesh, geo, curl, space, component, solver, r.v));
  }
  if (extra.count > 0) {
    const auto t_extra = Clock::now();
    r.extra_potential.resize(extra.count, mesh.node_count());
    // Two solvers for the potential's system, the second set up now (under the library lock, as
    // the first): field k goes to solver k mod 2 and, where there are two threads, the two halves
    // run side by side, each making its fields and right-hand sides with one OpenMP thread (a
    // solve is serial here: one field after the other kept one of two cores busy). The assignment
    // does not depend on the thread count, so neither do the results.
    std::array<DirichletSolver*, 2> solvers = {systems[potential_system].solver.get(), nullptr};
    std::unique_ptr<DirichletSolver> second;
    if (extra.count > 1) {
      second = std::make_unique<DirichletSolver>(L, systems[potential_system].fixed, d, solver);
      solvers[1] = second.get();
    }
    // The field's own solves are done: the surrogates go to the looser tolerance (solve.hpp).
    for (DirichletSolver* s : solvers)
      if (s) s->set_tolerance(solver.null_tolerance);
    std::array<SolveReport, 2> sample;
    auto run_half = [&](int half) {
      for (int k = half; k < extra.count; k += 2) {
        const Eigen::MatrixXd field = extra.cell_field(k);
        if (field.rows() != d || field.cols() != mesh.cell_count() || !field.allFinite())
          throw InputError("decompose_field: further field " + std::to_string(k) + " must be finite, dim × cells");
        const Eigen::VectorXd rhs = weak_curl_rhs(mesh, geo, field).row(d == 2 ? 0 : 2).transpose();
        SolveReport rep;
        r.extra_potential.row(k) = solvers[static_cast<std::size_t>(half)]->solve(rhs, d == 2 ? "psi (null)" : "v_z (null)", &rep).transpose();
        if (k == half) sample[static_cast<std::size_t>(half)] = rep;
      }
    };
    int threads = 1;
#ifdef _OPENMP
    threads = omp_get_max_threads();
#endif
    // The even and the odd half side by side where there are two threads (hhd/concurrent.hpp).
    run_concurrently(threads > 1 ? 2 : 1, extra.count > 1 ? 2 : 1, [&](std::size_t half) { run_half(static_cast<int>(half)); });
    r.solves.push_back(sample[0]);  // one as a sample; the others share its set-up
    interpolate_hidden(mesh, r.extra_potential);
    r.seconds["null"] = since(t_extra);
  }
  systems.clear();
  L = SparseMatrix();  // not needed past the solves: its memory goes to the fields below
  interpolate_hidden(mesh, Eigen::Map<Eigen::MatrixXd>(r.u.data(), 1, r.u.size()));
  interpolate_hidden(mesh, r.v);
  r.seconds["solve"] = since(t0);
  r.peak_rss_gb["solve"] = peak_rss_gb();

  t0 = Clock::now();
  r.volume = geo.volume;
  r.grad_u = cell_gradient(mesh, geo, r.u);
  r.curl_v = cell_curl(mesh, geo, r.v);
  r.harmonic = xi - r.grad_u - r.curl_v;
  r.xi = std::move(xi);
  r.true_cell = Mask::Ones(mesh.cell_count());
  for (Eigen::Index t = 0; t < mesh.cell_count(); ++t)
    for (int k = 0; k <= d; ++k)
      if (mesh.is_virtual(mesh.cells(k, t))) r.true_cell(t) = 0;
  const auto products = part_products(r);
  fill_diagnostics(products[0], r.diagnostics.norms_all, r.diagnostics.cos_all, r.diagnostics.energy_gap_all);
  fill_diagnostics(products[1], r.diagnostics.norms_true, r.diagnostics.cos_true, r.diagnostics.energy_gap_true);
  r.diagnostics.quality = mesh::quality_stats(mesh);
  r.seconds["fields"] = since(t0);
  r.peak_rss_gb["fields"] = peak_rss_gb();
  return r;
}

Result decompose(const Input& input, const Options& options) {
  const Eigen::Index d = input.points.rows();
  if (d != 2 && d != 3) throw InputError("decompose: points must have 2 or 3 rows");
  if (input.displacement.rows() != d || input.displacement.cols() != input.points.cols())
    throw InputError("decompose: displacement must have the same shape as points");
  if (!input.points.allFinite() || !input.displacement.allFinite()) throw InputError("decompose: non-finite input value");
  if (input.points.cols() < d + 1)
    throw InputError("decompose: " + std::to_string(input.points.cols()) + " points; need at least " + std::to_string(d + 1));
  if (options.null_count < 0) throw InputError("decompose: the number of surrogates must be ≥ 0");
  Result out;
  out.field = options.field.kind;
  Eigen::MatrixXd displacement;
  if (options.field.kind == FieldKind::affine) {
    out.affine = fit_affine(input.points, input.displacement);
    displacement = subtract_affine(input.points, input.displacement, out.affine);
    out.affine_subtracted = true;
  } else {
    displacement = prepare_field(input.points, input.displacement, input.radii, options.field, &out.local_sigma);
  }
  // The surrogates keep the decomposed field's affine trend and permute the rest (hhd/field.hpp).
  std::optional<SurrogateModel> null_model;
  if (options.null_count > 0) null_model = surrogate_model(input.points, displacement, options.null_seed);
  auto t0 = Clock::now();
  const bool structured = options.virtual_nodes.enabled && d == 3 && options.padding_mesh == PaddingMesh::structured;
  VirtualOptions virtual_options = options.virtual_nodes;
  if (structured) virtual_options.jitter = 0;  // the Kuhn cells need the exact grid
  Padded padded = pad_with_virtual_nodes(input.points, displacement, virtual_options);
  const double pad_seconds = since(t0);
  const double pad_rss = peak_rss_gb();
  Eigen::VectorXd radii;
  if (options.mesh.kind == mesh::Kind::regular) {
    if (input.radii.size() != input.points.cols()) throw InputError("the regular triangulation needs a radius per node (column r)");
    // Virtual nodes get weight 0: they are only a scaffold for the boundary conditions.
    radii = Eigen::VectorXd::Zero(padded.points.cols());
    radii.head(input.points.cols()) = input.radii;
  }
  t0 = Clock::now();
  mesh::PaddedMesh glued;
  if (structured) glued = mesh::triangulate_padded(padded.points, radii, padded.is_virtual, padded.grid, options.mesh);
  const std::string& why = glued.why;
  if (glued.mesh) {
    out.mesh = std::move(*glued.mesh);
    out.mesh_report = glued.report;
    out.padded_mesh_report = glued.padded;
    out.padding_mesh = "structured";
  } else {
    out.mesh = mesh::triangulate(padded.points, radii, padded.is_virtual, options.mesh, &out.mesh_report);
    if (options.virtual_nodes.enabled) out.padding_mesh = structured ? "delaunay (fallback: " + why + ")" : "delaunay";
  }
  padded.grid = {};
  const double mesh_seconds = since(t0);
  const double mesh_rss = peak_rss_gb();
  out.nodal_displacement = std::move(padded.displacement);
  padded.points.resize(0, 0);
  out.padding_info = std::move(padded);
  t0 = Clock::now();
  Eigen::MatrixXd xi = cell_means(out.mesh, out.nodal_displacement);
  const double xi_seconds = since(t0);
  PotentialOnly extra;
  if (null_model) {
    extra.count = options.null_count;
    // Each surrogate is padded from its own values, as the field is.
    extra.cell_field = [&](int k) {
      const Padded p = pad_with_virtual_nodes(input.points, surrogate(*null_model, k), virtual_options);
      return cell_means(out.mesh, p.displacement);
    };
  }
  out.hhd = decompose_field(out.mesh, std::move(xi), options.solver, options.boundary, extra);
  out.hhd.seconds["virtual_nodes"] = pad_seconds;
  out.hhd.seconds["mesh"] = mesh_seconds;
  out.hhd.seconds["cell_field"] = xi_seconds;
  out.hhd.peak_rss_gb["virtual_nodes"] = pad_rss;
  out.hhd.peak_rss_gb["mesh"] = mesh_rss;
  return out;
}

}  // namespace gh::hhd

namespace gh::hhd {

DecomposeEstimate preflight(const Input& input, const Options& options, const GuardLimits& limits) {
  DecomposeEstimate e;
  const auto dim = input.points.rows();
  const auto n = input.points.cols();
  e.nodes = static_cast<double>(n);
  if (n > 0 && options.virtual_nodes.enabled) {
    const double d = options.virtual_nodes.distance, s = options.virtual_nodes.spacing;
    double outer = 1, inner = 1;
    for (Eigen::Index a = 0; a < dim; ++a) {
      const double length = input.points.row(a).maxCoeff() - input.points.row(a).minCoeff();
      outer *= std::floor((length + 2 * d) / s) + 1;
      inner *= std::max(0.0, std::floor(length / s) - 1);
    }
    e.virtual_nodes = std::max(0.0, outer - inner);
    e.nodes += e.virtual_nodes;
  }
  // Peak bytes per node of a 3D decomposition: 2.2 kB at the paper's padding (5.6 M nodes,
  // 12.5 GB, docs/performance.md), more at small sizes; the surrogates of the null model add their
  // potentials. 2D meshes have fewer cells per node.
  const double per_node = (dim == 3 ? 2600.0 : 1000.0) + 16.0 * options.null_count;
  e.memory_bytes = 64.0 * 1024 * 1024 + e.nodes * per_node;
  Guards g(limits);
  char detail[160];
  std::snprintf(detail, sizeof detail, "%.3g nodes: %lld true, %.3g virtual at spacing %g m out to %g m", e.nodes,
                static_cast<long long>(n), e.virtual_nodes, options.virtual_nodes.spacing, options.virtual_nodes.distance);
  g.memory("the decomposition", e.memory_bytes, detail);
  g.finish("hhd");
  return e;
}

}  // namespace gh::hhd
