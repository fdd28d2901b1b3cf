#include "scenario/passive_wall.hpp"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numbers>
#include <numeric>

#include "core/archive.hpp"
#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "core/guards.hpp"
#include "core/ordered_sum.hpp"
#include "core/schema.hpp"
#include "core/units.hpp"
#include "dem/checkpoint.hpp"
#include "dem/engine.hpp"
#include "dem/material_config.hpp"
#include "scenario/output.hpp"
#include "scenario/preflight.hpp"
#include "scenario/ranked_engine.hpp"
#include "scenario/run_checkpoint.hpp"
#include "scenario/schema_sections.hpp"
#include "scenario/snapshot_schedule.hpp"
#include "scenario/stop_signal.hpp"
#include "scenario/timeseries.hpp"
#include "scenario/watchdog.hpp"
#include "specimen/packing.hpp"

namespace gh::scenario {

namespace {

enum class PassiveTestType { PassiveWall };

// Every key of a passive wall file, once (core/schema.hpp). S: PassiveWallScenario, const or not.
template <class V, class S>
void passive_fields(V& v, S& s) {
  using schema::Key;
  using schema::OnResume;
  v.section("specimen", [&] {
    v.path(Key{"packing", "path", "a 2D packing (x,y,z,r CSV with '# box' and '# dimension 2'): its box is the granular box", {}, OnResume::free,
               "required"},
           s.packing);
  });
  v.section("material", [&] { dem::material_fields(v, s.material, s.wall_material); });
  v.section("test", [&] {
    PassiveTestType type = PassiveTestType::PassiveWall;
    v.choice(Key{"type", "-", "passive_wall: a wall pushed into a granular box under gravity (2D)"}, type,
             {{"passive_wall", PassiveTestType::PassiveWall}});
    v.choice(Key{"wall", "-",
                 "the moving wall: plane (frictionless or with wall_friction_angle; grains roll on it), or grains: a column of touching "
                 "grains fixed to the wall (very rough: the grains' own friction and rolling resistance)"},
             s.wall, {{"plane", PassiveWallScenario::Wall::plane}, {"grains", PassiveWallScenario::Wall::grains}});
    v.angle(Key{"wall_friction_angle", "deg", "friction angle between the moving plane and the grains; 0: frictionless (Rankine's case)",
                Range::half_open(0.0, 90.0)},
            s.wall_friction_angle);
    v.number(Key{"wall_grain_diameter", "m", "diameter of the grains of a wall of grains; 0: d50 of the packing", Range::non_negative()},
             s.wall_grain_diameter);
    v.angle(Key{"floor_friction_angle", "deg",
                "friction angle between the floor and the grains, in every stage (grains roll on it, as on any wall); 0: frictionless",
                Range::half_open(0.0, 90.0)},
            s.floor_friction_angle);
    v.number(Key{"gravity", "m/s²", "acceleration of gravity, along −y", Range::positive()}, s.gravity);
    v.optional(Key{"wall_speed", "m/s", "speed of the wall into the fill; not with inertial_number", Range::positive(), OnResume::fixed,
                   "absent: from inertial_number"},
               s.wall_speed);
    v.optional(Key{"inertial_number", "-", "I = (v/H)·d50·sqrt(ρ/p), p = γ·H/2, sets v; not with wall_speed", Range::positive(), OnResume::fixed,
                   "absent: 0.001 unless wall_speed"},
               s.inertial_number);
    v.number(Key{"final_displacement", "-", "u/H of the wall at which the test stops, in (0, 1)", Range::open(0.0, 1.0)}, s.final_displacement);
    v.number(Key{"peak_window", "-", "K_p is the peak of K's running mean over this span of u/H", Range::positive()}, s.peak_window);
  });
  v.section("preparation", [&] {
    auto& p = s.preparation;
    v.integer(Key{"unload_steps", "steps", "steps of the geometric unloading from the packing's stress to γ·H/2",
                  Range::closed(1, std::numeric_limits<double>::infinity())},
              p.unload_steps);
    v.number(Key{"unbalanced", "-", "settling under gravity ends below this unbalanced force ratio", Range::positive()}, p.unbalanced);
    v.integer(Key{"max_steps", "steps", "settling that has not ended after this many steps fails", Range::closed(1, std::numeric_limits<double>::infinity()),
                  OnResume::free},
              p.max_steps);
  });
  v.section("engine", [&] { engine_fields(v, s.engine); });
  v.section("output", [&] {
    auto& o = s.output;
    v.number(Key{"interval", "-", "a timeseries.csv row every Δ(u/H)", Range::positive()}, o.interval_strain);
    v.numbers(Key{"snapshots", "-", "u/H of the snapshots, increasing, ≤ final_displacement", {}, OnResume::fixed,
                  "[0, 0.02, 0.05, 0.1, 0.2] up to final_displacement"},
              o.snapshot_strains);
    v.number(Key{"snapshot_interval", "-", "further snapshots every Δ(u/H) (0: none)", Range::non_negative()}, o.snapshot_interval);
    v.number(Key{"increment_window", "-", "Δ(u/H) of the snapshots' displacement increments d", Range::positive()}, o.increment_window);
    v.integers(Key{"increment_steps", "steps", "further increments of every snapshot over the last k DEM steps (dx_<k>,dy_<k>,dz_<k>), increasing",
                   Range::closed(1.0, 1e7), OnResume::fixed, "[] (none)"},
               o.increment_steps);
    v.flag(Key{"paraview", "-", "ParaView series (XDMF + HDF5) beside the CSV snapshots"}, o.paraview);
    v.flag(Key{"contacts", "-", "the contact list of every snapshot (snapshots/contacts_u_<u/H>.csv) for the micromechanics of analyze"},
           o.contacts);
    run_control_fields(v, o);
  });
  v.section("watchdog", [&] { watchdog_fields(v, s.watchdog); });
}

PassiveWallScenario read_passive(Config& cfg, const std::string& source, const std::filesystem::path& base_dir) {
  PassiveWallScenario s;
  s.source = source;
  s.output.interval_strain = 0.0025;
  s.output.snapshot_strains = {0.0, 0.02, 0.05, 0.1, 0.2};
  s.output.snapshot_interval = 0.0;
  s.output.increment_window = 0.005;
  schema::Reader reader(cfg, source, base_dir);
  passive_fields(reader, s);
  if (!cfg.section("output").has("snapshots")) {  // the default list up to the final displacement, which gets its own
    std::vector<double> capped;
    for (double u : s.output.snapshot_strains)
      if (u < s.final_displacement - 1e-12) capped.push_back(u);
    capped.push_back(s.final_displacement);
    s.output.snapshot_strains = capped;
  }
  return s;
}

template <class Problem>
void check(const PassiveWallScenario& s, Problem&& problem) {
  if (s.packing.empty())
    problem("specimen.packing is required (a 2D packing made by `grainhodge specimen` with dimension = 2)");
  else if (std::error_code ec; !std::filesystem::is_regular_file(s.packing, ec))
    problem("specimen.packing: no such file '" + s.packing.string() + "'");
  if (s.wall_speed && s.inertial_number) problem("test: give either wall_speed or inertial_number, not both (they set the same speed)");
  if (s.wall == PassiveWallScenario::Wall::grains && s.wall_friction_angle > 0)
    problem("test: wall_friction_angle is the plane's; a wall of grains has the grains' friction (drop one of the two)");
  if (s.wall == PassiveWallScenario::Wall::plane && s.wall_grain_diameter > 0)
    problem("test: wall_grain_diameter is for wall = \"grains\"");
  const OutputSpec& o = s.output;
  for (std::size_t i = 0; i < o.snapshot_strains.size(); ++i) {
    const double u = o.snapshot_strains[i];
    if (u < 0) problem("output.snapshots: " + strain_label(u) + " is negative");
    if (u > s.final_displacement + 1e-12)
      problem("output.snapshots: " + strain_label(u) + " lies beyond test.final_displacement = " + strain_label(s.final_displacement));
    if (i > 0 && !(u > o.snapshot_strains[i - 1])) problem("output.snapshots must be strictly increasing");
  }
  for (std::size_t i = 1; i < o.increment_steps.size(); ++i)
    if (!(o.increment_steps[i] > o.increment_steps[i - 1])) problem("output.increment_steps must be strictly increasing");
  if (const std::string m = dem::material_problem(s.material); !m.empty()) problem(m);
}

std::vector<std::pair<std::string, std::string>> fixed_passive_settings(const PassiveWallScenario& s) {
  schema::Settings settings;
  passive_fields(settings, s);
  return settings.values();
}

using Clock = std::chrono::steady_clock;

// The fill's height: the mean over columns of width `column` of the highest sphere top in each
// column, above the floor. The surface of a granular fill is as rough as a grain: this is where a
// ruler laid on it would rest.
double fill_height(const dem::Spheres& s, double x0, double x1, double floor, double column) {
  const int n = std::max(1, static_cast<int>((x1 - x0) / column));
  std::vector<double> top(static_cast<std::size_t>(n), -std::numeric_limits<double>::infinity());
  for (Eigen::Index i = 0; i < s.position.cols(); ++i) {
    if (s.position(0, i) < x0 || s.position(0, i) > x1) continue;  // a wall's grains are not the fill
    const int k = std::clamp(static_cast<int>((s.position(0, i) - x0) / (x1 - x0) * n), 0, n - 1);
    top[static_cast<std::size_t>(k)] = std::max(top[static_cast<std::size_t>(k)], s.position(1, i) + s.radius[i]);
  }
  double sum = 0;
  int counted = 0;
  for (double t : top)
    if (std::isfinite(t)) sum += t, ++counted;
  return sum / counted - floor;
}

enum class PassiveStage : std::int64_t { unload = 0, settle = 1, push = 2 };

// The wall's loads averaged over the steps since the last row (a load cell's finite bandwidth:
// the force of a rigid wall touched by a few dozen grains fluctuates step by step).
// `lever` is Σ y·(normal load) of the wall's contacts: lever/normal is the height of the line of
// action.
struct WallLoads {
  double normal = 0, shear = 0, lever = 0, far = 0, floor = 0, floor_shear = 0;
  long steps = 0;
};

}  // namespace

bool is_passive_wall_file(const std::filesystem::path& file) {
  if (std::error_code ec; !std::filesystem::is_regular_file(file, ec)) return false;  // the reader names the problem
  Config cfg = Config::parse(read_file(file), file.string());
  return cfg.section("test").string("type", "plane_strain") == "passive_wall";
}

PassiveWallScenario parse_passive_wall(const std::string& text, const std::string& source, const std::filesystem::path& base_dir) {
  Config cfg = Config::parse(text, source);
  PassiveWallScenario s = read_passive(cfg, source, base_dir);
  check(s, [&](const std::string& p) { cfg.problem(source + ": " + p); });
  cfg.finish();
  return s;
}

PassiveWallScenario load_passive_wall(const std::filesystem::path& file) {
  if (std::error_code ec; !std::filesystem::is_regular_file(file, ec)) throw InputError("scenario file '" + file.string() + "' not found");
  return parse_passive_wall(read_file(file), file.string(), file.parent_path());
}

std::vector<KeyDescription> passive_wall_keys() {
  Config cfg = Config::parse("[test]\ntype = \"passive_wall\"\n", "passive wall scenario");
  read_passive(cfg, "passive wall scenario", ".");
  return cfg.keys();
}

namespace {

// What the run derives from the scenario and its packing, with every check before work.
struct PassivePlan {
  double d50 = 0, weight = 0, speed = 0, inertial = 0, time_step = 0;
};

PassivePlan plan_passive_wall(const PassiveWallScenario& sc, const specimen::Packing& p, const GuardLimits& limits) {
  if (p.dimension != 2)
    throw InputError(sc.source + ": " + sc.packing.string() + " is a 3D packing: the passive wall test runs in 2D (make the packing with dimension = 2)");
  if (p.size() < 10) throw InputError(sc.source + ": " + sc.packing.string() + " has " + std::to_string(p.size()) + " spheres; at least 10 are needed");
  const Box box = p.walls();
  const dem::Material& m = sc.material;
  Guards g(limits);
  dem::check_material_plausible(g, m, sc.wall_material);
  g.plausible("test.gravity", sc.gravity, 0.1, 1e4, "m/s²", {}, "Earth's is 9.81; a centrifuge's up to a few thousand");
  PassivePlan plan;
  plan.d50 = mass_median_diameter(p.radii);
  // The weight of the spheres (Packing::solid_volume of a 2D packing is the discs' area × thickness).
  plan.weight = 4.0 / 3.0 * std::numbers::pi * ordered_sum(p.radii.size(), [&](Eigen::Index i) { return p.radii[i] * p.radii[i] * p.radii[i]; }) *
                m.density * sc.gravity;
  // The quasi-static speed from the fill as the packing gives it (H, W of its box).
  const double h = box.size()[1], w = box.size()[0];
  const double p_mean = 0.5 * plan.weight / (w * box.size()[2]);  // γ·H/2
  const double rate_per_i = 1.0 / (plan.d50 * std::sqrt(m.density / p_mean));
  plan.speed = sc.wall_speed ? *sc.wall_speed : (sc.inertial_number ? *sc.inertial_number : 1e-3) * rate_per_i * h;
  plan.inertial = plan.speed / h / rate_per_i;
  g.plausible("the inertial number I", plan.inertial, 1e-6, 0.05, "", {}, "from test.wall_speed, d50 and γ·H/2; quasi-static tests keep I ≤ 1e-3");
  plan.time_step = sc.engine.time_step_factor * dem::p_wave_time_step(p.radii.minCoeff(), m);
  g.plausible("the time step", plan.time_step, 1e-10, 1e-4, "s", {},
              "time_step_factor · R_min·sqrt(density/young): check material.young, material.density and the radii");
  g.memory("the run", run_memory_bytes(p.size(), sc.output.increment_steps.size()), std::to_string(p.size()) + " spheres");
  g.finish(sc.source);
  return plan;
}

// The test as a stage machine, as the compression test's driver: each stage runs to its end and
// hands over; a resumed run enters the stage it was stopped in.
class PassiveDriver {
 public:
  PassiveDriver(const PassiveWallScenario& sc, const std::filesystem::path& out, const RunOptions& opt)
      : sc_(sc), out_(out), opt_(opt), run_(opt.mpi), series_(columns()) {}

  PassiveWallSummary run();

 private:
  static std::vector<std::string> columns() {
    return {"step", "time", "u", "u_over_h", "wall_force_per_m", "wall_shear_per_m", "k", "resultant_height_over_h",
            "far_wall_force_per_m", "floor_load_over_weight", "kinetic_energy", "kinetic_over_elastic", "coordination",
            "floor_shear_per_m"};
  }
  void log(const char* fmt, auto... args) {  // rank 0's alone on ranks
    if (!run_.writer()) return;
    if (!opt_.quiet) std::fprintf(stderr, fmt, args...), std::fflush(stderr);
    if (log_file_) std::fprintf(log_file_, fmt, args...), std::fflush(log_file_);
  }
  void build();
  void unload();
  void settle();
  void begin_push();
  void push();
  void row();
  void write_snapshot(const SnapshotTarget& t);
  void write_summary();
  void checkpoint_if_due(bool stopping, bool clock_due);
  void write_checkpoint();
  void restore_checkpoint();
  // After every step: on SIGINT/SIGTERM a checkpoint and Stopped, `where()` naming the step (built
  // only then, not every step); otherwise a checkpoint if one is due. On ranks the signal and rank
  // 0's clock are agreed on (one reduction a step).
  template <class Where>
  void stop_if_signalled(const Where& where) {
    const RankedEngine::Events e = run_.events(sc_.output.checkpoint_seconds, last_checkpoint_);
    const int signal = e.signal;
    checkpoint_if_due(signal != 0, e.checkpoint_clock);
    if (signal)
      throw Stopped(std::string("stopped by ") + (signal == SIGINT ? "SIGINT" : "SIGTERM") + " " + where() + "; checkpoint written: " + resume_hint());
  }
  dem::Wall& wall(int k) { return run_.engine().walls()[static_cast<std::size_t>(k)]; }
  // One step; while pushing a wall of grains, the grains' state after it on every rank (add_loads
  // reads their forces).
  void step() {
    run_.step();
    if (grains_wall() && stage_ == PassiveStage::push) run_.gather_spheres(wall_grains_);
  }
  double u() const { return run_.engine().walls()[kLeft].position - x0_; }
  void add_loads();            // this step's loads of the moving wall, far wall and floor into loads_
  void find_wall_grains();     // engine indices of the wall's grains (ids from fill_spheres_ on)
  void move_wall(double v);    // the moving wall (and its grains) at speed v
  Box current_box() const;
  std::int64_t push_step() const { return run_.engine().step_count() - step0_; }
  std::string resume_hint() const { return "continue with 'grainhodge run --resume " + out_.string() + "'"; }

  static constexpr std::size_t kFloor = 0, kLeft = 1, kRight = 2, kTop = 3;
  bool grains_wall() const { return sc_.wall == PassiveWallScenario::Wall::grains; }
  double k_max_row() const { return row_k_.empty() ? 0.0 : *std::max_element(row_k_.begin(), row_k_.end()); }

  const PassiveWallScenario& sc_;
  std::filesystem::path out_;
  RunOptions opt_;
  RankedEngine run_;  // the run's engine, on ranks with RunOptions::mpi
  Box box0_;
  double thickness_ = 0, weight_ = 0, d50_ = 0, speed_ = 0, inertial_ = 0;
  // A wall of grains: the plane kLeft sits behind a column of driven grains whose front face is
  // front_offset_ ahead of it (0 for a plane wall); the fill's spheres have the ids below
  // fill_spheres_, the wall's grains the ones from it on.
  double front_offset_ = 0;
  std::size_t fill_spheres_ = 0;
  std::vector<Eigen::Index> wall_grains_;
  std::vector<std::size_t> id_order_;
  std::vector<std::pair<std::string, std::string>> settings_;
  // The driver's state (checkpointed).
  PassiveStage stage_ = PassiveStage::unload;
  std::int64_t stage_steps_ = 0, preparation_steps_ = 0;
  double sigma0_ = 0;                     // stress found on the servo walls when unloading began [Pa]
  double earlier_seconds_ = 0;
  double height_ = 0, width_ = 0, x0_ = 0, t0_ = 0, k0_ = 0, floor_at_rest_ = 0;  // at rest, before the push
  std::int64_t step0_ = 0;
  std::uint64_t snapshots_ = 0;
  CsvWriter series_;
  double next_row_ = 0;
  WallLoads loads_;
  double kp_ = 0, kp_u_ = 0, kp_height_ = 0;
  std::vector<double> row_u_, row_k_, row_h_;  // every row's u/H, K and line of action, for the running means
  SnapshotSchedule schedule_;
  std::optional<ParaviewSeries> paraview_;
  Clock::time_point start_, last_progress_, last_checkpoint_;
  std::FILE* log_file_ = nullptr;
  bool finished_ = false;

 public:
  ~PassiveDriver() {
    if (log_file_) std::fclose(log_file_);
  }
};

void PassiveDriver::build() {
  const specimen::Packing p = specimen::read_packing(sc_.packing);
  const PassivePlan plan = plan_passive_wall(sc_, p, opt_.limits);
  box0_ = p.walls();
  thickness_ = box0_.size()[2];
  d50_ = plan.d50, weight_ = plan.weight, speed_ = plan.speed, inertial_ = plan.inertial;
  const dem::Material& m = sc_.material;
  const double dt = plan.time_step;
  std::vector<dem::Wall> walls(4);
  auto make = [&](dem::Wall& wl, int axis, bool high) {
    wl.axis = axis, wl.side = high ? -1 : +1, wl.position = high ? box0_.hi[axis] : box0_.lo[axis];
    wl.material = sc_.wall_material;
  };
  make(walls[kFloor], 1, false);
  make(walls[kLeft], 0, false);
  make(walls[kRight], 0, true);
  make(walls[kTop], 1, true);
  walls[kLeft].material.friction_angle = sc_.wall_friction_angle;
  walls[kFloor].material.friction_angle = sc_.floor_friction_angle;
  // A wall of grains: touching spheres in a column just outside the fill's left face, from a hair
  // above the floor to a hair below the top wall of the unloading (so neither loads them), the
  // plane a hair behind them; driven, they neither roll nor slide with respect to the wall.
  Vec3Array centres = p.centres;
  Eigen::VectorXd radii = p.radii;
  fill_spheres_ = p.size();
  if (grains_wall()) {
    const double r = 0.5 * (sc_.wall_grain_diameter > 0 ? sc_.wall_grain_diameter : d50_), gap = 0.05 * r;
    std::vector<Vec3> column;
    for (double y = box0_.lo[1] + r + gap; y + r + gap <= box0_.hi[1]; y += 2 * r) column.emplace_back(box0_.lo[0] - r, y, 0.5 * (box0_.lo[2] + box0_.hi[2]));
    const auto n0 = centres.cols(), n = static_cast<Eigen::Index>(column.size());
    centres.conservativeResize(3, n0 + n);
    radii.conservativeResize(n0 + n);
    for (Eigen::Index k = 0; k < n; ++k) centres.col(n0 + k) = column[static_cast<std::size_t>(k)], radii[n0 + k] = r;
    front_offset_ = 2 * r + gap;
    walls[kLeft].position = box0_.lo[0] - front_offset_;
  }
  dem::EngineParams params;
  params.dt = dt;
  params.damping = sc_.engine.damping;
  params.gravity = Vec3(0, -sc_.gravity, 0);
  params.threads = opt_.threads;
  params.planar = true;
  params.track_energy = false;
  dem::Spheres spheres = dem::make_spheres(centres, radii, m.density);  // ids: the row numbers, the column's after the fill's
  for (auto i = fill_spheres_; i < spheres.size(); ++i) spheres.driven[i] = 1;
  run_.set(std::make_unique<dem::Engine>(dem::sort_spatially(spheres), m, std::move(walls), params));
  find_wall_grains();
  const auto& s = run_.engine().spheres();
  id_order_.resize(s.size());
  std::iota(id_order_.begin(), id_order_.end(), std::size_t{0});
  std::sort(id_order_.begin(), id_order_.end(), [&](std::size_t a, std::size_t b) { return s.id[a] < s.id[b]; });
  settings_ = fixed_passive_settings(sc_);
}

void PassiveDriver::find_wall_grains() {
  const auto& s = run_.engine().spheres();
  wall_grains_.clear();
  for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(s.size()); ++i)
    if (static_cast<std::size_t>(s.id[static_cast<std::size_t>(i)]) >= fill_spheres_) wall_grains_.push_back(i);
}

void PassiveDriver::move_wall(double v) {
  wall(kLeft).velocity = v;
  run_.set_velocities(wall_grains_, Vec3(v, 0, 0), Vec3::Zero());
}

// The moving wall's load: the plane's recorded force, or the sum of the contact forces on its grains
// (the forces between two of them cancel; they touch neither the floor nor the plane).
void PassiveDriver::add_loads() {
  WallLoads& l = loads_;
  if (grains_wall()) {
    const auto& s = run_.engine().spheres();
    for (const Eigen::Index i : wall_grains_) {
      const double fx = -s.force(0, i);  // the fill pushes the wall towards −x
      l.normal += fx, l.shear += s.force(1, i), l.lever += s.position(1, i) * fx;
    }
  } else {
    const dem::Wall& w = wall(kLeft);
    // The wall's moment about z, M = Σ (x·f_y − y·f_x), with its contacts at x = x_w: Σ y·(−f_x) = M − x_w·f_y.
    l.normal += w.normal_force, l.shear += w.force[1], l.lever += w.moment[2] - w.position * w.force[1];
  }
  l.far += wall(kRight).normal_force, l.floor += wall(kFloor).normal_force, l.floor_shear += wall(kFloor).force[0];
  ++l.steps;
}

Box PassiveDriver::current_box() const {
  Box b = box0_;
  const auto& w = run_.engine().walls();
  b.lo[0] = w[kLeft].position, b.hi[0] = w[kRight].position, b.lo[1] = w[kFloor].position;
  if (stage_ == PassiveStage::unload) b.hi[1] = w[kTop].position;
  return b;
}

// The top and side walls are servo walls whose target stress falls geometrically to γ·H/2.
void PassiveDriver::unload() {
  const long n = sc_.preparation.unload_steps;
  const double sigma_end = 0.5 * weight_ / (box0_.size()[0] * thickness_);
  if (stage_steps_ == 0) {  // the stress the packing brings: its walls' after one step at rest
    step();
    const Box b = current_box();
    // The mean of the side walls that unload (both, or the far one beside a wall of grains) and the top wall.
    const double sides = grains_wall() ? 0.5 * wall(kRight).normal_force : 0.25 * (wall(kLeft).normal_force + wall(kRight).normal_force);
    sigma0_ = sides / (b.size()[1] * thickness_) + 0.5 * wall(kTop).normal_force / (b.size()[0] * thickness_);
    sigma0_ = std::max(sigma0_, sigma_end);
    ++stage_steps_, ++preparation_steps_;
    log("unload: from %.4g kPa on the walls to the mean overburden %.4g kPa in %ld steps\n", sigma0_ / 1e3, sigma_end / 1e3, n);
  }
  // A wall of grains stays where it is; the far and the top wall unload the fill against it.
  for (std::size_t k : {kLeft, kRight, kTop}) {
    if (k == kLeft && grains_wall()) continue;
    wall(static_cast<int>(k)).control = dem::Wall::Control::Force;
    wall(static_cast<int>(k)).max_speed = 4 * speed_;
  }
  while (stage_steps_ < n) {
    const double sigma = sigma0_ * std::pow(sigma_end / sigma0_, static_cast<double>(stage_steps_) / static_cast<double>(n));
    const Box b = current_box();
    wall(kLeft).target_force = wall(kRight).target_force = sigma * b.size()[1] * thickness_;
    wall(kTop).target_force = sigma * b.size()[0] * thickness_;
    step();
    ++stage_steps_, ++preparation_steps_;
    stop_if_signalled([&] { return "while unloading (step " + std::to_string(stage_steps_) + ")"; });
  }
  stage_ = PassiveStage::settle;
  stage_steps_ = 0;
}

void PassiveDriver::settle() {
  const auto& pr = sc_.preparation;
  if (stage_steps_ == 0) {
    // Off with the top wall (far above, where it meets no grain), the side walls held.
    wall(kTop).control = dem::Wall::Control::Velocity, wall(kTop).velocity = 0;
    wall(kTop).position = box0_.hi[1] + 10 * box0_.size()[1];
    for (std::size_t k : {kLeft, kRight}) wall(static_cast<int>(k)).control = dem::Wall::Control::Velocity, wall(static_cast<int>(k)).velocity = 0;
    log("settle: top wall off, side walls fixed, until the unbalanced force ratio < %.3g (at most %ld steps)\n", pr.unbalanced, pr.max_steps);
  }
  while (stage_steps_ < pr.max_steps) {
    step();
    ++stage_steps_, ++preparation_steps_;
    stop_if_signalled([&] { return "while settling (step " + std::to_string(stage_steps_) + ")"; });
    if (stage_steps_ % 50 != 0) continue;
    run_.gather(true);
    const double unbalanced = run_.engine().unbalanced_force_ratio();
    if (std::chrono::duration<double>(Clock::now() - last_progress_).count() > sc_.output.progress_seconds) {
      last_progress_ = Clock::now();
      log("settle: step %lld, unbalanced %.3g, floor load / weight %.4f\n", static_cast<long long>(stage_steps_), unbalanced,
          wall(kFloor).normal_force / weight_);
    }
    if (unbalanced < pr.unbalanced) {
      log("settle: done after %lld steps (unbalanced %.3g)\n", static_cast<long long>(stage_steps_), unbalanced);
      begin_push();
      return;
    }
  }
  throw RuntimeFailure("settling under gravity did not reach an unbalanced force ratio below " + std::to_string(pr.unbalanced) + " in " +
                       std::to_string(pr.max_steps) + " steps (raise preparation.max_steps or preparation.unbalanced)");
}

void PassiveDriver::begin_push() {
  run_.gather(false);
  const auto& s = run_.engine().spheres();
  x0_ = wall(kLeft).position;
  const double face = x0_ + front_offset_;
  width_ = wall(kRight).position - face;
  height_ = fill_height(s, face, wall(kRight).position, wall(kFloor).position, 2 * d50_);
  floor_at_rest_ = wall(kFloor).normal_force / weight_;
  loads_ = {};
  add_loads();
  k0_ = 2 * loads_.normal * width_ / (weight_ * height_);
  move_wall(speed_);
  stage_ = PassiveStage::push;
  run_.reset_reference();
  t0_ = run_.engine().time();
  step0_ = run_.engine().step_count();
  log("push: H = %.4g m, W = %.4g m, unit weight %.4g N/m3, K0 = %.3f, floor load / weight %.4f; wall at %.4g m/s (I = %.3g) to u/H = %.3f\n",
      height_, width_, weight_ / (width_ * height_ * thickness_), k0_, floor_at_rest_, speed_, inertial_, sc_.final_displacement);
  schedule_ = SnapshotSchedule(sc_.output, sc_.final_displacement, speed_ * run_.engine().params().dt / height_);
  // Positions asked anew each time: a snapshot may replace the engine with a fresh gather.
  schedule_.advance(0.0, 0, [&]() -> const Vec3Array& { return run_.positions(); }, [&](const SnapshotTarget& t) { write_snapshot(t); });
  row();
  write_checkpoint();  // at u = 0: a stopped run never prepares again
}

void PassiveDriver::push() {
  const double final_u = sc_.final_displacement;
  const auto loop_start = Clock::now();
  const std::int64_t loop_step0 = run_.engine().step_count();
  const auto write = [&](const SnapshotTarget& t) { write_snapshot(t); };
  const auto positions = [&]() -> const Vec3Array& { return run_.positions(); };  // anew each time: a snapshot may replace the engine
  while (u() / height_ < final_u) {
    if (opt_.max_steps > 0 && push_step() >= opt_.max_steps) return;
    step();
    add_loads();
    const double un = u() / height_;
    schedule_.advance(un, push_step(), positions, write);
    if (un >= next_row_ || un >= final_u) row();
    stop_if_signalled([&] { return "at push step " + std::to_string(push_step()) + ", u/H = " + std::to_string(un); });
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last_progress_).count() > sc_.output.progress_seconds) {
      last_progress_ = now;
      const double rate = static_cast<double>(run_.engine().step_count() - loop_step0) / std::chrono::duration<double>(now - loop_start).count();
      const double left = (final_u - un) * height_ / (speed_ * run_.engine().params().dt) / rate;
      log("step %lld  u/H %.4f of %.4f  K %.3f (peak %.3f)  %.0f steps/s  ETA %.0f s%s\n", static_cast<long long>(push_step()), un, final_u,
          2 * (loads_.normal / std::max(1L, loads_.steps)) * width_ / (weight_ * height_), kp_, rate, left, run_.note().c_str());
    }
  }
  schedule_.finish(write);
  finished_ = true;
}

// One row: the wall's loads averaged since the row before, per unit depth of the layer.
void PassiveDriver::row() {
  const std::string at = " at push step " + std::to_string(push_step()) + " (u/H = " + std::to_string(u() / height_) + ")";
  run_.gather(true);
  check_health(run_.engine(), sc_.watchdog, true, at);
  if (const std::string out = sphere_outside(run_.engine().spheres(), current_box(), {0}); !out.empty())
    throw RuntimeFailure(out + at + " (unstable run: lower engine.time_step_factor or the wall speed)");
  const double n = static_cast<double>(std::max(1L, loads_.steps));
  const double fx = loads_.normal / n, fy = loads_.shear / n;
  const double k = 2 * fx * width_ / (weight_ * height_);
  // The line of action of the wall's load, above the floor.
  const double y_res = fx > 0 ? (loads_.lever / loads_.normal - wall(kFloor).position) / height_ : 0.0;
  row_u_.push_back(u() / height_), row_k_.push_back(k), row_h_.push_back(y_res);
  double sum = 0, sum_h = 0;
  int count = 0;
  for (std::size_t j = row_u_.size(); j-- > 0 && row_u_[j] > row_u_.back() - sc_.peak_window + 1e-12;) sum += row_k_[j], sum_h += row_h_[j], ++count;
  // The running mean counts once its window is full (the first rows would give a short one); a
  // run shorter than the window reports the mean of all its rows.
  const auto full = [&](std::size_t j) { return row_u_[j] >= sc_.peak_window - 1e-12; };
  const std::size_t last = row_u_.size() - 1;
  const bool first_full = full(last) && (last == 0 || !full(last - 1));
  if (!full(last) || first_full || sum / count > kp_)
    kp_ = sum / count, kp_u_ = row_u_.back() - 0.5 * std::min(sc_.peak_window, row_u_.back()), kp_height_ = sum_h / count;
  const dem::Energy en = run_.engine().stored_energy();
  const Coordination z = coordination(run_.engine(), run_.engine().contacts_per_sphere());
  series_.row({static_cast<double>(push_step()), run_.engine().time() - t0_, u(), u() / height_, fx / thickness_, fy / thickness_, k, y_res,
               loads_.far / n / thickness_, loads_.floor / n / weight_, en.kinetic(), en.elastic() > 0 ? en.kinetic() / en.elastic() : 0.0, z.all,
               loads_.floor_shear / n / thickness_});
  if (run_.writer()) series_.write(out_ / "timeseries.csv");
  loads_ = {};
  while (next_row_ <= u() / height_ + 1e-12) next_row_ += sc_.output.interval_strain;
}

void PassiveDriver::write_snapshot(const SnapshotTarget& t) {
  run_.gather(true);
  ++snapshots_;
  if (!run_.writer()) return;
  const std::vector<int> contacts = run_.engine().contacts_per_sphere();
  SnapshotView v;
  v.dimension = 2;
  v.wall_faces = {true, true, true, false, false, false};  // the free surface and the layer's plane are not walls
  v.eps1 = u() / height_;
  v.step = push_step();
  v.time = run_.engine().time() - t0_;
  v.box = current_box();
  v.spheres = &run_.engine().spheres();
  v.contacts = &contacts;
  v.id_order = &id_order_;
  set_windows(v, t);
  const std::string stem = "u_" + t.label;
  write_snapshot_files(out_ / "snapshots", stem, v, run_.engine(), sc_.output.contacts, sc_.output.paraview ? &paraview_ : nullptr);
}

void PassiveDriver::checkpoint_if_due(bool stopping, bool clock_due) {
  const OutputSpec& o = sc_.output;
  const std::int64_t steps = stage_ == PassiveStage::push ? push_step() : preparation_steps_;
  const bool due = stopping || (o.checkpoint_steps > 0 && steps % o.checkpoint_steps == 0) || clock_due;
  if (!due) return;
  write_checkpoint();
  last_checkpoint_ = Clock::now();
}

constexpr const char* kPassiveCheckpointKind = "grainhodge-passive-wall-checkpoint";
constexpr std::uint64_t kPassiveCheckpointVersion = 5;  // 2: the wall's lever sum; 3: rows' line of action; 4: no stored row maximum; 5: floor shear

void PassiveDriver::write_checkpoint() {
  run_.gather(true);
  check_health(run_.engine(), sc_.watchdog, false, " before a checkpoint");  // the last one on disk is of a healthy state
  if (!run_.writer()) return;
  ArchiveWriter w;
  w.put_tag("passive-wall");
  w.put(static_cast<std::uint64_t>(run_.engine().spheres().size()));
  put_settings(w, settings_);
  w.put(static_cast<std::int64_t>(stage_));
  dem::save_engine(run_.engine(), w);
  w.put_tag("progress");
  w.put(stage_steps_), w.put(preparation_steps_), w.put(sigma0_);
  w.put(earlier_seconds_ + std::chrono::duration<double>(Clock::now() - start_).count());
  if (stage_ == PassiveStage::push) {
    w.put_tag("push");
    for (double v : {height_, width_, x0_, t0_, k0_, floor_at_rest_, next_row_, kp_, kp_u_, kp_height_}) w.put(v);
    w.put(row_u_), w.put(row_k_), w.put(row_h_);
    for (double v : {loads_.normal, loads_.shear, loads_.lever, loads_.far, loads_.floor, loads_.floor_shear}) w.put(v);
    w.put(static_cast<std::int64_t>(loads_.steps));
    w.put(step0_), w.put(snapshots_);
    w.put(series_.text());
    schedule_.save(w);
    w.put(paraview_.has_value());
    if (paraview_) paraview_->save(w);
  }
  write_archive_file(out_ / "checkpoint.bin", kPassiveCheckpointKind, kPassiveCheckpointVersion, w);
}

void PassiveDriver::restore_checkpoint() {
  const std::filesystem::path path = out_ / "checkpoint.bin";
  if (!std::filesystem::is_regular_file(path)) throw InputError("--resume: no checkpoint '" + path.string() + "'");
  ArchiveReader r = read_archive_file(path, kPassiveCheckpointKind, kPassiveCheckpointVersion);
  r.expect_tag("passive-wall");
  if (r.get_uint64() != run_.engine().spheres().size()) throw InputError(path.string() + ": written by a run of another packing");
  check_settings(path, r, settings_);
  const std::int64_t stage = r.get_int64();
  if (stage < 0 || stage > 2) r.fail(r.offset(), "passive-wall: bad stage");
  stage_ = static_cast<PassiveStage>(stage);
  run_.set(std::make_unique<dem::Engine>(dem::load_engine(r, opt_.threads)));
  find_wall_grains();
  r.expect_tag("progress");
  stage_steps_ = r.get_int64(), preparation_steps_ = r.get_int64(), sigma0_ = r.get_double(), earlier_seconds_ = r.get_double();
  if (stage_ == PassiveStage::push) {
    r.expect_tag("push");
    for (double* v : {&height_, &width_, &x0_, &t0_, &k0_, &floor_at_rest_, &next_row_, &kp_, &kp_u_, &kp_height_}) *v = r.get_double();
    row_u_ = r.get<std::vector<double>>(), row_k_ = r.get<std::vector<double>>(), row_h_ = r.get<std::vector<double>>();
    if (row_u_.size() != row_k_.size() || row_u_.size() != row_h_.size()) r.fail(r.offset(), "push: rows of u, K and height differ in number");
    for (double* v : {&loads_.normal, &loads_.shear, &loads_.lever, &loads_.far, &loads_.floor, &loads_.floor_shear}) *v = r.get_double();
    loads_.steps = static_cast<long>(r.get_int64());
    step0_ = r.get_int64(), snapshots_ = r.get_uint64();
    try {
      series_.restore(r.get_string());
    } catch (const std::invalid_argument&) {
      r.fail(r.offset(), "push: the time series has another header");
    }
    schedule_.load(r);
    paraview_.reset();
    if (r.get_bool()) {
      paraview_.emplace(out_ / "snapshots");
      paraview_->load(r);
    }
  }
  r.expect_end();
  log("resumed from %s in stage %s\n", path.c_str(), stage_ == PassiveStage::unload ? "unload" : stage_ == PassiveStage::settle ? "settle" : "push");
}

void PassiveDriver::write_summary() {
  if (!run_.writer()) return;
  Json j;
  j["scenario"] = sc_.source;
  j["test"] = "passive_wall";
  j["spheres"] = fill_spheres_;
  j["wall"] = grains_wall() ? "grains" : "plane";
  j["wall_grains"] = wall_grains_.size();
  j["d50_m"] = d50_;
  j["time_step_s"] = run_.engine().params().dt;
  j["wall_speed_m_per_s"] = speed_;
  j["inertial_number"] = inertial_;
  j["fill_height_m"] = height_;
  j["fill_width_m"] = width_;
  j["layer_thickness_m"] = thickness_;
  j["unit_weight_n_per_m3"] = weight_ / (width_ * height_ * thickness_);
  j["floor_load_over_weight_at_rest"] = floor_at_rest_;
  j["k0"] = k0_;
  j["kp"] = kp_;
  j["kp_u_over_h"] = kp_u_;
  j["kp_window_u_over_h"] = sc_.peak_window;
  j["kp_window_full"] = !row_u_.empty() && row_u_.back() >= sc_.peak_window - 1e-12;  // false: the run was shorter than the window
  j["k_max_row"] = k_max_row();
  j["resultant_height_over_h_at_peak"] = kp_height_;
  j["phi_rankine_deg"] = std::asin((kp_ - 1) / (kp_ + 1)) * kDegreesPerRadian;
  j["final_u_over_h"] = u() / height_;
  j["preparation_steps"] = preparation_steps_;
  j["push_steps"] = push_step();
  j["snapshots"] = snapshots_;
  j["wall_seconds"] = earlier_seconds_ + std::chrono::duration<double>(Clock::now() - start_).count();
  if (const dem::MpiDomain* d = run_.domain()) {
    j["mpi_ranks"] = d->ranks();
    j["domain_rebuilds"] = d->redistributions();
  }
  Json params = Json::object();
  schema::JsonWriter writer(params);
  passive_fields(writer, sc_);
  j["parameters"] = params;
  write_json(out_ / "summary.json", j);
}

PassiveWallSummary PassiveDriver::run() {
  start_ = last_progress_ = last_checkpoint_ = Clock::now();
  build();
  if (run_.writer()) {
    std::filesystem::create_directories(out_ / "snapshots");
    log_file_ = std::fopen((out_ / "run.log").c_str(), "a");
    if (!log_file_) throw RuntimeFailure("cannot write " + (out_ / "run.log").string() + ": " + std::strerror(errno));
  }
  log("grainhodge run%s: passive wall, %zu spheres (%zu of them the wall's grains), d50 = %.3g mm, dt = %.3g s, wall friction %.1f deg, floor friction %.1f deg, "
      "gravity %.4g m/s2, wall speed %.4g m/s (I = %.3g), to u/H = %.3f\n",
      opt_.resume ? " (resumed)" : "", run_.engine().spheres().size(), wall_grains_.size(), d50_ * 1e3, run_.engine().params().dt, sc_.wall_friction_angle * kDegreesPerRadian,
      sc_.floor_friction_angle * kDegreesPerRadian, sc_.gravity, speed_, inertial_, sc_.final_displacement);
  if (opt_.resume) restore_checkpoint();
  if (opt_.mpi) {
    run_.split();
    log("split into %d domains, one per MPI rank (%zu spheres and %zu ghosts on rank 0, %d threads each)\n", run_.domain()->ranks(),
        run_.domain()->own_spheres(), run_.domain()->ghosts(), run_.engine().threads());
  }
  if (stage_ == PassiveStage::unload) unload();
  if (stage_ == PassiveStage::settle) settle();
  push();
  PassiveWallSummary s;
  s.spheres = fill_spheres_;
  s.d50 = d50_, s.time_step = run_.engine().params().dt, s.wall_speed = speed_, s.inertial_number = inertial_;
  s.height = height_, s.width = width_, s.unit_weight = weight_ / (width_ * height_ * thickness_);
  s.floor_load_at_rest = floor_at_rest_, s.k0 = k0_, s.kp = kp_, s.kp_displacement = kp_u_, s.k_max_row = k_max_row(), s.resultant_height_at_peak = kp_height_;
  s.phi_rankine_deg = std::asin((kp_ - 1) / (kp_ + 1)) * kDegreesPerRadian;
  s.final_displacement = u() / height_;
  s.preparation_steps = preparation_steps_, s.push_steps = push_step(), s.snapshots = snapshots_;
  s.wall_seconds = earlier_seconds_ + std::chrono::duration<double>(Clock::now() - start_).count();
  if (finished_ || opt_.max_steps > 0) write_summary();
  if (!finished_) write_checkpoint();
  return s;
}

}  // namespace

void preflight(const PassiveWallScenario& scenario, const GuardLimits& limits) {
  plan_passive_wall(scenario, specimen::read_packing(scenario.packing), limits);
}

PassiveWallSummary run_passive_wall(const PassiveWallScenario& scenario, const std::filesystem::path& out, const RunOptions& options) {
  std::vector<std::string> problems;
  check(scenario, [&](const std::string& p) { problems.push_back(p); });
  if (!problems.empty()) throw InputError(scenario.source + ": " + problems.front());
  const StopSignalHandlers handlers;
  PassiveDriver d(scenario, out, options);
  return d.run();
}

}  // namespace gh::scenario
