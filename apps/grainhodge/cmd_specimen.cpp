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
#include "core/output_dir.hpp"
#include "core/units.hpp"
#include "specimen/config.hpp"
#include "specimen/generator.hpp"

namespace {

struct SpecimenOptions {
  std::string config;
  std::string out;
  bool force = false;
};

void run_specimen(const SpecimenOptions& o, const gh::cli::Global& global) {
  auto cfg = gh::Config::load(o.config);
  auto p = gh::specimen::read_specimen_config(cfg);
  p.quiet = global.quiet;
  p.threads = global.threads;
  gh::specimen::validate(p);
  const auto estimate = gh::specimen::preflight(p, global.limits());
  for (const auto& w : estimate.warnings) std::fprintf(stderr, "grainhodge: warning: %s\n", w.c_str());
  const std::filesystem::path dir(o.out);
  const auto csv = dir / "specimen.csv";
  gh::OutputDir out = gh::OutputDir::claim(dir, o.force ? gh::OutputDir::Existing::reuse : gh::OutputDir::Existing::refuse_nonempty);
  if (!global.quiet)
    std::fprintf(stderr, "specimen: about %.0f spheres expected, memory estimate %s\n", estimate.spheres,
                 gh::format_bytes(estimate.memory_bytes).c_str());

  const auto r = gh::specimen::generate(p);
  out.keep();  // a generation that failed leaves no folder; from here on its files are written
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
  j["compaction_friction_deg"] = r.compaction_friction / gh::kRadiansPerDegree;
  j["densification_stages"] = r.stages;
  j["seed"] = p.seed;
  j["steps"] = r.steps;
  j["dt_s"] = r.dt;
  j["seconds"] = r.seconds;
  j["threads"] = p.threads;
  j["config"] = o.config;
  j["parameters"] = gh::specimen::parameters_json(p);  // every key as read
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
  cmd->add_flag("--force", opts->force, "write into a non-empty output folder (overwrites its specimen files)");
  cmd->callback([opts, &global] { run_specimen(*opts, global); });
}

static const gh::cli::Register reg(10, add_specimen);

}  // namespace
