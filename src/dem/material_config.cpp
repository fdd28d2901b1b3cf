#include "dem/material_config.hpp"

#include "core/units.hpp"

namespace gh::dem {

void read_material(ConfigSection& mat, Material& m, WallMaterial& wall) {
  m.young = mat.number("young", m.young, Range::positive());
  m.stiffness_ratio = mat.number("stiffness_ratio", m.stiffness_ratio, Range::positive());
  m.friction_angle = mat.number("friction_angle_deg", m.friction_angle / kRadiansPerDegree, Range::half_open(0.0, 90.0)) * kRadiansPerDegree;
  m.rolling_stiffness = mat.number("rolling_stiffness", m.rolling_stiffness, Range::non_negative());
  m.rolling_limit = mat.number("rolling_limit", m.rolling_limit, Range::non_negative());
  m.density = mat.number("density", m.density, Range::positive());
  m.twisting = mat.boolean("twisting", m.twisting);
  // The walls' E_c (K_n = 2·E_c·R) follows the grains' unless given.
  wall.young = mat.number("wall_young", m.young, Range::positive());
}

void check_material_plausible(Guards& g, const Material& m, const WallMaterial& wall) {
  g.plausible("material.young", m.young, 1e6, 1e12, "Pa", Guards::pressure_slips(), "a grain's contact modulus E_c");
  g.plausible("material.wall_young", wall.young, 1e6, 1e13, "Pa", Guards::pressure_slips());
  g.plausible("material.density", m.density, 500, 2e4, "kg/m³", {{1e3, "g/cm³"}});
}

}  // namespace gh::dem
