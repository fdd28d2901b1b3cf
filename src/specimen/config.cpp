#include "specimen/config.hpp"

#include <cstdio>


#include "core/error.hpp"
#include "core/units.hpp"
#include "core/schema.hpp"
#include "dem/material_config.hpp"
#include "specimen/packing.hpp"

namespace gh::specimen {

namespace {

// The grading is either d_min/d_max or a curve: read by hand (below), its keys documented here.
const schema::Key kDMin{"d_min", "m", "smallest diameter of the mass-linear grading (F = 0)", Range::positive()};
const schema::Key kDMax{"d_max", "m", "largest diameter of the mass-linear grading (F = 1)", Range::positive()};
const schema::Key kCurveD{"curve_d", "m", "sieve diameters of a piecewise-linear grading, increasing (instead of d_min/d_max)",
                          Range::positive(), schema::OnResume::fixed, "absent: d_min/d_max"};
const schema::Key kCurvePassing{"curve_passing", "-", "mass fraction passing each of curve_d, non-decreasing, first 0, last 1",
                                Range::closed(0.0, 1.0), schema::OnResume::fixed, "absent: d_min/d_max"};

// Every key of a specimen file but the grading, once (core/schema.hpp). P: SpecimenParams, const or not.
template <class V, class P>
void specimen_fields(V& v, P& p) {
  using schema::Key;
  constexpr double inf = std::numeric_limits<double>::infinity();
  v.integer(Key{"dimension", "-", "3, or 2: a layer of spheres in plane motion (four walls; depth_z is the layer's thickness)",
                Range::closed(2, 3)}, p.dimension);
  v.required(Key{"e0", "-", "target void ratio (docs/specimen.md §5 gives the reachable range; in 2D of the discs in the plane)", Range::positive()}, p.e0);
  v.number(Key{"confining_stress", "Pa", "σc, isotropic on all six walls", Range::positive()}, p.confining_stress);
  v.integer(Key{"seed", "-", "random seed of the grading and the placement", Range::closed(0, inf)}, p.seed);
  v.section("box", [&] {
    v.required(Key{"width_x", "m", "target box between the walls' inner faces along x, ≥ d_max", Range::positive()}, p.box_size[0]);
    v.required(Key{"height_y", "m", "along y (the loading axis), ≥ d_max", Range::positive()}, p.box_size[1]);
    v.required(Key{"depth_z", "m", "along z (out of plane), ≥ d_max; in 2D the layer's thickness (stress = force / (length × it))",
                   Range::positive()}, p.box_size[2]);
  });
  v.section("material", [&] { dem::material_fields(v, p.material, p.wall_material); });
  v.section("compaction", [&] {
    auto& c = p.compaction;
    v.number(Key{"loose_solid_fraction", "-", "solid fraction of the initial random cloud", Range::open_closed(0.0, 0.4)}, c.loose_solid_fraction);
    v.angle(Key{"initial_friction_deg", "deg", "friction of the first compaction stage (capped at the material's)", Range::half_open(0.0, 90.0)},
            c.initial_friction);
    v.number(Key{"friction_factor", "-", "friction multiplier between densification stages", Range::open(0.0, 1.0)}, c.friction_factor);
    v.angle(Key{"min_friction_deg", "deg", "below this the next stage is frictionless", Range::non_negative()}, c.min_friction);
    v.number(Key{"strain_rate", "1/s", "cap on the walls' closing speed / half box length", Range::positive()}, c.strain_rate);
    v.number(Key{"damping", "-", "Cundall local damping during generation", Range::half_open(0.0, 1.0)}, c.damping);
    v.number(Key{"servo_gain", "-", "fraction of the stiffness-predicted wall correction per step", Range::open_closed(0.0, 1.0)}, c.servo_gain);
    v.number(Key{"time_step_factor", "-", "dt / p-wave time step (of R_max with density scaling, else of R_min)", Range::open_closed(0.0, 1.0)},
             c.time_step_factor);
    v.flag(Key{"density_scaling", "-", "density ρ·(R_max/R)² during generation (docs/specimen.md §3)"}, c.density_scaling);
    v.number(Key{"e0_tolerance", "-", "accepted |e − e0|", Range::positive()}, c.e0_tolerance);
    v.number(Key{"stress_tolerance", "-", "accepted |σ_wall − σc|/σc", Range::positive()}, c.stress_tolerance);
    v.number(Key{"stage_unbalanced", "-", "equilibrium criterion between densification stages", Range::positive()}, c.stage_unbalanced);
    v.number(Key{"unbalanced_tolerance", "-", "final equilibrium criterion", Range::positive()}, c.unbalanced_tolerance);
    v.number(Key{"opening_strain", "-",
                 "dilation of the densified assembly before it is compressed again with the paper's friction (fewer contacts at about the same e; 0: off)",
                 Range::half_open(0.0, 0.05)},
             c.opening_strain);
    v.integer(Key{"max_steps", "steps", "the generation fails beyond this many steps", Range::closed(1, inf)}, c.max_steps);
    v.integer(Key{"check_interval", "steps", "steps between equilibrium checks", Range::closed(1, inf)}, c.check_interval);
    v.integer(Key{"progress_interval", "steps", "steps between progress lines on stderr", Range::closed(1, inf)}, c.progress_interval);
  });
}

void read_grading(Config& cfg, SpecimenParams& p) {
  auto gr = cfg.section("grading");
  const bool has_d = gr.optional("curve_d", "numbers", kCurveD.shown_default, kCurveD.range.describe());
  const bool has_passing = gr.optional("curve_passing", "numbers", kCurvePassing.shown_default, kCurvePassing.range.describe());
  for (const schema::Key* k : {&kDMin, &kDMax, &kCurveD, &kCurvePassing}) gr.document(k->name, k->unit, k->help);
  const bool has_curve = has_d || has_passing;
  const bool has_range = gr.has("d_min") || gr.has("d_max");
  if (has_curve && has_range) cfg.problem("grading: give either d_min/d_max (mass-linear) or curve_d/curve_passing, not both");
  try {
    if (has_curve) {
      const auto d = gr.numbers(kCurveD.name, {}, kCurveD.range);
      const auto f = gr.numbers(kCurvePassing.name, {}, kCurvePassing.range);
      if (d.size() != f.size()) {
        cfg.problem("grading: curve_d has " + std::to_string(d.size()) + " values but curve_passing " + std::to_string(f.size()));
      } else {
        std::vector<GradingPoint> pts;
        for (std::size_t k = 0; k < d.size(); ++k) pts.push_back({d[k], f[k]});
        p.grading = GradingCurve(pts);
      }
    } else {
      const double d_min = gr.number(kDMin.name, 1.25e-3, kDMin.range);
      const double d_max = gr.number(kDMax.name, 3.75e-3, kDMax.range);
      p.grading = GradingCurve::linear(d_min, d_max);
    }
  } catch (const InputError& e) {
    cfg.problem(e.what());
  }
}

SpecimenParams read_keys(Config& cfg) {
  SpecimenParams p;
  schema::Reader reader(cfg, cfg.source());
  specimen_fields(reader, p);
  read_grading(cfg, p);
  return p;
}

}  // namespace

SpecimenParams read_specimen_config(Config& cfg) {
  SpecimenParams p = read_keys(cfg);
  cfg.finish();
  return p;
}

Json parameters_json(const SpecimenParams& p) {
  Json j = Json::object();
  schema::JsonWriter writer(j);
  specimen_fields(writer, p);
  Json diameters = Json::array(), passing = Json::array();
  for (const GradingPoint& g : p.grading.points()) diameters.push_back(g.diameter), passing.push_back(g.passing);
  j["grading"] = {{"curve_d", diameters}, {"curve_passing", passing}};
  return j;
}

std::vector<KeyDescription> specimen_keys() {
  Config cfg = Config::parse("", "specimen");
  read_keys(cfg);
  return cfg.keys();
}


void write_specimen_outputs(const std::filesystem::path& dir, const SpecimenParams& p, const SpecimenResult& r,
                            const std::string& config) {
  char line[160];
  std::snprintf(line, sizeof line, "e0 %.6f, sigma_c %.6g Pa, seed %llu, grainhodge specimen", r.e0, p.confining_stress,
                static_cast<unsigned long long>(p.seed));
  write_packing(dir / "specimen.csv", r.packing, {line});
  write_paraview(dir / "specimen.xdmf", r.packing);

  const char* names[6] = {"x-", "x+", "y-", "y+", "z-", "z+"};
  Json j;
  j["dimension"] = p.dimension;
  j["spheres"] = r.packing.size();
  j["box"] = {{"lo", {r.packing.box->lo[0], r.packing.box->lo[1], r.packing.box->lo[2]}},
              {"hi", {r.packing.box->hi[0], r.packing.box->hi[1], r.packing.box->hi[2]}}};
  j["e0"] = r.e0;
  j["e0_target"] = p.e0;
  j["e0_within_tolerance"] = r.e0_met;
  j["coordination_number"] = r.coordination;
  Json ws;
  for (int k = 0; k < (p.dimension == 2 ? 4 : 6); ++k) ws[names[k]] = r.wall_stress[k];
  j["wall_stress_pa"] = ws;
  j["confining_stress_pa"] = p.confining_stress;
  j["grading_deviation_percent"] = 100.0 * r.grading_deviation;
  j["d50_target_m"] = p.grading.diameter_at_mass(0.5);
  j["unbalanced_force_ratio"] = r.unbalanced;
  j["overlap_mean_rel"] = r.mean_overlap;
  j["overlap_max_rel"] = r.max_overlap;
  j["wall_overlap_max_rel"] = r.max_wall_overlap;
  j["compaction_friction_deg"] = r.compaction_friction / kRadiansPerDegree;
  j["densification_stages"] = r.stages;
  j["seed"] = p.seed;
  j["steps"] = r.steps;
  j["dt_s"] = r.dt;
  j["seconds"] = r.seconds;
  j["threads"] = p.threads;
  if (p.compaction.opening_strain > 0.0) {
    j["dense_e"] = r.dense_e;  // before the opening
    j["dense_coordination_number"] = r.dense_coordination;
  }
  if (p.mpi) {
    j["mpi_ranks"] = r.mpi_ranks;
    j["domain_rebuilds"] = r.domain_rebuilds;
  }
  j["config"] = config;
  j["parameters"] = parameters_json(p);  // every key as read
  write_json(dir / "specimen.json", j);
}

}  // namespace gh::specimen
