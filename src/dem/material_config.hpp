#pragma once
// The [material] block of a specimen file and of a scenario file: one field list (core/schema.hpp),
// so that both accept the same keys, and the checkpoint, the summaries and the reference
// (docs/reference.md) describe them the same way.
#include "core/guards.hpp"
#include "core/schema.hpp"
#include <string>

#include "dem/material.hpp"

namespace gh::dem {

// young, stiffness_ratio, friction_angle_deg, rolling_stiffness, rolling_limit, density,
// twisting of the grains, and wall_young (default: the grains' young) of the walls. M, W: Material
// and WallMaterial, const or not (schema visitors read or write them).
template <class V, class M, class W>
void material_fields(V& v, M& m, W& wall) {
  using schema::Key;
  v.number(Key{"young", "Pa", "E_c, the modulus of the grain contact: K_n = 2·E_c·R_A·R_B/(R_A+R_B) (eq. 3)", Range::positive()}, m.young);
  v.number(Key{"stiffness_ratio", "-", "ν_c = K_s/K_n (eq. 3)", Range::positive()}, m.stiffness_ratio);
  v.angle(Key{"friction_angle_deg", "deg", "μ, the inter-particle friction angle (eq. 4)", Range::half_open(0.0, 90.0)}, m.friction_angle);
  v.number(Key{"rolling_stiffness", "-", "β: K_r = β·K_s·R_A·R_B (eq. 6)", Range::non_negative()}, m.rolling_stiffness);
  v.number(Key{"rolling_limit", "-", "η: |M| ≤ η·(R_A+R_B)/2·|F_n| (eq. 7)", Range::non_negative()}, m.rolling_limit);
  v.number(Key{"density", "kg/m³", "ρ, the grains' density", Range::positive()}, m.density);
  v.flag(Key{"twisting", "-", "eq. 5 on the whole relative rotation increment (the paper); false: on its bending part only"}, m.twisting);
  v.number(Key{"twisting_stiffness", "-",
               "α_tw: a separate twisting spring K_tw = α_tw·K_s·R_A·R_B for the twist part of Δω (YADE's alphaKtw); 0: twist in eq. 5's "
               "one spring (the paper)",
               Range::non_negative()},
           m.twisting_stiffness);
  v.number(Key{"twisting_limit", "-", "η_tw: the separate spring's twisting moment stops at η_tw·r·|F_n|, r as for eq. 7 (YADE's etaTwist)",
               Range::non_negative()},
           m.twisting_limit);
  v.choice(Key{"rolling_limit_radius", "-",
               "r of eq. 7's limit |M| ≤ η·r·|F_n|: mean = (R_A+R_B)/2 (the paper), min = min(R_A, R_B) (YADE's CohFrictPhys)"},
           m.rolling_limit_radius, {{"mean", RollingLimitRadius::mean}, {"min", RollingLimitRadius::min}});
  v.choice(Key{"kinematics", "-",
               "relative velocity of eq. 2: contact_point = v_B + ω_B×c_B − v_A − ω_A×c_A (c to the contact point), "
               "yade = YADE's avoidGranularRatcheting: α·(v_B − v_A) − ω_B×R_B·n − ω_A×R_A·n, α = (R_A+R_B)/(R_A+R_B−U)"},
           m.kinematics, {{"contact_point", ContactKinematics::contact_point}, {"yade", ContactKinematics::yade}});
  v.choice(Key{"wall_stiffness", "-",
               "K_n of a sphere on a plate or wall: sphere_limit = 2·E_c·R (eq. 3, R_B → ∞), yade = E_c·R (YADE's wall contact)"},
           wall.stiffness, {{"sphere_limit", WallStiffness::sphere_limit}, {"yade", WallStiffness::yade}});
  v.number_or(Key{"wall_young", "Pa", "E_c of the plates, z walls and servo walls: K_n = 2·E_c·R (eq. 3, R_B → ∞)",
                  Range::positive(), schema::OnResume::fixed, "= young"},
              wall.young, m.young);
}

// What the [material] keys cannot be together ("" if nothing): a separate twisting spring needs
// its limit and twisting on.
std::string material_problem(const Material& material);

// Unit-slip guards of the [material] keys (core/guards.hpp): young and wall_young in Pa (not
// GPa or MPa), density in kg/m³ (not g/cm³).
void check_material_plausible(Guards& guards, const Material& material, const WallMaterial& wall);

}  // namespace gh::dem
