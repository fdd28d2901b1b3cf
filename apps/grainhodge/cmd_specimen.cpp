// grainhodge specimen CONFIG.toml --out DIR [--force]: generates a compacted specimen
// (docs/specimen.md) and writes DIR/specimen.csv, DIR/specimen.json and DIR/specimen.xdmf + specimen.h5 (ParaView).
// Every input problem is reported before any work (exit 2) and nothing is written then.
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "command.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/json.hpp"
#include "specimen/generator.hpp"

namespace {

struct SpecimenOptions {
  std::string config;
  std::string out;
  bool force = false;
};

constexpr double deg = M_PI / 180.0;

// Reads every key (docs/specimen.md lists them with units, defaults and ranges).
gh::specimen::SpecimenParams read_params(gh::Config& cfg) {
  gh::specimen::SpecimenParams p;
  auto root = cfg.root();
  p.e0 = root.required_number("e0", gh::Range::positive());
  p.confining_stress = root.number("confining_stress", 200e3, gh::Range::positive());
  p.seed = static_cast<std::uint64_t>(root.integer("seed", 1, 0));

  auto box = cfg.section("box");
  p.box_size = gh::Vec3(box.required_number("width_x", gh::Range::positive()), box.required_number("height_y", gh::Range::positive()),
                        box.required_number("depth_z", gh::Range::positive()));

  auto gr = cfg.section("grading");
  const bool has_curve = gr.has("curve_d") || gr.has("curve_passing");
  const bool has_range = gr.has("d_min") || gr.has("d_max");
  if (has_curve && has_range) cfg.problem("grading: give either d_min/d_max (mass-linear) or curve_d/curve_passing, not both");
  try {
    if (has_curve) {
      const auto d = gr.numbers("curve_d", {}, gh::Range::positive());
      const auto f = gr.numbers("curve_passing", {}, gh::Range::closed(0.0, 1.0));
      if (d.size() != f.size()) {
        cfg.problem("grading: curve_d has " + std::to_string(d.size()) + " values but curve_passing " + std::to_string(f.size()));
      } else {
        std::vector<gh::specimen::GradingPoint> pts;
        for (std::size_t k = 0; k < d.size(); ++k) pts.push_back({d[k], f[k]});
        p.grading = gh::specimen::GradingCurve(pts);
      }
    } else {
      p.grading = gh::specimen::GradingCurve::linear(gr.number("d_min", 1.25e-3, gh::Range::positive()), gr.number("d_max", 3.75e-3, gh::Range::positive()));
    }
  } catch (const gh::InputError& e) {
    cfg.problem(e.what());
  }

  auto mat = cfg.section("material");
  p.material.young = mat.number("young", p.material.young, gh::Range::positive());
  p.material.stiffness_ratio = mat.number("stiffness_ratio", p.material.stiffness_ratio, gh::Range::positive());
  p.material.friction_angle = mat.number("friction_angle_deg", 18.0, gh::Range::half_open(0.0, 90.0)) * deg;
  p.material.rolling_stiffness = mat.number("rolling_stiffness", p.material.rolling_stiffness, gh::Range::non_negative());
  p.material.rolling_limit = mat.number("rolling_limit", p.material.rolling_limit, gh::Range::non_negative());
  p.material.density = mat.number("density", p.material.density, gh::Range::positive());
  p.wall_material.young = mat.number("wall_young", p.material.young, gh::Range::positive());

  auto c = cfg.section("compaction");
  auto& cp = p.compaction;
  cp.loose_solid_fraction = c.number("loose_solid_fraction", cp.loose_solid_fraction, gh::Range::open_closed(0.0, 0.4));
  cp.initial_friction = c.number("initial_friction_deg", cp.initial_friction / deg, gh::Range::half_open(0.0, 90.0)) * deg;
  cp.friction_factor = c.number("friction_factor", cp.friction_factor, gh::Range::open(0.0, 1.0));
  cp.min_friction = c.number("min_friction_deg", cp.min_friction / deg, gh::Range::non_negative()) * deg;
  cp.strain_rate = c.number("strain_rate", cp.strain_rate, gh::Range::positive());
  cp.damping = c.number("damping", cp.damping, gh::Range::half_open(0.0, 1.0));
  cp.servo_gain = c.number("servo_gain", cp.servo_gain, gh::Range::open_closed(0.0, 1.0));
  cp.time_step_factor = c.number("time_step_factor", cp.time_step_factor, gh::Range::open_closed(0.0, 1.0));
  cp.density_scaling = c.boolean("density_scaling", cp.density_scaling);
  cp.e0_tolerance = c.number("e0_tolerance", cp.e0_tolerance, gh::Range::positive());
  cp.stress_tolerance = c.number("stress_tolerance", cp.stress_tolerance, gh::Range::positive());
  cp.stage_unbalanced = c.number("stage_unbalanced", cp.stage_unbalanced, gh::Range::positive());
  cp.unbalanced_tolerance = c.number("unbalanced_tolerance", cp.unbalanced_tolerance, gh::Range::positive());
  cp.max_steps = c.integer("max_steps", cp.max_steps, 1);
  cp.check_interval = c.integer("check_interval", cp.check_interval, 1);
  cp.progress_interval = c.integer("progress_interval", cp.progress_interval, 1);
  cfg.finish();
  return p;
}

void run_specimen(const SpecimenOptions& o, const gh::cli::Global& global) {
  auto cfg = gh::Config::load(o.config);
  auto p = read_params(cfg);
  p.quiet = global.quiet;
  p.threads = global.threads;
  gh::specimen::validate(p);
  const std::filesystem::path dir(o.out);
  const auto csv = dir / "specimen.csv";
  if (std::filesystem::exists(csv) && !o.force) throw gh::InputError(csv.string() + " exists; use --force to overwrite it");
  if (std::filesystem::exists(dir) && !std::filesystem::is_directory(dir)) throw gh::InputError(dir.string() + " exists and is not a directory");

  const auto r = gh::specimen::generate(p);

  std::filesystem::create_directories(dir);
  char line[160];
  std::snprintf(line, sizeof line, "e0 %.6f, sigma_c %.6g Pa, seed %llu, grainhodge specimen", r.e0, p.confining_stress,
                static_cast<unsigned long long>(p.seed));
  gh::specimen::write_packing(csv, r.packing, {line});
  gh::specimen::write_paraview(dir / "specimen.xdmf", r.packing);

  const char* names[6] = {"x-", "x+", "y-", "y+", "z-", "z+"};
  gh::Json j;
  j["spheres"] = r.packing.size();
  j["box"] = {{"lo", {r.packing.box->lo[0], r.packing.box->lo[1], r.packing.box->lo[2]}},
              {"hi", {r.packing.box->hi[0], r.packing.box->hi[1], r.packing.box->hi[2]}}};
  j["e0"] = r.e0;
  j["e0_target"] = p.e0;
  j["e0_within_tolerance"] = r.e0_met;
  j["coordination_number"] = r.coordination;
  gh::Json ws;
  for (int k = 0; k < 6; ++k) ws[names[k]] = r.wall_stress[k];
  j["wall_stress_pa"] = ws;
  j["confining_stress_pa"] = p.confining_stress;
  j["grading_deviation_percent"] = 100.0 * r.grading_deviation;
  j["d50_target_m"] = p.grading.diameter_at_mass(0.5);
  j["unbalanced_force_ratio"] = r.unbalanced;
  j["overlap_mean_rel"] = r.mean_overlap;
  j["overlap_max_rel"] = r.max_overlap;
  j["wall_overlap_max_rel"] = r.max_wall_overlap;
  j["compaction_friction_deg"] = r.compaction_friction / deg;
  j["densification_stages"] = r.stages;
  j["seed"] = p.seed;
  j["steps"] = r.steps;
  j["dt_s"] = r.dt;
  j["seconds"] = r.seconds;
  j["threads"] = p.threads;
  j["config"] = o.config;
  gh::write_json(dir / "specimen.json", j);
  if (!global.quiet)
    std::fprintf(stderr, "specimen: %zu spheres, e0 = %.4f, Z = %.2f, grading deviation %.2f %%, %ld steps, %.1f s -> %s\n", r.packing.size(), r.e0,
                 r.coordination, 100.0 * r.grading_deviation, r.steps, r.seconds, csv.string().c_str());
  if (!r.e0_met)
    throw gh::RuntimeFailure("e0 = " + std::to_string(r.e0) + " misses the target " + std::to_string(p.e0) + " by more than " +
                             std::to_string(p.compaction.e0_tolerance) + " (files written for inspection)");
}

void add_specimen(CLI::App& app, gh::cli::Global& global) {
  auto opts = std::make_shared<SpecimenOptions>();
  auto* cmd = app.add_subcommand("specimen", "generate a compacted specimen (x,y,z,r CSV) from a grading curve, e0 and confining stress");
  cmd->add_option("config", opts->config, "specimen TOML file (docs/specimen.md)")->required();
  cmd->add_option("--out", opts->out, "output directory")->required();
  cmd->add_flag("--force", opts->force, "overwrite an existing DIR/specimen.csv");
  cmd->callback([opts, &global] { run_specimen(*opts, global); });
}

static const gh::cli::Register reg(10, add_specimen);

}  // namespace
