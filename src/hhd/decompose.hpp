#pragma once
// Discrete Helmholtz–Hodge decomposition (Tong, Lombeyda, Hirani & Desbrun 2003) of a
// piecewise-constant field on a simplicial mesh:  ξ = ∇u + ∇×v + h,
//   u  ∈ P1, u = 0 on the boundary, minimising ‖∇u − ξ‖²_M;
//   v  ∈ P1 (2D: scalar ψ, ∇×ψ := (∂_yψ, −∂_xψ); 3D: vector), minimising ‖∇×v − ξ‖²_M under the
//      normal–parallel conditions ∇×v·n = 0 (2D: ψ = 0; 3D: n×v = 0, imposed per component on the
//      box faces — see docs/hhd.md for why the naive v = 0 is wrong);
//   h  = ξ − ∇u − ∇×v per cell.
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/geometry.hpp"
#include "core/guards.hpp"
#include "hhd/affine.hpp"
#include "hhd/field.hpp"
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
  Mask face_axes;
  double rms_normal_angle_deg = 0;  // area-weighted RMS angle between facet normals and their axis
};
BoxBoundary classify_box_boundary(const mesh::SimplexMesh& mesh);

// Dirichlet sets: u (and 2D ψ) fixed on every boundary node; 3D v_a fixed on the nodes that lie on a
// face whose axis is not a (there v_a is tangential), free on the a-faces (natural condition).
// Nodes in no cell are always fixed.
Mask dirichlet_scalar(const mesh::SimplexMesh& mesh);
Mask dirichlet_vector_component(const mesh::SimplexMesh& mesh,
                                                                          const BoxBoundary& box, int axis);

// The admissible set of a 3D vector potential v ∈ (P1)³ under n×v = 0. Component a of node i is
// free unless fixed[a](i); a node with normal_dof(i) = 1 instead carries one unknown along its unit
// normal (v_i = α_i n_i: the tangential part vanishes, the normal part is free).
struct VectorPotentialSpace {
  std::array<Mask, 3> fixed;
  Mask normal_dof;  // empty on a box
  Eigen::Matrix3Xd normal;                                    // unit normals where normal_dof (else 0)
  void project(Eigen::MatrixXd& w) const;  // onto the admissible set (3 × N, in place)
  Eigen::Index unknowns() const;
};
// The box conditions: fixed[a] = dirichlet_vector_component(mesh, box, a), no normal unknowns.
VectorPotentialSpace box_space(const mesh::SimplexMesh& mesh, const BoxBoundary& box);
// A general hull: each boundary node's normal is the area-weighted mean of its facets' outward
// normals; a node with a facet turned more than `crease_angle` [rad] away from it (an edge or a
// corner of the hull) gets v = 0, every other boundary node v = α n. Nodes in no cell are fixed.
VectorPotentialSpace hull_space(const mesh::SimplexMesh& mesh, double crease_angle);

// How n×v = 0 is imposed in 3D. box: per component on the faces of an axis-aligned box (the
// padded grid's boundary; the specimen's hull approximately), solved as three Poisson problems
// and refined. hull: on any hull, with vertex normals (hull_space), by the curl–curl PCG alone.
enum class VectorBoundary { box, hull };
struct BoundaryOptions {
  VectorBoundary vector = VectorBoundary::box;
  double hull_crease_angle = 30.0 * M_PI / 180.0;  // [rad], see hull_space
};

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
  Mask true_cell;  // T: 1 if no node is virtual
  Diagnostics diagnostics;
  std::vector<SolveReport> solves;
  // The out-of-plane potential (3D v_z, 2D ψ) of each further field (PotentialOnly), count × N.
  Eigen::MatrixXd extra_potential;
  std::map<std::string, double> seconds;  // stage timings
  std::map<std::string, double> peak_rss_gb;  // process peak RSS (VmHWM) at the end of each stage, GB
};

// Further fields decomposed on the same mesh with the same solver set-up, of which only the
// out-of-plane potential is solved for and kept (3D v_z, 2D ψ): the null model's surrogates, for
// which only the right-hand side differs. cell_field(k) returns field k per cell (dim × T); it is
// called once per field, one at a time, so that only one is held. Not available with the curl–curl
// refinement or the hull conditions (there v_z is coupled to v_x and v_y): InputError.
struct PotentialOnly {
  int count = 0;
  std::function<Eigen::MatrixXd(int)> cell_field;
};

// Decomposes a given per-cell field ξ (dim × T) on a given mesh. ξ ends up in the result (as
// Decomposition::xi): pass it with std::move to hand its memory over instead of copying it.
Decomposition decompose_field(const mesh::SimplexMesh& mesh, Eigen::MatrixXd xi, const SolverOptions& solver,
                             const BoundaryOptions& boundary = {}, const PotentialOnly& extra = {});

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
  BoundaryOptions boundary;
  FieldOptions field;  // raw by default: the paper decomposes the raw increments
  // Null model (hhd/field.hpp): this many surrogates of the decomposed field, seeds null_seed + k;
  // their out-of-plane potentials end up in Decomposition::extra_potential.
  int null_count = 0;
  std::uint64_t null_seed = 1;
};
struct Result {
  mesh::SimplexMesh mesh;              // true nodes first (input order), then virtual nodes
  Eigen::MatrixXd nodal_displacement;  // dim × N_all: the decomposed nodal field (after affine removal)
  mesh::TriangulateReport mesh_report;
  std::string padding_mesh = "none";   // "structured", "delaunay", or "delaunay (fallback: …)"
  mesh::PaddedMeshReport padded_mesh_report;
  Padded padding_info;                 // counts and grid size (points/displacement moved into mesh)
  FieldKind field = FieldKind::raw;
  bool affine_subtracted = false;  // field affine: the fit below was subtracted
  AffineFit affine;
  double local_sigma = 0;          // field local: the σ used [m]
  Decomposition hhd;
};

// Throws InputError for bad input (shapes, non-finite values, degenerate or duplicate points).
Result decompose(const Input& input, const Options& options);

// The size of a decomposition, estimated before it starts: true nodes plus the padding grid's
// nodes (the padded box's grid less the specimen's), and the memory they need. InputError when
// the estimate exceeds the limit (a padding spacing in mm instead of m).
struct DecomposeEstimate {
  double nodes = 0, virtual_nodes = 0;
  double memory_bytes = 0;
};
DecomposeEstimate preflight(const Input& input, const Options& options, const GuardLimits& limits);

}  // namespace gh::hhd
