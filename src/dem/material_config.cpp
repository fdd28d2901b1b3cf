#include "dem/material_config.hpp"

namespace gh::dem {

std::string material_problem(const Material& m) {
  if (m.twisting_stiffness > 0 && !(m.twisting_limit > 0))
    return "material.twisting_stiffness > 0 (a separate twisting spring) needs material.twisting_limit > 0";
  if (m.twisting_stiffness > 0 && !m.twisting) return "material.twisting_stiffness > 0 needs material.twisting = true";
  if (m.twisting_limit > 0 && !(m.twisting_stiffness > 0))
    return "material.twisting_limit applies to a separate twisting spring: set material.twisting_stiffness > 0 too";
  return {};
}

void check_material_plausible(Guards& g, const Material& m, const WallMaterial& wall) {
  g.plausible("material.young", m.young, 1e6, 1e12, "Pa", Guards::pressure_slips(), "a grain's contact modulus E_c");
  g.plausible("material.wall_young", wall.young, 1e6, 1e13, "Pa", Guards::pressure_slips());
  g.plausible("material.density", m.density, 500, 2e4, "kg/m³", {{1e3, "g/cm³"}});
}

}  // namespace gh::dem
