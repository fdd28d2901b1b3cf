#pragma once
// Homogeneous-Dirichlet solves of the P1 stiffness matrix: L_FF x_F = b_F with x = 0 on the fixed
// nodes. One Solver is set up per Dirichlet set and reused for every right-hand side that shares it
// (2D: u and ψ; 3D: only u, since each vector-potential component has its own set on a box).
#include <Eigen/Core>
#include <memory>
#include <string>

#include "core/geometry.hpp"
#include "hhd/operators.hpp"

namespace gh::hhd {

enum class SolverKind {
  automatic,  // direct up to direct_limit free unknowns, AMG-PCG above
  direct,     // CHOLMOD supernodal Cholesky
  amg,        // hypre BoomerAMG-preconditioned CG
};

struct SolverOptions {
  SolverKind kind = SolverKind::automatic;
  Eigen::Index direct_limit_3d = 30000;   // CHOLMOD fill grows like N^{4/3} in 3D (docs/performance.md, HHD section)
  Eigen::Index direct_limit_2d = 400000;  // and like N log N in 2D
  double tolerance = 1e-10;               // AMG-PCG: ‖b − Ax‖₂ ≤ tolerance ‖b‖₂
  // The null model's surrogates (decompose_field's PotentialOnly fields) are solved to this looser
  // tolerance: they only set a detection threshold, a quantile of their extrema's persistences.
  // At 1e-6 the surrogates' v_z differ from the 1e-10 solves by < 1e-4 of their range (test:
  // NullModel.LooserToleranceKeepsTheThreshold) in about half the iterations (docs/performance.md).
  double null_tolerance = 1e-6;
  int max_iterations = 1000;
  // Systems solved at the same time (3D: u, v_x, v_y, v_z): 0 = OpenMP's thread count, 1 = one
  // after the other. The AMG setups (and CHOLMOD) still run one at a time, the AMG solves overlap;
  // the results are the same as one after the other (docs/hhd.md, "Solvers").
  int concurrent_systems = 0;
  // 3D: after the per-component solves, PCG on the exact curl–curl normal equations of
  // min ‖∇×v − ξ‖² (same Dirichlet sets), preconditioned by the component solvers: makes ∇×v ⟂ h
  // to solver tolerance instead of O(h²) (docs/hhd.md, "Exact curl–curl refinement"). Off by
  // default: on sliver-rich specimen meshes it needs ≈300 iterations (≈6× the command's time at
  // 56 000 nodes). Always on with the hull conditions.
  bool curl_curl_refinement = false;
};

// Whether a system with `free_unknowns` goes to AMG-PCG (else CHOLMOD).
bool uses_amg(const SolverOptions& options, Eigen::Index free_unknowns, int dim);

// How many systems decompose_field may solve at once: `options.concurrent_systems` (0: OpenMP's
// thread count) capped by `systems`; 1 without an AMG system (CHOLMOD runs one at a time) and
// where MPI cannot take calls from several threads.
int concurrent_systems(const SolverOptions& options, int systems, bool any_amg);

// What one solve did (reported in summary.json).
struct SolveReport {
  std::string name;      // "u", "psi", "v_x", ...
  std::string method;    // "cholmod" or "boomeramg-pcg"
  Eigen::Index unknowns = 0;
  int iterations = 0;    // 0 for the direct solver
  double relative_residual = 0;  // ‖b − Ax‖₂ / ‖b‖₂, recomputed here for both methods
  double setup_seconds = 0;      // factorisation or AMG setup (0 when reused)
  double solve_seconds = 0;
};

class DirichletSolver {
 public:
  // `fixed` (size N): 1 where x is held at 0. Nodes whose row in L is empty must be fixed.
  DirichletSolver(const SparseMatrix& L, const Mask& fixed,
                  int dim, const SolverOptions& options);
  ~DirichletSolver();
  DirichletSolver(const DirichletSolver&) = delete;
  DirichletSolver& operator=(const DirichletSolver&) = delete;

  // Solves for the full-length x (zeros on fixed nodes). Throws RuntimeFailure if the iterative
  // solver does not reach 100 × tolerance.
  Eigen::VectorXd solve(const Eigen::VectorXd& b, const std::string& name, SolveReport* report);

  Eigen::Index unknowns() const { return free_count_; }

  // The relative residual of the following iterative solves (the direct solver ignores it).
  void set_tolerance(double tolerance);

  // An approximate inverse of L_FF applied to the full-length b (fixed entries ignored, zero in the
  // result): exact for CHOLMOD, one AMG V-cycle otherwise. A fixed symmetric positive definite
  // operator, so usable as a CG preconditioner.
  Eigen::VectorXd precondition(const Eigen::VectorXd& b);

  struct Backend;  // CHOLMOD or hypre, defined in solve.cpp

 private:
  Eigen::VectorXd free_part(const Eigen::VectorXd& b) const;     // b on the free nodes (reduced order)
  Eigen::VectorXd full_length(const Eigen::VectorXd& xf) const;  // back to N, zeros on the fixed nodes
  std::unique_ptr<Backend> backend_;
  Eigen::VectorXi free_index_;  // N → reduced index or −1
  Eigen::Index free_count_ = 0;
  double setup_seconds_ = 0;
  bool setup_reported_ = false;
  std::string method_;
  SolverOptions options_;
};

// Extracts L_FF for the nodes with free_index ≥ 0 (renumbered by free_index).
SparseMatrix reduce(const SparseMatrix& L, const Eigen::VectorXi& free_index, Eigen::Index free_count);

}  // namespace gh::hhd
