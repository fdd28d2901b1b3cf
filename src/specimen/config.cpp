#include "specimen/config.hpp"

#include "core/error.hpp"
#include "core/units.hpp"
#include "dem/material_config.hpp"

namespace gh::specimen {

namespace {

SpecimenParams read_keys(Config& cfg) {
  SpecimenParams p;
  auto root = cfg.root();
  p.e0 = root.required_number("e0", Range::positive());
  p.confining_stress = root.number("confining_stress", 200e3, Range::positive());
  p.seed = static_cast<std::uint64_t>(root.integer("seed", 1, 0));

  auto box = cfg.section("box");
  // One statement each: the reference lists keys in the order they are read.
  p.box_size[0] = box.required_number("width_x", Range::positive());
  p.box_size[1] = box.required_number("height_y", Range::positive());
  p.box_size[2] = box.required_number("depth_z", Range::positive());

  auto gr = cfg.section("grading");
  const bool has_d = gr.optional("curve_d", "numbers", "absent: d_min/d_max", "sieve diameters in m, increasing");
  const bool has_passing = gr.optional("curve_passing", "numbers", "absent: d_min/d_max", "mass fractions passing, [0, 1], increasing");
  const bool has_curve = has_d || has_passing;
  const bool has_range = gr.has("d_min") || gr.has("d_max");
  if (has_curve && has_range) cfg.problem("grading: give either d_min/d_max (mass-linear) or curve_d/curve_passing, not both");
  try {
    if (has_curve) {
      const auto d = gr.numbers("curve_d", {}, Range::positive());
      const auto f = gr.numbers("curve_passing", {}, Range::closed(0.0, 1.0));
      if (d.size() != f.size()) {
        cfg.problem("grading: curve_d has " + std::to_string(d.size()) + " values but curve_passing " + std::to_string(f.size()));
      } else {
        std::vector<GradingPoint> pts;
        for (std::size_t k = 0; k < d.size(); ++k) pts.push_back({d[k], f[k]});
        p.grading = GradingCurve(pts);
      }
    } else {
      const double d_min = gr.number("d_min", 1.25e-3, Range::positive());
      const double d_max = gr.number("d_max", 3.75e-3, Range::positive());
      p.grading = GradingCurve::linear(d_min, d_max);
    }
  } catch (const InputError& e) {
    cfg.problem(e.what());
  }

  auto mat = cfg.section("material");
  dem::read_material(mat, p.material, p.wall_material);

  auto c = cfg.section("compaction");
  auto& cp = p.compaction;
  cp.loose_solid_fraction = c.number("loose_solid_fraction", cp.loose_solid_fraction, Range::open_closed(0.0, 0.4));
  cp.initial_friction = c.number("initial_friction_deg", cp.initial_friction / kRadiansPerDegree, Range::half_open(0.0, 90.0)) * kRadiansPerDegree;
  cp.friction_factor = c.number("friction_factor", cp.friction_factor, Range::open(0.0, 1.0));
  cp.min_friction = c.number("min_friction_deg", cp.min_friction / kRadiansPerDegree, Range::non_negative()) * kRadiansPerDegree;
  cp.strain_rate = c.number("strain_rate", cp.strain_rate, Range::positive());
  cp.damping = c.number("damping", cp.damping, Range::half_open(0.0, 1.0));
  cp.servo_gain = c.number("servo_gain", cp.servo_gain, Range::open_closed(0.0, 1.0));
  cp.time_step_factor = c.number("time_step_factor", cp.time_step_factor, Range::open_closed(0.0, 1.0));
  cp.density_scaling = c.boolean("density_scaling", cp.density_scaling);
  cp.e0_tolerance = c.number("e0_tolerance", cp.e0_tolerance, Range::positive());
  cp.stress_tolerance = c.number("stress_tolerance", cp.stress_tolerance, Range::positive());
  cp.stage_unbalanced = c.number("stage_unbalanced", cp.stage_unbalanced, Range::positive());
  cp.unbalanced_tolerance = c.number("unbalanced_tolerance", cp.unbalanced_tolerance, Range::positive());
  cp.max_steps = c.integer("max_steps", cp.max_steps, 1);
  cp.check_interval = c.integer("check_interval", cp.check_interval, 1);
  cp.progress_interval = c.integer("progress_interval", cp.progress_interval, 1);
  return p;
}

}  // namespace

SpecimenParams read_specimen_config(Config& cfg) {
  SpecimenParams p = read_keys(cfg);
  cfg.finish();
  return p;
}

std::vector<KeyDescription> specimen_keys() {
  Config cfg = Config::parse("", "specimen");
  read_keys(cfg);
  return cfg.keys();
}

}  // namespace gh::specimen
