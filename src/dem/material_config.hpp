#pragma once
// The [material] block of a specimen file and of a scenario file: one reader, so that both accept
// the same keys (docs/specimen.md and docs/scenario.md list them with units, defaults and ranges).
#include "core/config.hpp"
#include "core/guards.hpp"
#include "dem/material.hpp"

namespace gh::dem {

// Reads young, stiffness_ratio, friction_angle_deg, rolling_stiffness, rolling_limit, density,
// twisting into `material` and wall_young (default: the grains' young) into `wall`; keys that are
// absent keep the values passed in. Range problems are collected by the section's Config.
void read_material(ConfigSection& section, Material& material, WallMaterial& wall);

// Unit-slip guards of the [material] keys (core/guards.hpp): young and wall_young in Pa (not
// GPa or MPa), density in kg/m³ (not g/cm³).
void check_material_plausible(Guards& guards, const Material& material, const WallMaterial& wall);

}  // namespace gh::dem
