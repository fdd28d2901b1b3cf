#pragma once
// The micromechanics of a snapshot from its contact list (io/contacts_csv.hpp, written by runs with
// `output.contacts = true`): the Love–Weber stress averaged over the snapshot's box and the
// contact-normal fabric (dem/micromechanics.hpp has the formulas). Compression positive.
#include <Eigen/Core>
#include <cstddef>

#include "analysis/cell_maps.hpp"
#include "analysis/snapshot.hpp"
#include "dem/engine.hpp"
#include "io/contacts_csv.hpp"

namespace gh::analysis {

struct Micromechanics {
  Eigen::Matrix3d stress = Eigen::Matrix3d::Zero();  // Love–Weber over the box volume [Pa]
  Eigen::Matrix3d fabric = Eigen::Matrix3d::Zero();  // of the sphere–sphere contacts
  double anisotropy = 0.0;                           // a_1 − a_3 (2D: a_1 − a_2)
  std::size_t sphere_contacts = 0, wall_contacts = 0, external_loads = 0;
};

// The table's contacts with the snapshot's sphere indices (a pair's force is the one on b; walls and
// external loads have b = −1). InputError naming `source` when a contact names a sphere id the
// snapshot does not hold.
std::vector<dem::ContactForce> contact_forces(const Snapshot& snapshot, const io::ContactTable& contacts,
                                              const std::string& source);

// Over the snapshot's box; `contacts` = contact_forces(snapshot, table, …).
Micromechanics micromechanics(const Snapshot& snapshot, const io::ContactTable& table,
                              const std::vector<dem::ContactForce>& contacts);

// The same measures in the averaging cells of `maps` (its grid, cell size and slice): the spheres
// whose centre lies in a cell, with all their contacts (as the coordination map). Stress: Love–Weber
// over the cell's whole volume a·a·t, σ = Σ_p σ_p·V_p / (a²t); fabric: F = Σ n⊗n / count over the
// sphere–sphere contacts of those spheres. NaN where the coordination map is NaN (no centre, or
// outside the grains' envelope). nx × ny arrays like CellMaps'.
// In 2D (a layer: σ_zz = 0) p and q are the in-plane ones, (σ_1 + σ_3)/2 and σ_1 − σ_3, and the
// anisotropy is 4·(F_1 − F_2) (dem/micromechanics.hpp).
struct MicromechanicsMaps {
  Eigen::ArrayXXd mean_stress;         // p = tr σ / 3 [Pa]; 2D: (σ_xx + σ_yy)/2
  Eigen::ArrayXXd deviator_stress;     // q = sqrt(3/2 · s:s), s = σ − p·I [Pa]; 2D: σ_1 − σ_3
  Eigen::ArrayXXd stress_direction;    // major principal stress in the x–y plane, from +x [rad], (−π/2, π/2]
  Eigen::ArrayXXd fabric_anisotropy;   // a_1 − a_3, as Micromechanics::anisotropy
  Eigen::ArrayXXd fabric_direction;    // major principal direction of F in the x–y plane, from +x [rad]
};
MicromechanicsMaps micromechanics_maps(const Snapshot& snapshot, const std::vector<dem::ContactForce>& contacts,
                                       const CellMaps& maps);

// The angle from +x of the major principal axis of the x–y block of a symmetric tensor,
// ½·atan2(2·T_xy, T_xx − T_yy), in (−π/2, π/2].
double in_plane_direction(const Eigen::Matrix3d& t);

// The strong force network (Radjai et al. 1998): the sphere–sphere contacts whose normal force
// f_n = f·n (compression positive) exceeds the mean over all sphere–sphere contacts, as segments
// between the two centres.
struct ForceNetwork {
  Eigen::Matrix3Xd from, to;    // centres of a and b [m]
  Eigen::RowVectorXd normal_force;  // f_n of each strong contact [N]
  double mean_normal_force = 0.0;   // over all sphere–sphere contacts [N]
  std::size_t sphere_contacts = 0;  // all of them
};
ForceNetwork strong_force_network(const Snapshot& snapshot, const std::vector<dem::ContactForce>& contacts);

}  // namespace gh::analysis
