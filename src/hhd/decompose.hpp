#pragma once
// Discrete Helmholtz–Hodge decomposition (Tong, Lombeyda, Hirani & Desbrun 2003) of a
// piecewise-constant field on a simplicial mesh:  ξ = ∇u + ∇×v + h,
//   u  ∈ P1, u = 0 on the boundary, minimising ‖∇u − ξ‖²_M;
//   v  ∈ P1 (2D: scalar ψ, ∇×ψ := (∂_yψ, −∂_xψ); 3D: vector), minimising ‖∇×v − ξ‖²_M under the
//      normal–parallel conditions ∇×v·n = 0 (2D: ψ = 0; 3D: n×v = 0, imposed per component on the
//      box faces — see docs/hhd.md for why the naive v = 0 is wrong);
//   h  = ξ − ∇u − ∇×v per cell.
#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "hhd/affine.hpp"
#include "hhd/operators.hpp"
#include "hhd/padding.hpp"
#include "hhd/solve.hpp"
#include "mesh/quality.hpp"
#include "mesh/simplex_mesh.hpp"
#include "mesh/triangulate.hpp"

namespace gh::hhd {

// Boundary nodes sorted by the box faces they lie on. A boundary facet belongs to the axis a with
// the largest |n_a| of its outward normal; face_axes(i) has bit a set if node i is on such a facet.
struct BoxBoundary {
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1> face_axes;
  double rms_normal_angle_deg = 0;  // area-weighted RMS angle between facet normals and their axis
};
BoxBoundary classify_box_boundary(const mesh::SimplexMesh& mesh);

// Dirichlet sets: u (and 2D ψ) fixed on every boundary node; 3D v_a fixed on the nodes that lie on a
// face whose axis is not a (there v_a is tangential), free on the a-faces (natural condition).
// Nodes in no cell are always fixed.
Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1> dirichlet_scalar(const mesh::SimplexMesh& mesh);
Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1> dirichlet_vector_component(const mesh::SimplexMesh& mesh,
                                                                          const BoxBoundary& box, int axis);

struct Orthogonality {  // ⟨a,b⟩_M / (‖a‖ ‖b‖)
  double gradu_curlv = 0, gradu_h = 0, curlv_h = 0;
};
struct PartNorms {  // sqrt(Σ_T |T| |·|²)
  double xi = 0, gradu = 0, curlv = 0, h = 0;
};
struct Diagnostics {
  PartNorms norms_all, norms_true;      // over all cells / over true cells (no virtual node)
  Orthogonality cos_all, cos_true;
  double energy_gap_all = 0;            // (‖ξ‖² − ‖∇u‖² − ‖∇×v‖² − ‖h‖²)/‖ξ‖²
  double energy_gap_true = 0;
  StiffnessSigns stiffness;
  mesh::QualityStats quality;
  double box_rms_normal_angle_deg = 0;  // 3D only
};

struct Decomposition {
  Eigen::VectorXd u;          // N
  Eigen::MatrixXd v;          // 2D: 1 × N (ψ); 3D: 3 × N
  Eigen::MatrixXd xi;         // dim × T (the input field)
  Eigen::MatrixXd grad_u;     // dim × T
  Eigen::MatrixXd curl_v;     // dim × T
  Eigen::MatrixXd harmonic;   // dim × T
  Eigen::VectorXd volume;     // T
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1> true_cell;  // T: 1 if no node is virtual
  Diagnostics diagnostics;
  std::vector<SolveReport> solves;
  std::map<std::string, double> seconds;  // stage timings
  std::map<std::string, double> peak_rss_gb;  // process peak RSS (VmHWM) at the end of each stage, GB
};

// Decomposes a given per-cell field ξ (dim × T) on a given mesh.
Decomposition decompose_field(const mesh::SimplexMesh& mesh, const Eigen::MatrixXd& xi, const SolverOptions& solver);

// Whole pipeline on nodal data.
struct Input {
  Eigen::MatrixXd points;        // dim × N, metres
  Eigen::MatrixXd displacement;  // dim × N, metres (the increment to decompose)
  Eigen::VectorXd radii;         // N, metres; needed for the regular triangulation only
};
// How the padding (3D) is meshed. structured: Delaunay of the true nodes and the grid nodes around
// them only, Kuhn tetrahedra of the exact grid elsewhere (mesh::triangulate_padded; the jitter is
// not applied). delaunay: one Delaunay triangulation of all nodes, jittered grid (the former mesh).
enum class PaddingMesh { structured, delaunay };

struct Options {
  VirtualOptions virtual_nodes;
  PaddingMesh padding_mesh = PaddingMesh::structured;
  mesh::TriangulateOptions mesh;
  SolverOptions solver;
  bool subtract_affine = false;  // off by default: the paper decomposes the raw increments
};
struct Result {
  mesh::SimplexMesh mesh;              // true nodes first (input order), then virtual nodes
  Eigen::MatrixXd nodal_displacement;  // dim × N_all: the decomposed nodal field (after affine removal)
  mesh::TriangulateReport mesh_report;
  std::string padding_mesh = "none";   // "structured", "delaunay", or "delaunay (fallback: …)"
  mesh::PaddedMeshReport padded_mesh_report;
  Padded padding_info;                 // counts and grid size (points/displacement moved into mesh)
  bool affine_subtracted = false;
  AffineFit affine;
  Decomposition hhd;
};

// Throws InputError for bad input (shapes, non-finite values, degenerate or duplicate points).
Result decompose(const Input& input, const Options& options);

}  // namespace gh::hhd
