#pragma once
// A compression test described by a scenario file (docs/scenario.md lists every key).
//
// Two tests share one driver: plane strain (the paper's section 3: front/rear walls fixed in z)
// and triaxial (σ2 = σ3 = σc on the four lateral faces). The lateral boundary that keeps σc is a
// separate choice: a flexible membrane (the paper's, the default) or rigid servo walls.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/geometry.hpp"
#include "core/json.hpp"
#include "dem/material.hpp"

namespace gh::scenario {

enum class TestType { PlaneStrain, Triaxial };
enum class LateralBoundaryType { ServoWalls, Membrane };

std::string to_string(TestType t);
std::string to_string(LateralBoundaryType t);

struct SpecimenSpec {
  std::filesystem::path packing;  // x,y,z,r CSV; its '# box' line gives the initial walls
  // Optional cut: keep only the spheres lying wholly inside this box and use it as the walls
  // (a smaller specimen from a big packing, e.g. for quick tests).
  std::optional<Box> sub_box;
};

struct LoadingSpec {
  double confining_stress = 200e3;  // σc [Pa]
  // Exactly one of the two sets the top plate's speed v = ε̇·h0; with neither, I = 1e-3.
  std::optional<double> strain_rate;      // ε̇ [1/s]
  std::optional<double> inertial_number;  // I = ε̇·d50·sqrt(ρ/σc) [-]
  double final_strain = 0.30;             // ε1 at which the test stops [-]
};

struct ConsolidationSpec {
  // Isotropic consolidation to σc before shearing: every wall servo-controlled until every wall
  // stress is within `stress_tolerance` of σc and the unbalanced force ratio below `unbalanced`.
  double stress_tolerance = 0.005;  // relative [-]
  double unbalanced = 0.01;         // [-]
  long max_steps = 400000;  // per stage
  // First consolidate without friction and rolling resistance (as the packing was made), then
  // with the test's material: a dense specimen even when cut from a bigger packing.
  bool frictionless = true;
};

struct ServoSpec {
  double gain = 0.5;  // fraction of the stiffness-predicted wall correction applied per step
  double integral_steps = 25.0;  // time constant of the servo's integral (drift) term [steps]
  // Quasi-static speed bound of a servo wall: it may not strain the specimen faster than the
  // strain rate of inertial number `max_inertial_number` (and never slower than four times the
  // loading rate, which dilatancy may demand).
  double max_inertial_number = 1e-3;
};

// A membrane cell's first hit that has no contacts (a surface grain that has come loose): pushed
// with the cell's full load (shot across the gap at metres per second), or guided in at a set
// speed, the rest of the load on the grain in contact beneath (src/scenario/membrane.hpp).
enum class LooseGrains { Pushed, Guided };

// A membrane cell whose ray reached a grain through a pore between the surface grains, deeper than
// a largest diameter below the first hits around it: loaded (that grain carries the cell's share
// of σc, as the code did before this choice existed), or spanned by the membrane like a gap
// (src/scenario/membrane.hpp; docs/scenario.md).
enum class MembranePores { Loaded, Spanned };

struct MembraneSpec {
  // Grid of the membrane's faces (src/scenario/membrane.hpp); 0 picks the default.
  double grid_spacing = 0.0;  // [m]; default: half the smallest radius
  double smoothing = 0.0;     // [m]; default: d50
  int update_interval = 10;    // steps between load updates
  LooseGrains loose_grains = LooseGrains::Pushed;
  double loose_grain_speed = 0.0;  // [m/s]; default: the plate speed
  MembranePores pores = MembranePores::Loaded;
};

// The numerical watchdog, checked at every time series row and before every checkpoint: NaN or
// Inf in the state, an overlap beyond `max_overlap` of the smaller radius, kinetic energy above
// `max_kinetic_ratio` × the elastic energy (no longer quasi-static), a sphere outside.
// The overlap limit is a blow-up detector, not a physical bound: with the paper's soft linear law
// (E_c = 0.3 GPa) a small grain pressed between a plate and a large grain near the peak (σ1 ≈ 1.4
// MPa) was measured at 10–20 % of its radius, growing smoothly with σ1 (docs/scenario.md).
struct WatchdogSpec {
  double max_overlap = 0.5;        // [-]
  double max_kinetic_ratio = 1.0;  // [-]
};

struct EngineSpec {
  double time_step_factor = 0.5;  // dt = factor · R_min·sqrt(ρ/E_c)
  double damping = 0.08;          // α of eq. 8
};

struct OutputSpec {
  double interval_strain = 0.001;  // a timeseries row every Δε1 [-]
  std::vector<double> snapshot_strains = {0.0, 0.015, 0.03, 0.05, 0.10, 0.20, 0.30};
  double snapshot_interval = 0.01;  // regular snapshots every Δε1 (0: none) [-]
  double increment_window = 0.005;  // Δε1 of the snapshot displacement increments d [-]
  // Further increments of every snapshot over this many DEM steps each, ending at the snapshot
  // (columns dx_<k>,dy_<k>,dz_<k>; 1 = the last iteration, the paper's unit of v_z) [steps].
  std::vector<long> increment_steps;
  bool paraview = true;             // ParaView series (XDMF + HDF5) next to the CSV snapshots
  // The contact list of every snapshot (snapshots/contacts_eps_<ε1>.csv, io/contacts_csv.hpp):
  // forces, points and normals of the contacts and external loads, for the micromechanics.
  bool contacts = false;
  // The work and dissipation columns of the time series: the engine's energy bookkeeping, summed
  // every step (about 12 % of a run's time); without it those columns are left out.
  bool energy_balance = false;
  double progress_seconds = 5.0;    // a progress line every this many seconds
  // Checkpoints (checkpoint.bin) while shearing: every this many seconds of wall time and/or
  // every this many steps (0: not by that measure).
  double checkpoint_seconds = 300.0;
  long checkpoint_steps = 0;
};

struct Scenario {
  std::string source;  // file it came from, for messages
  TestType type = TestType::PlaneStrain;
  LateralBoundaryType lateral_boundary = LateralBoundaryType::Membrane;
  SpecimenSpec specimen;
  dem::Material material;  // the paper's constants unless overridden
  dem::WallMaterial wall_material;  // plates, z walls and servo walls: frictionless, E_c of the grains unless given
  LoadingSpec loading;
  ConsolidationSpec consolidation;
  ServoSpec servo;
  MembraneSpec membrane;
  WatchdogSpec watchdog;
  EngineSpec engine;
  OutputSpec output;
};

// Reads and validates a scenario file: unknown keys, wrong types, out-of-range values, a missing
// specimen file, both a strain rate and an inertial number, strain targets out of order or beyond
// the final strain: InputError listing every problem. Relative paths
// are taken relative to the file's folder. When `snapshot_strains` is absent, the default list is
// capped at the final strain (and the final strain added).
Scenario load_scenario(const std::filesystem::path& file);
Scenario parse_scenario(const std::string& text, const std::string& source, const std::filesystem::path& base_dir);

// Every key of a scenario file, as the reader reads it (type, default, allowed values), for the
// generated reference (`grainhodge reference`).
std::vector<KeyDescription> scenario_keys();

// The settings a resumed run must keep, as ("section.key", exact value) pairs: the checkpoint
// stores them and `--resume` refuses a scenario that changed one (material, loading, servo,
// membrane, engine, output schedule; not the specimen path, progress, checkpoint or watchdog keys).
std::vector<std::pair<std::string, std::string>> fixed_settings(const Scenario& scenario);

// Every parameter as read (SI units, angles in degrees), one object per section, for summary.json.
Json parameters_json(const Scenario& scenario);

// Checks a scenario built in code the same way (InputError listing every problem).
void validate(const Scenario& s);

// Strings like "0.0150": ε1 with 4 decimals, as in snapshot file names.
std::string strain_label(double eps);

}  // namespace gh::scenario
