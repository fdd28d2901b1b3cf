#pragma once
// P1 / P0 finite-element operators on a SimplexMesh: hat-function gradients, the stiffness matrix,
// the weak divergence and weak curl of a piecewise-constant field, and gradients / curls of nodal
// P1 fields. See docs/hhd.md for the equations and sign conventions.
#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "core/geometry.hpp"
#include "mesh/simplex_mesh.hpp"

namespace gh::hhd {

// Compressed-row sparse matrix; all our matrices are symmetric, so it doubles as CSC.
using SparseMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

// Per-cell constants of the P1 basis: gradients(t)[k*dim + a] = ∂φ_k/∂x_a on cell t (φ_k the hat
// function of the cell's k-th node); volume(t) = |T| (> 0). The gradients are stored per cell, except
// for the mesh's patterned cells (SimplexMesh::cell_pattern: translates of a few reference cells),
// whose gradients and volume are those of their pattern: at the paper's padding 99 % of the cells,
// whose 12 doubles each would be 3.2 GB.
struct P1Geometry {
  int dim = 3;
  Eigen::VectorXd volume;              // T
  Eigen::MatrixXd grad;                // (dim*(dim+1)) × first_patterned: cells before the patterned ones
  Eigen::MatrixXd pattern_grad;        // (dim*(dim+1)) × patterns
  Eigen::Index first_patterned = 0;    // = T without patterned cells
  Mask pattern;  // pattern of cell first_patterned + i

  const double* gradients(Eigen::Index t) const {
    return t < first_patterned ? grad.col(t).data() : pattern_grad.col(pattern(t - first_patterned)).data();
  }
};

// Throws RuntimeFailure if a cell has non-positive volume (a broken mesh). `use_patterns` false
// stores every cell's own gradients even where the mesh has patterns (for checks).
P1Geometry p1_geometry(const mesh::SimplexMesh& mesh, bool use_patterns = true);

// L_ij = Σ_T |T| ∇φ_i·∇φ_j over all nodes (no boundary conditions applied). N × N, symmetric.
SparseMatrix stiffness(const mesh::SimplexMesh& mesh, const P1Geometry& geo);

// Fraction of off-diagonal entries of L (i ≠ j, structurally present) that are > 0, and the largest
// positive entry relative to the mean diagonal: the mesh's violation of the discrete maximum principle.
struct StiffnessSigns {
  double positive_offdiag_fraction = 0;
  double max_positive_over_mean_diag = 0;
};
StiffnessSigns stiffness_signs(const SparseMatrix& L);

// Weak divergence (Div ξ)_i = Σ_{T∋i} |T| ∇φ_i·ξ_T, size N. ξ is dim × T.
Eigen::VectorXd weak_divergence(const mesh::SimplexMesh& mesh, const P1Geometry& geo, const Eigen::MatrixXd& xi);

// Right-hand side of the vector-potential problem, b = Cᵀ M ξ:
//   3D: b_i = Σ_T |T| ξ_T × ∇φ_i (3 × N),       (= −Curl ξ of Hirani's Def. 9.3.1)
//   2D: b_i = Σ_T |T| (∇φ_i)ᵀ Jᵀ ξ_T (1 × N) with J(a) = (a_y, −a_x), i.e. Σ |T| (ξ_x ∂_yφ_i − ξ_y ∂_xφ_i).
Eigen::MatrixXd weak_curl_rhs(const mesh::SimplexMesh& mesh, const P1Geometry& geo, const Eigen::MatrixXd& xi);

// ∇u per cell for a nodal P1 scalar u (dim × T).
Eigen::MatrixXd cell_gradient(const mesh::SimplexMesh& mesh, const P1Geometry& geo, const Eigen::VectorXd& u);

// Curl of a nodal P1 potential per cell: 3D ∇×v (v is 3 × N); 2D J∇ψ = (∂_yψ, −∂_xψ) (v is 1 × N).
Eigen::MatrixXd cell_curl(const mesh::SimplexMesh& mesh, const P1Geometry& geo, const Eigen::MatrixXd& v);

// 3D: the curl–curl operator of P1 vector fields, (C v)_i = Σ_T |T| (∇×v)_T × ∇φ_i, i.e.
// weak_curl_rhs(cell_curl(v)) in one pass over the cells (threads accumulate into their own
// arrays, summed in thread order: the same bits for a given thread count). 3 × N.
Eigen::MatrixXd apply_curl_curl(const mesh::SimplexMesh& mesh, const P1Geometry& geo, const Eigen::MatrixXd& v);

// ξ_T = mean of the cell's nodal vectors (paper sec. 4.1). nodal is dim × N.
Eigen::MatrixXd cell_means(const mesh::SimplexMesh& mesh, const Eigen::MatrixXd& nodal);

// ⟨a, b⟩_M = Σ_T w_T |T| a_T·b_T with optional 0/1 cell weights (empty = all cells).
double mass_inner(const Eigen::VectorXd& volume, const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                  const Mask& cell_mask = {});

}  // namespace gh::hhd
