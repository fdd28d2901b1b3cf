#include "scenario/scenario.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "core/units.hpp"
#include "dem/material_config.hpp"

namespace gh::scenario {

std::string to_string(TestType t) { return t == TestType::PlaneStrain ? "plane_strain" : "triaxial"; }
std::string to_string(LateralBoundaryType t) { return t == LateralBoundaryType::ServoWalls ? "servo_walls" : "membrane"; }

std::string strain_label(double eps) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4f", eps);
  return buf;
}

namespace {

// degrees → radians: gh::kRadiansPerDegree (core/units.hpp)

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

// Reads every key (recording problems in cfg, not yet checked as a whole nor finished).
Scenario read_scenario(Config& cfg, const std::string& source, const std::filesystem::path& base_dir) {
  Scenario s;
  s.source = source;

  auto sp = cfg.section("specimen");
  const std::string packing = sp.string("packing", "");
  if (!packing.empty()) {
    std::filesystem::path p(packing);
    s.specimen.packing = p.is_absolute() ? p : base_dir / p;
  }
  if (sp.optional("sub_box", "numbers", "absent: the packing's box", "[x0, y0, z0, x1, y1, z1] in m")) {
    const auto b = sp.numbers("sub_box", {});
    if (b.size() != 6)
      cfg.problem(source + ": 'specimen.sub_box' needs 6 numbers [x0, y0, z0, x1, y1, z1] in m");
    else
      s.specimen.sub_box = Box{Vec3(b[0], b[1], b[2]), Vec3(b[3], b[4], b[5])};
  }

  auto mat = cfg.section("material");
  dem::read_material(mat, s.material, s.wall_material);

  auto test = cfg.section("test");
  const std::string type = test.string("type", "plane_strain", {"plane_strain", "triaxial"});
  s.type = type == "triaxial" ? TestType::Triaxial : TestType::PlaneStrain;
  const std::string lb = test.string("lateral_boundary", "membrane", {"membrane", "servo_walls"});
  s.lateral_boundary = lb == "membrane" ? LateralBoundaryType::Membrane : LateralBoundaryType::ServoWalls;
  LoadingSpec& l = s.loading;
  l.confining_stress = test.number("confining_stress", l.confining_stress, Range::positive());
  // Read without a range so that a negative speed gets the specific message of check().
  if (test.optional("strain_rate", "number", "absent: from inertial_number", "(0, inf)")) l.strain_rate = test.number("strain_rate", 0.0);
  if (test.optional("inertial_number", "number", "absent: 0.001 unless strain_rate", "(0, inf)")) l.inertial_number = test.number("inertial_number", 0.0);
  l.final_strain = test.number("final_strain", l.final_strain);

  auto con = cfg.section("consolidation");
  s.consolidation.stress_tolerance = con.number("stress_tolerance", s.consolidation.stress_tolerance, Range::positive());
  s.consolidation.unbalanced = con.number("unbalanced", s.consolidation.unbalanced, Range::positive());
  s.consolidation.max_steps = con.integer("max_steps", s.consolidation.max_steps, 1);
  s.consolidation.frictionless = con.boolean("frictionless", s.consolidation.frictionless);

  auto servo = cfg.section("servo");
  s.servo.gain = servo.number("gain", s.servo.gain, Range::open_closed(0.0, 1.0));
  s.servo.integral_steps = servo.number("integral_steps", s.servo.integral_steps, Range::closed(1.0, 1e7));
  s.servo.max_inertial_number = servo.number("max_inertial_number", s.servo.max_inertial_number, Range::positive());

  auto mem = cfg.section("membrane");
  s.membrane.grid_spacing = mem.number("grid_spacing", s.membrane.grid_spacing, Range::non_negative());
  s.membrane.smoothing = mem.number("smoothing", s.membrane.smoothing, Range::non_negative());
  s.membrane.update_interval = static_cast<int>(mem.integer("update_interval", s.membrane.update_interval, 1));

  auto eng = cfg.section("engine");
  s.engine.time_step_factor = eng.number("time_step_factor", s.engine.time_step_factor, Range::open_closed(0.0, 1.0));
  s.engine.damping = eng.number("damping", s.engine.damping, Range::half_open(0.0, 1.0));

  auto out = cfg.section("output");
  OutputSpec& o = s.output;
  o.interval_strain = out.number("interval_strain", o.interval_strain, Range::positive());
  if (out.optional("snapshot_strains", "numbers", "[0, 0.015, 0.03, 0.05, 0.1, 0.2, 0.3] up to final_strain")) {
    o.snapshot_strains = out.numbers("snapshot_strains", {});
  } else {
    // The default list, capped by the final strain, which then gets its own snapshot.
    std::vector<double> capped;
    for (double e : o.snapshot_strains)
      if (e < l.final_strain - 1e-12) capped.push_back(e);
    capped.push_back(l.final_strain);
    o.snapshot_strains = capped;
  }
  o.snapshot_interval = out.number("snapshot_interval", o.snapshot_interval, Range::non_negative());
  o.increment_window = out.number("increment_window", o.increment_window, Range::positive());
  if (out.optional("increment_steps", "numbers", "[] (none)", "whole numbers in [1, 1e7], increasing"))
    for (const double k : out.numbers("increment_steps", {})) {
      if (k != std::floor(k) || !(k >= 1 && k <= 1e7))
        cfg.problem(source + ": output.increment_steps: " + format_number(k) + " is not a whole number of steps in [1, 10^7]");
      else
        o.increment_steps.push_back(static_cast<long>(k));
    }
  o.paraview = out.boolean("paraview", o.paraview);
  o.energy_balance = out.boolean("energy_balance", o.energy_balance);
  if (out.has("vtk")) {  // the key before the ParaView files became XDMF + HDF5
    out.boolean("vtk", false);
    cfg.problem(source + ": output.vtk is now output.paraview (ParaView files are XDMF + HDF5)");
  }
  o.progress_seconds = out.number("progress_seconds", o.progress_seconds, Range::positive());
  o.checkpoint_seconds = out.number("checkpoint_seconds", o.checkpoint_seconds, Range::non_negative());
  o.checkpoint_steps = out.integer("checkpoint_steps", o.checkpoint_steps, 0);

  auto wd = cfg.section("watchdog");
  s.watchdog.max_overlap = wd.number("max_overlap", s.watchdog.max_overlap, Range::open(0.0, 1.0));
  s.watchdog.max_kinetic_ratio = wd.number("max_kinetic_ratio", s.watchdog.max_kinetic_ratio, Range::positive());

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

Scenario load_scenario(const std::filesystem::path& file) {
  if (std::error_code ec; !std::filesystem::is_regular_file(file, ec))
    throw InputError("scenario file '" + file.string() + "' not found" + (ec ? " (" + ec.message() + ")" : ""));
  return parse_scenario(read_file(file), file.string(), file.parent_path());
}

}  // namespace gh::scenario
