#pragma once
// What a scenario will ask of the machine, checked before anything is allocated or written
// (docs/scenario.md "Checks before a run"): the specimen is read and cut, the time step, inertial
// number and memory are estimated, and values far outside a sand test's range (a unit slip:
// young in GPa, confining_stress in kPa, a sub_box in mm) are refused with the likely mistake named.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/guards.hpp"
#include "scenario/scenario.hpp"
#include "specimen/packing.hpp"

namespace gh::scenario {

struct RunEstimate {
  std::size_t spheres = 0;
  double d50 = 0.0;              // mass-median diameter [m]
  double time_step = 0.0;        // [s]
  double strain_rate = 0.0;      // [1/s]
  double inertial_number = 0.0;  // [-]
  std::int64_t shear_steps = 0;  // steps from ε1 = 0 to the final strain
  std::size_t membrane_cells = 0;
  double memory_bytes = 0.0;     // estimated peak of the run
  std::vector<std::string> warnings;
};

// The specimen of a scenario: the packing, cut to specimen.sub_box when given (spheres wholly
// inside it; the cut becomes the walls). InputError for an unreadable packing or fewer than 10
// spheres.
specimen::Packing load_specimen(const Scenario& s);

// The memory a run of `spheres` needs without a membrane (engine state, contacts, neighbour lists,
// the snapshot windows: the strain window and `increment_steps` step windows) [bytes].
double run_memory_bytes(std::size_t spheres, std::size_t increment_steps);

// Reads the specimen and checks the scenario against it: InputError listing every refusal.
RunEstimate preflight(const Scenario& s, const GuardLimits& limits);
// The same for a specimen already loaded.
RunEstimate preflight(const Scenario& s, const specimen::Packing& specimen, const GuardLimits& limits);

}  // namespace gh::scenario
