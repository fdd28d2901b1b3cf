#pragma once
// The numerical watchdog of a compression test (scenario.hpp, WatchdogSpec; docs/scenario.md): a
// run stops with a RuntimeFailure that names the sphere, the limit and the likely cause instead of
// writing results of a broken state. The driver runs it before every time-series row and every
// checkpoint, so the last checkpoint on disk is always of a healthy state.
#include <string>
#include <vector>

#include "core/geometry.hpp"
#include "dem/engine.hpp"
#include "scenario/scenario.hpp"

namespace gh::scenario {

// NaN or Inf in a position or velocity, a pair overlap beyond watchdog.max_overlap of the smaller
// radius, and, while shearing (quasi-static is a requirement of the test, not of consolidation,
// where a cut specimen's grains fall into the gaps at its faces), kinetic energy above
// watchdog.max_kinetic_ratio × the elastic energy. `where` ends each message (" at shear step …").
void check_health(const dem::Engine& engine, const WatchdogSpec& limits, bool shearing, const std::string& where);

// A sphere beyond the walls normal to the axes in `walls_on` of `box` (by more than its radius),
// described for the error message; empty if none. The lateral boundary checks its own faces.
std::string sphere_outside(const dem::Spheres& spheres, const Box& box, const std::vector<int>& walls_on);

}  // namespace gh::scenario
