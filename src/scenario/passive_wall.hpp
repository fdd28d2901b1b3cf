#pragma once
// The 2D passive earth pressure test (issue 24; docs/scenario.md, "Passive wall"): the authors'
// earlier study. A layer of spheres in plane motion fills a box under gravity (−y); its left wall
// (x−), rigid and frictionless or rough, is translated horizontally into the fill at a constant
// speed; the force on it against its displacement gives the earth pressure coefficient
//   K = 2·E / (γ·H²),   E the horizontal force per unit depth, γ the fill's unit weight, H its height,
// and K_p its peak, which Rankine's theory gives as (1 + sin φ)/(1 − sin φ) for a frictionless wall.
//
// Stages (each resumable from checkpoint.bin):
//   1. unload: the packing (made by `grainhodge specimen` under its σc) is brought down to the
//      stress of its own weight: the top wall and both side walls are servo walls whose stress
//      falls geometrically from the stress found on them to the mean overburden γ·H/2 over
//      preparation.unload_steps steps (a packing released at once from 200 kPa would burst);
//   2. settle: the top wall removed, the side walls fixed, until the unbalanced force ratio is
//      below preparation.unbalanced: the fill at rest under gravity (K0 state);
//   3. push: the left wall moves into the fill at v; displacements and rotations count from here.
// Outputs: timeseries.csv (one row every output.interval of u/H), snapshots/u_<u/H>.csv (the
// snapshot format of the compression test, whose `eps1` field holds u/H here) with the ParaView
// series, run.log, summary.json.
// Under mpiexec (RunOptions::mpi) it runs on every rank through scenario/ranked_engine.hpp, its
// files those of one process byte for byte.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/guards.hpp"
#include "core/json.hpp"
#include "dem/material.hpp"
#include "scenario/compression_test.hpp"
#include "scenario/scenario.hpp"

namespace gh::scenario {

struct PassiveWallScenario {
  std::string source;              // file it came from, for messages
  std::filesystem::path packing;   // a 2D packing (`dimension = 2`): its box is the granular box
  dem::Material material;          // the grains (the paper's constants unless overridden)
  dem::WallMaterial wall_material;  // the floor, the far wall and the top wall of the unloading
  // The moving wall: a plane (frictionless, or with a friction angle), or a column of touching
  // grains that neither roll nor slide relative to it (kinematically driven, interacting with the
  // fill through the grains' own law: friction and rolling resistance) — the authors' very rough
  // wall, which a plane cannot be because spheres roll on it (walls carry no contact moment).
  enum class Wall { plane, grains } wall = Wall::plane;
  double wall_friction_angle = 0.0;  // of the plane [rad]; 0: frictionless (Rankine's case)
  double wall_grain_diameter = 0.0;  // of the column's grains [m]; 0: d50 of the packing
  // The floor's friction with the grains (all stages); the far wall stays frictionless.
  double floor_friction_angle = 0.0;  // [rad]; 0: frictionless
  double gravity = 9.81;  // [m/s²], along −y
  // Exactly one sets the wall's speed; with neither, I = 1e-3, where I = (v/H)·d50·sqrt(ρ/p) with
  // the fill's mean overburden p = γ·H/2 (H, γ of the packing's box).
  std::optional<double> wall_speed;       // [m/s]
  std::optional<double> inertial_number;  // [-]
  double final_displacement = 0.2;        // u/H at which the test stops [-]
  // K_p is the peak of K's running mean over this span of u/H: the force on a wall a few dozen
  // grains high fluctuates by ±10 % from row to row, and the peak of a noisy curve lies above
  // its mean.
  double peak_window = 0.02;  // [-]
  struct Preparation {
    long unload_steps = 20000;  // steps of the geometric unloading to γ·H/2
    double unbalanced = 0.002;  // settling ends below this unbalanced force ratio
    long max_steps = 2000000;   // the settling stage fails after this many steps
  } preparation;
  EngineSpec engine;
  WatchdogSpec watchdog;
  // Read with this test's key names: interval_strain is output.interval, snapshot_strains
  // output.snapshots, the window and intervals in u/H; energy_balance is not used.
  OutputSpec output;
};

// Whether a scenario file describes a passive wall test ([test] type = "passive_wall"); InputError
// if it is not TOML. The compression tests' reader reads the others.
bool is_passive_wall_file(const std::filesystem::path& file);

// Reads and validates the file: unknown keys, wrong types and ranges, both a speed and an
// inertial number, snapshots out of order or beyond the final displacement: InputError listing every
// problem. The packing is read and checked by the run (2D, at least 10 spheres) before anything is written.
PassiveWallScenario load_passive_wall(const std::filesystem::path& file);
PassiveWallScenario parse_passive_wall(const std::string& text, const std::string& source, const std::filesystem::path& base_dir);
std::vector<KeyDescription> passive_wall_keys();  // for `grainhodge reference`

// Reads the packing and checks the scenario against it (a 2D packing of at least 10 spheres, the
// material, gravity, inertial number, time step and memory plausible): InputError listing every
// refusal. The run makes the same checks; the CLI calls this before it claims the output folder.
void preflight(const PassiveWallScenario& scenario, const GuardLimits& limits);

struct PassiveWallSummary {
  std::size_t spheres = 0;
  double d50 = 0, time_step = 0, wall_speed = 0, inertial_number = 0;
  double height = 0, width = 0;  // H (the fill's mean surface above the floor) and W at rest [m]
  double unit_weight = 0;        // γ = weight / (W·H·thickness) [N/m³]
  double floor_load_at_rest = 0;  // floor force / weight at rest (1 with frictionless side walls)
  double k0 = 0;                 // K at rest (u = 0)
  double kp = 0, kp_displacement = 0;  // the peak of K's running mean (peak_window) and u/H there
  double k_max_row = 0;                // the largest single row's K
  double resultant_height_at_peak = 0;  // height of the wall force's line of action / H, mean over the peak's window
  double phi_rankine_deg = 0;    // φ of Rankine's K_p = (1 + sin φ)/(1 − sin φ) for the peak K
  double final_displacement = 0;  // u/H reached
  std::int64_t preparation_steps = 0, push_steps = 0;
  std::size_t snapshots = 0;
  double wall_seconds = 0;
};

// Runs the test into `out` (created; claim it first with claim_run_folder); the compression
// test's RunOptions (quiet, threads, max_steps for the push stage, resume). InputError before
// anything is written for a bad packing; RuntimeFailure if settling does not converge or the
// watchdog stops the run; Stopped after SIGINT/SIGTERM with the checkpoint written.
PassiveWallSummary run_passive_wall(const PassiveWallScenario& scenario, const std::filesystem::path& out, const RunOptions& options = {});

}  // namespace gh::scenario
