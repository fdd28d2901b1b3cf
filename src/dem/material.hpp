#pragma once
// Material constants of the paper's contact law (Kozicki & Tejchman, eqs. 1–8) and the pair
// stiffness rules derived from them. SI units; angles in radians.
#include <cmath>

namespace gh::dem {

// The radius r of eq. 7's limit |M| ≤ η·r·|F_n| (docs/physics.md, "The law's open choices").
enum class RollingLimitRadius {
  mean,  // r = (R_A + R_B)/2: the paper's eq. 7
  min,   // r = min(R_A, R_B): YADE's CohFrictPhys (maxRollPl), with which the paper's runs were made
};

// K_n of a sphere on a rigid wall.
enum class WallStiffness {
  sphere_limit,  // K_n = 2·E_c·R: eq. 3 with R_B → ∞
  yade,          // K_n = E_c·R: YADE's wall contact (the harmonic mean of eq. 3 with the wall given the sphere's R)
};

// The relative velocity of the contact points that loads the shear spring (eq. 2).
enum class ContactKinematics {
  contact_point,  // v_B + ω_B×c_B − v_A − ω_A×c_A with the branches c = ±(R − U/2)·n to the contact point
  yade,           // YADE's default (avoidGranularRatcheting, McNamara et al.): α·(v_B − v_A) − ω_B×R_B·n − ω_A×R_A·n,
                  // α = (R_A+R_B)/(R_A+R_B−U)
};

struct Material {
  double young = 0.3e9;             // E_c: modulus of elasticity of the grain contact [Pa]
  double stiffness_ratio = 0.3;     // ν_c = K_s / K_n (eq. 3) [-]
  double friction_angle = 18.0 * M_PI / 180.0;  // μ: inter-particle friction angle [rad] (eq. 4)
  double rolling_stiffness = 0.7;   // β: K_r = β·K_s·R_A·R_B (eq. 6) [-]
  double rolling_limit = 0.4;       // η: |M| ≤ η·(R_A+R_B)/2·|F_n| (eq. 7) [-]
  double density = 2550.0;          // ρ [kg/m³]
  // Eq. 5 acts on the whole relative rotation increment Δω (the paper). With `twisting` off only
  // the bending part (Δω minus its component along the contact normal) loads the moment spring.
  bool twisting = true;
  // A separate twisting spring and limit (YADE's alphaKtw, etaTwist), with `twisting` on and
  // twisting_stiffness > 0: the twist part of Δω (along n) loads K_tw = α_tw·K_s·R_A·R_B and its
  // moment stops at η_tw·r·|F_n| (r as for eq. 7); K_r and eq. 7 then act on the bending part only.
  double twisting_stiffness = 0.0;  // α_tw [-]; 0: twist in eq. 5's one spring (the paper)
  double twisting_limit = 0.0;      // η_tw [-]; > 0 with a separate spring
  RollingLimitRadius rolling_limit_radius = RollingLimitRadius::mean;
  ContactKinematics kinematics = ContactKinematics::contact_point;
};

// Wall material: a rigid plane. Its stiffness is the R_wall → ∞ limit of eq. 3.
struct WallMaterial {
  double young = 0.3e9;          // E_c used with the sphere's radius: K_n = 2·E_c·R
  double stiffness_ratio = 0.3;  // K_s = ν_c·K_n
  double friction_angle = 0.0;   // the paper's plates, walls and membrane are frictionless
  WallStiffness stiffness = WallStiffness::sphere_limit;
};

// Eq. 3 for two spheres: K_n = E_c·2·R_A·R_B/(R_A+R_B); S is double or Lanes (core/lanes.hpp).
template <class S>
inline S normal_stiffness(double young, const S& ra, const S& rb) { return young * 2.0 * ra * rb / (ra + rb); }
// Eq. 3, R_B → ∞: K_n = 2·E_c·R_A; or YADE's E_c·R_A.
inline double wall_normal_stiffness(double young, double r, WallStiffness rule = WallStiffness::sphere_limit) {
  return (rule == WallStiffness::yade ? 1.0 : 2.0) * young * r;
}

}  // namespace gh::dem
