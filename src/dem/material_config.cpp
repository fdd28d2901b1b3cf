#include "dem/material_config.hpp"

namespace gh::dem {

void check_material_plausible(Guards& g, const Material& m, const WallMaterial& wall) {
  g.plausible("material.young", m.young, 1e6, 1e12, "Pa", Guards::pressure_slips(), "a grain's contact modulus E_c");
  g.plausible("material.wall_young", wall.young, 1e6, 1e13, "Pa", Guards::pressure_slips());
  g.plausible("material.density", m.density, 500, 2e4, "kg/m³", {{1e3, "g/cm³"}});
}

}  // namespace gh::dem
