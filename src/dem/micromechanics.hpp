#pragma once
// Micromechanical measures of a packing's contacts (docs/analysis.md, "Micromechanics"): the
// Love–Weber stress and the contact-normal fabric. Compression positive, as the time series' σ.
//
// Love–Weber: the mean stress of a volume V holding spheres p with contacts c at points x_c and
// forces f_c on p is σ = −(1/V) Σ_p Σ_c (x_c − x_p) ⊗ f_c, symmetrised. A sphere–sphere contact
// counts for both its spheres (together: the branch vector x_b − x_a times the force on b), a wall
// contact for its sphere alone. In static equilibrium (no net force on any sphere)
// the volume average equals the stress the boundary applies (tested against the walls' σ).
//
// Fabric: F = (1/N_c) Σ_c n_c ⊗ n_c over the sphere–sphere contacts (trace 1; I/3 if isotropic)
// and the anisotropy a = a_1 − a_3 of the second-order contact-normal density
// φ(n) = (1 + a_ij n_i n_j)/4π, a_ij = (15/2)·F'_ij (F' = F − I/3): 0 for an isotropic fabric,
// 7.5 for contacts along one axis. In 2D (a layer in plane motion: every normal in the x–y plane)
// the density on the circle is φ(n) = (1 + a_ij n_i n_j)/2π, a_ij = 4·F'_ij (F' = F − I₂/2 of the
// x–y block), and a = a_1 − a_2 = 4·(F_1 − F_2): 0 for a square lattice, 4 for contacts along one
// axis; Rothenburg & Bathurst's a of φ(θ) = (1 + a·cos 2(θ − θ_a))/2π is half of it.
#include <Eigen/Core>
#include <vector>

#include "dem/engine.hpp"

namespace gh::dem {

// −(1/V) Σ (x_c − x_p) ⊗ f_c over every contact of `contacts` (both spheres of a pair, the sphere
// of a wall contact or of an external load: any b < 0), symmetrised [Pa]. `centres`: the spheres'
// centres, indexed by the contacts' a and b.
Eigen::Matrix3d love_weber_stress(const Vec3Array& centres, const std::vector<ContactForce>& contacts, double volume);

// The same per sphere, over its own solid volume 4/3·π·R³ (columns: the 9 entries, row-major).
Eigen::Matrix<double, 9, Eigen::Dynamic> sphere_stresses(const Vec3Array& centres, const Eigen::VectorXd& radii,
                                                         const std::vector<ContactForce>& contacts);

// F over the sphere–sphere contacts (zero if there are none).
Eigen::Matrix3d fabric_tensor(const std::vector<ContactForce>& contacts);

// a_1 − a_3 of the second-order density: (15/2)·(F_max − F_min) in 3D; in 2D (`dimension` 2)
// 4·(F_1 − F_2) of the x–y block. 0 for an isotropic fabric.
double fabric_anisotropy(const Eigen::Matrix3d& fabric, int dimension = 3);

}  // namespace gh::dem
