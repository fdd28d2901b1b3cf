#include "scenario/scenario.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "core/units.hpp"
#include "core/schema.hpp"
#include "dem/material_config.hpp"
#include "scenario/schema_sections.hpp"

namespace gh::scenario {

std::string to_string(TestType t) { return t == TestType::PlaneStrain ? "plane_strain" : "triaxial"; }
std::string to_string(LateralBoundaryType t) { return t == LateralBoundaryType::ServoWalls ? "servo_walls" : "membrane"; }

std::string strain_label(double eps) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4f", eps);
  return buf;
}

namespace {

// The checks that do not depend on how the scenario was written down; messages go to `problem`.
template <class Problem>
void check(const Scenario& s, Problem&& problem) {
  if (s.specimen.packing.empty())
    problem("specimen.packing is required (an x,y,z,r CSV with a '# box' line)");
  else if (std::error_code ec; !std::filesystem::is_regular_file(s.specimen.packing, ec))
    problem("specimen.packing: no such file '" + s.specimen.packing.string() + "'" + (ec ? " (" + ec.message() + ")" : ""));
  if (s.specimen.sub_box && !s.specimen.sub_box->valid())
    problem("specimen.sub_box: each upper bound must exceed the lower (x0 y0 z0 x1 y1 z1)");
  const LoadingSpec& l = s.loading;
  if (!(l.confining_stress > 0)) problem("test.confining_stress must be > 0 Pa");
  if (l.strain_rate && l.inertial_number)
    problem("test: give either strain_rate or inertial_number, not both (they set the same plate speed)");
  if (l.strain_rate && !(*l.strain_rate > 0)) problem("test.strain_rate must be > 0 1/s (the top plate moves down)");
  if (l.inertial_number && !(*l.inertial_number > 0)) problem("test.inertial_number must be > 0");
  if (!(l.final_strain > 0 && l.final_strain < 0.9)) problem("test.final_strain must lie in (0, 0.9)");
  const OutputSpec& o = s.output;
  if (!(o.interval_strain > 0)) problem("output.interval_strain must be > 0");
  if (!(o.increment_window > 0)) problem("output.increment_window must be > 0");
  if (!(o.snapshot_interval >= 0)) problem("output.snapshot_interval must be ≥ 0 (0: none)");
  for (std::size_t i = 0; i < o.increment_steps.size(); ++i) {
    if (!(o.increment_steps[i] >= 1 && o.increment_steps[i] <= 10000000))
      problem("output.increment_steps: " + std::to_string(o.increment_steps[i]) + " is not a step count in [1, 10^7]");
    if (i > 0 && !(o.increment_steps[i] > o.increment_steps[i - 1]))
      problem("output.increment_steps must be strictly increasing");
  }
  for (std::size_t i = 0; i < o.snapshot_strains.size(); ++i) {
    const double e = o.snapshot_strains[i];
    if (e < 0) problem("output.snapshot_strains: " + strain_label(e) + " is negative");
    if (e > l.final_strain + 1e-12)
      problem("output.snapshot_strains: " + strain_label(e) + " lies beyond test.final_strain = " + strain_label(l.final_strain));
    if (i > 0 && !(e > o.snapshot_strains[i - 1]))
      problem("output.snapshot_strains must be strictly increasing (" + strain_label(o.snapshot_strains[i - 1]) +
              " is followed by " + strain_label(e) + ")");
  }
  if (!(s.engine.time_step_factor > 0 && s.engine.time_step_factor <= 1))
    problem("engine.time_step_factor must lie in (0, 1]");
  if (!(s.engine.damping >= 0 && s.engine.damping < 1)) problem("engine.damping must lie in [0, 1)");
  if (!(s.servo.gain > 0 && s.servo.gain <= 1)) problem("servo.gain must lie in (0, 1]");
  if (!(s.servo.integral_steps >= 1)) problem("servo.integral_steps must be ≥ 1");
  if (!(s.servo.max_inertial_number > 0)) problem("servo.max_inertial_number must be > 0");
  if (!(o.checkpoint_seconds >= 0)) problem("output.checkpoint_seconds must be ≥ 0 (0: not by time)");
  if (o.checkpoint_steps < 0) problem("output.checkpoint_steps must be ≥ 0 (0: not by steps)");
  if (!(s.watchdog.max_overlap > 0 && s.watchdog.max_overlap < 1)) problem("watchdog.max_overlap must lie in (0, 1)");
  if (!(s.watchdog.max_kinetic_ratio > 0)) problem("watchdog.max_kinetic_ratio must be > 0");
  if (!(s.membrane.grid_spacing >= 0)) problem("membrane.grid_spacing must be ≥ 0 m (0: half the smallest radius)");
  if (!(s.membrane.smoothing >= 0)) problem("membrane.smoothing must be ≥ 0 m (0: d50)");
  if (s.membrane.update_interval < 1) problem("membrane.update_interval must be ≥ 1 step");
  if (!(s.consolidation.stress_tolerance > 0)) problem("consolidation.stress_tolerance must be > 0");
  if (!(s.consolidation.unbalanced > 0)) problem("consolidation.unbalanced must be > 0");
  if (s.consolidation.max_steps <= 0) problem("consolidation.max_steps must be > 0");
  if (const std::string m = dem::material_problem(s.material); !m.empty()) problem(m);
}

}  // namespace

void validate(const Scenario& s) {
  std::vector<std::string> problems;
  check(s, [&](const std::string& p) { problems.push_back(p); });
  if (problems.empty()) return;
  std::string text = problems.size() == 1 ? problems[0] : std::to_string(problems.size()) + " problems in the scenario:";
  if (problems.size() > 1)
    for (const auto& p : problems) text += "\n  " + p;
  throw InputError(text);
}

namespace {

// Every key of a scenario file, once (core/schema.hpp): read, recorded in checkpoints, written to
// summary.json and listed in the reference from this one list. S: Scenario or const Scenario.
template <class V, class S>
void scenario_fields(V& v, S& s) {
  using schema::Key;
  using schema::OnResume;
  v.section("specimen", [&] {
    v.path(Key{"packing", "path", "the packing: an x,y,z,r CSV with a '# box' line (relative to the scenario file)", {}, OnResume::free, "required"},
           s.specimen.packing);
    v.box(Key{"sub_box", "m", "keep only the spheres wholly inside [x0, y0, z0, x1, y1, z1]; this box becomes the walls",
              {}, OnResume::free, "absent: the packing's box"},
          s.specimen.sub_box);
  });
  v.section("material", [&] { dem::material_fields(v, s.material, s.wall_material); });
  v.section("test", [&] {
    v.choice(Key{"type", "-", "plane_strain: z walls fixed (the paper); triaxial: σ2 = σ3 = σc on the four lateral faces"}, s.type,
             {{"plane_strain", TestType::PlaneStrain}, {"triaxial", TestType::Triaxial}});
    v.choice(Key{"lateral_boundary", "-", "what keeps σc on the lateral faces: the flexible membrane (the paper) or rigid servo walls"},
             s.lateral_boundary, {{"membrane", LateralBoundaryType::Membrane}, {"servo_walls", LateralBoundaryType::ServoWalls}});
    v.number(Key{"confining_stress", "Pa", "σc, the confining stress of consolidation and of the lateral faces", Range::positive()}, s.loading.confining_stress);
    // Compared by its effect (the plate speed in the checkpoint), so free here.
    v.optional(Key{"strain_rate", "1/s", "ε̇ of the top plate, v = ε̇·h0; not with inertial_number", Range::positive(), OnResume::free,
                   "absent: from inertial_number"},
               s.loading.strain_rate);
    v.optional(Key{"inertial_number", "-", "I = ε̇·d50·sqrt(ρ/σc), sets ε̇; not with strain_rate", Range::positive(), OnResume::free,
                   "absent: 0.001 unless strain_rate"},
               s.loading.inertial_number);
    v.number(Key{"final_strain", "-", "ε1 at which the test stops, in (0, 0.9)"}, s.loading.final_strain);
  });
  v.section("consolidation", [&] {
    v.number(Key{"stress_tolerance", "-", "every wall stress within this fraction of σc ends a stage", Range::positive()},
             s.consolidation.stress_tolerance);
    v.number(Key{"unbalanced", "-", "and the unbalanced force ratio below this", Range::positive()}, s.consolidation.unbalanced);
    v.integer(Key{"max_steps", "steps", "a stage that has not converged after this many steps fails", Range::closed(1, std::numeric_limits<double>::infinity()),
                  OnResume::free},
              s.consolidation.max_steps);
    v.flag(Key{"frictionless", "-", "first a stage without friction and rolling resistance (as the packing was made)"},
           s.consolidation.frictionless);
  });
  v.section("servo", [&] {
    v.number(Key{"gain", "-", "fraction of the stiffness-predicted wall correction applied per step", Range::open_closed(0.0, 1.0)}, s.servo.gain);
    v.number(Key{"integral_steps", "steps", "time constant of the servo's integral (drift) term", Range::closed(1.0, 1e7)}, s.servo.integral_steps);
    v.number(Key{"max_inertial_number", "-", "a servo wall strains the specimen no faster than at this I (nor slower than 4·ε̇)", Range::positive()},
             s.servo.max_inertial_number);
  });
  v.section("membrane", [&] {
    v.number(Key{"grid_spacing", "m", "cell size of the membrane's grid on each face; 0: half the smallest radius", Range::non_negative()},
             s.membrane.grid_spacing);
    v.number(Key{"smoothing", "m", "width of the moving average that gives the membrane's normal; 0: d50", Range::non_negative()},
             s.membrane.smoothing);
    v.integer(Key{"update_interval", "steps", "steps between membrane load updates", Range::closed(1, std::numeric_limits<double>::infinity())},
              s.membrane.update_interval);
    v.choice(Key{"loose_grains", "-",
                 "a first-hit grain with no contacts: pushed with its cells' full load, or guided in at loose_grain_speed with the rest on the "
                 "grain in contact beneath"},
             s.membrane.loose_grains, {{"pushed", LooseGrains::Pushed}, {"guided", LooseGrains::Guided}});
    v.number(Key{"loose_grain_speed", "m/s", "inward speed a guided loose grain is brought to; 0: the plate speed", Range::non_negative()},
             s.membrane.loose_grain_speed);
    v.choice(Key{"pores", "-",
                 "a cell whose ray reaches a grain through a pore, more than a largest diameter below the first hits around it on every "
                 "side: loaded (that grain carries the cell's share) or spanned like a gap"},
             s.membrane.pores, {{"loaded", MembranePores::Loaded}, {"spanned", MembranePores::Spanned}});
  });
  v.section("engine", [&] { engine_fields(v, s.engine); });
  v.section("output", [&] {
    auto& o = s.output;
    v.number(Key{"interval_strain", "-", "a timeseries.csv row every Δε1", Range::positive()}, o.interval_strain);
    v.numbers(Key{"snapshot_strains", "-", "ε1 of the snapshots, increasing, ≤ final_strain", {}, OnResume::fixed,
                  "[0, 0.015, 0.03, 0.05, 0.1, 0.2, 0.3] up to final_strain"},
              o.snapshot_strains);
    v.number(Key{"snapshot_interval", "-", "further snapshots every Δε1 (0: none)", Range::non_negative()}, o.snapshot_interval);
    v.number(Key{"increment_window", "-", "Δε1 of the snapshots' displacement increments d", Range::positive()}, o.increment_window);
    v.integers(Key{"increment_steps", "steps",
                   "further increments of every snapshot over the last k DEM steps (dx_<k>,dy_<k>,dz_<k>; hhd --increment k), increasing",
                   Range::closed(1.0, 1e7), OnResume::fixed, "[] (none)"},
               o.increment_steps);
    v.flag(Key{"paraview", "-", "ParaView series (XDMF + HDF5) beside the CSV snapshots"}, o.paraview);
    v.flag(Key{"contacts", "-", "the contact list of every snapshot (snapshots/contacts_eps_<ε1>.csv) for the micromechanics of analyze"},
           o.contacts);
    v.flag(Key{"energy_balance", "-", "the work and dissipation columns of timeseries.csv (the DEM step takes about 1.5 times as long)"}, o.energy_balance);
    run_control_fields(v, o);
  });
  v.section("watchdog", [&] { watchdog_fields(v, s.watchdog); });
}

// Reads every key (recording problems in cfg, not yet checked as a whole nor finished).
Scenario read_scenario(Config& cfg, const std::string& source, const std::filesystem::path& base_dir) {
  Scenario s;
  s.source = source;
  schema::Reader reader(cfg, source, base_dir);
  scenario_fields(reader, s);
  auto out = cfg.section("output");
  if (!out.has("snapshot_strains")) {
    // The default list, capped by the final strain, which then gets its own snapshot.
    std::vector<double> capped;
    for (double e : s.output.snapshot_strains)
      if (e < s.loading.final_strain - 1e-12) capped.push_back(e);
    capped.push_back(s.loading.final_strain);
    s.output.snapshot_strains = capped;
  }
  if (out.has("vtk")) {  // the key before the ParaView files became XDMF + HDF5
    out.boolean("vtk", false);
    cfg.problem(source + ": output.vtk is now output.paraview (ParaView files are XDMF + HDF5)");
  }
  return s;
}

}  // namespace

Scenario parse_scenario(const std::string& text, const std::string& source, const std::filesystem::path& base_dir) {
  Config cfg = Config::parse(text, source);
  Scenario s = read_scenario(cfg, source, base_dir);
  check(s, [&](const std::string& p) { cfg.problem(source + ": " + p); });
  cfg.finish();
  return s;
}

std::vector<KeyDescription> scenario_keys() {
  Config cfg = Config::parse("", "scenario");
  read_scenario(cfg, "scenario", ".");
  return cfg.keys();
}

std::vector<std::pair<std::string, std::string>> fixed_settings(const Scenario& s) {
  schema::Settings settings;
  scenario_fields(settings, s);
  return settings.values();
}

Json parameters_json(const Scenario& s) {
  Json j = Json::object();
  schema::JsonWriter writer(j);
  scenario_fields(writer, s);
  return j;
}

Scenario load_scenario(const std::filesystem::path& file) {
  if (std::error_code ec; !std::filesystem::is_regular_file(file, ec))
    throw InputError("scenario file '" + file.string() + "' not found" + (ec ? " (" + ec.message() + ")" : ""));
  return parse_scenario(read_file(file), file.string(), file.parent_path());
}

}  // namespace gh::scenario
