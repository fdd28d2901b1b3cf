#include "scenario/compression_test.hpp"

#include <algorithm>
#include <csignal>
#include <chrono>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <numeric>

#include "core/error.hpp"
#include "core/json.hpp"
#include "dem/engine.hpp"
#include "dem/mpi_domain.hpp"
#include "scenario/lateral_boundary.hpp"
#include "scenario/membrane.hpp"
#include "scenario/output.hpp"
#include "scenario/preflight.hpp"
#include "scenario/ranked_engine.hpp"
#include "scenario/run_checkpoint.hpp"
#include "scenario/snapshot_schedule.hpp"
#include "scenario/stop_signal.hpp"
#include "scenario/timeseries.hpp"
#include "scenario/watchdog.hpp"
#include "specimen/packing.hpp"

namespace gh::scenario {

double mass_median_diameter(const Eigen::VectorXd& radius) {
  std::vector<double> r(radius.data(), radius.data() + radius.size());
  std::sort(r.begin(), r.end());
  double total = 0;
  for (double x : r) total += x * x * x;
  double acc = 0;
  for (double x : r) {
    acc += x * x * x;
    if (acc >= 0.5 * total) return 2.0 * x;
  }
  return 2.0 * r.back();
}

double loading_strain_rate(const LoadingSpec& l, double d50, double density) {
  if (l.strain_rate) return *l.strain_rate;
  const double inertial = l.inertial_number ? *l.inertial_number : 1e-3;
  return inertial / (d50 * std::sqrt(density / l.confining_stress));
}

namespace {

using Clock = std::chrono::steady_clock;

dem::Wall plate(int axis, bool high, const Box& box, const dem::WallMaterial& material) {
  dem::Wall w;
  w.axis = axis;
  w.side = high ? -1 : +1;
  w.position = high ? box.hi[axis] : box.lo[axis];
  w.material = material;  // frictionless (the paper)
  return w;
}

}  // namespace

// The test as a stage machine (run_checkpoint.hpp: Stage): each stage runs to its end and hands
// over to the next; a run resumed from a checkpoint enters the stage it was stopped in. The
// outputs of the shearing stage (time series, snapshot schedule, ParaView series), the watchdog
// and the checkpoint codec live in their own files; the driver owns the engine, the walls it
// drives and the lateral boundary, and says when each of them acts.
class Driver {
 public:
  Driver(const Scenario& sc, const std::filesystem::path& out, const RunOptions& opt)
      : sc_(sc), out_(out), opt_(opt), outputs_{TimeSeries(sc.output.energy_balance, sc.output.interval_strain), {}, {}}, run_(opt.mpi) {}

  // Builds the test (and restores its checkpoint with RunOptions::resume); nothing is run.
  void start();
  // Runs the stages until ε1 reaches `until_strain` or the final strain, calling `on_row` after
  // every time series row of the shearing stage; returns the summary so far. summary.json, which
  // marks a run as complete (`run --resume` refuses to continue one that has it), is written when
  // the final strain is reached, or always with `write_summary_json`.
  RunSummary advance(double until_strain, const std::function<void()>& on_row, bool write_summary_json);

  bool finished() const { return finished_; }
  double strain() const { return eps1(); }
  const dem::Engine& engine() const { return run_.engine(); }
  const std::string& time_series_text() const { return outputs_.series.text(); }
  const std::vector<std::size_t>& id_order() const { return id_order_; }
  void checkpoint() { write_checkpoint(); }

 private:
  // Progress and events: to stderr (unless quiet) and always to the run's log file (rank 0's).
  void log(const char* fmt, auto... args) {
    if (!run_.writer()) return;
    if (!opt_.quiet) {
      std::fprintf(stderr, fmt, args...);
      std::fflush(stderr);
    }
    if (log_file_) {
      std::fprintf(log_file_.get(), fmt, args...);
      std::fflush(log_file_.get());
    }
  }
  struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::unique_ptr<std::FILE, FileCloser> log_file_;  // out/run.log, appended to on --resume
  void build();  // specimen, walls, lateral boundary and engine from the scenario
  // The run's dynamics are run_'s (ranked_engine.hpp: one engine, or this rank's domain that the
  // engine follows); the membrane reads the spheres through the domain.
  void boundary_before_step();
  void split_into_domains();
  // Once per step: the stop signal and whether rank 0's clock asks for a checkpoint, the same on
  // every rank (RankedEngine::events); `clock_due`: whether rank 0's clock asks for anything else.
  RankedEngine::Events events() const { return run_.events(sc_.output.checkpoint_seconds, last_checkpoint_); }
  bool agreed(bool clock_due);
  // For progress lines on ranks: ", N domain rebuilds" ("" in one process).
  std::string domain_note() const { return run_.note(); }
  void run_stages(double until_strain);
  void consolidate_stage(const char* what);
  void begin_shear();
  void shear_loop(double until_strain);
  void checkpoint_if_due(bool stopping, bool clock_due);
  void write_checkpoint();
  void restore_checkpoint();
  void health() const;  // the watchdog at the current step
  void output_row();
  void write_snapshot(const SnapshotTarget& t);
  void write_summary() const;
  std::string resume_hint() const { return "continue with 'grainhodge run --resume " + out_.string() + "'"; }
  bool shearing() const { return state_.stage == Stage::shearing; }
  std::int64_t shear_step() const { return run_.engine().step_count() - state_.step0; }
  Box current_box() const;
  double eps1() const { return shearing() ? (state_.h0 - current_box().size()[1]) / state_.h0 : 0.0; }
  double stress(int axis) const;  // mean normal stress on the faces normal to axis [Pa]
  Vec3 stresses() const { return {stress(0), stress(1), stress(2)}; }
  void set_plate_targets();
  void sort_ids();

  const Scenario& sc_;
  std::filesystem::path out_;
  RunOptions opt_;
  RunSummary sum_;
  RunEstimate estimate_;  // preflight()
  RunState state_;
  ShearOutputs outputs_;
  RankedEngine run_;  // the run's engine, on ranks with RunOptions::mpi
  std::unique_ptr<LateralBoundary> boundary_;
  std::optional<MembraneParams> membrane_params_;
  Vec3 max_speed_ = Vec3::Zero();                    // of every servo wall [m/s]
  int wall_y_[2] = {-1, -1}, wall_z_[2] = {-1, -1};  // driver-owned walls (z only in 3D plane strain)
  std::optional<Box> layer_;                         // 2D: the packing's box, whose z range is the layer
  std::vector<std::size_t> id_order_;
  Clock::time_point start_time_, last_progress_, last_checkpoint_;
  std::function<void()> on_row_;  // advance()'s callback
  bool finished_ = false;         // the final strain is reached
};

Box Driver::current_box() const {
  Box b;
  const auto& w = run_.engine().walls();
  b.lo[1] = w[static_cast<std::size_t>(wall_y_[0])].position;
  b.hi[1] = w[static_cast<std::size_t>(wall_y_[1])].position;
  if (wall_z_[0] >= 0) {
    b.lo[2] = w[static_cast<std::size_t>(wall_z_[0])].position;
    b.hi[2] = w[static_cast<std::size_t>(wall_z_[1])].position;
  }
  if (layer_) b.lo[2] = layer_->lo[2], b.hi[2] = layer_->hi[2];
  boundary_->extents(run_.engine(), b);
  return b;
}

double Driver::stress(int axis) const {
  const Box b = current_box();
  const auto& w = run_.engine().walls();
  if (axis == 1)  // σ1: the top plate, the one that is driven
    return w[static_cast<std::size_t>(wall_y_[1])].normal_force / face_area(b, 1);
  if (axis == 2 && wall_z_[0] >= 0)
    return 0.5 * (w[static_cast<std::size_t>(wall_z_[0])].normal_force + w[static_cast<std::size_t>(wall_z_[1])].normal_force) /
           face_area(b, 2);
  if (axis == 2 && layer_) return 0.0;  // 2D: nothing confines the layer out of its plane (docs/scenario.md, "2D")
  return boundary_->stress(run_.engine(), axis, b);
}

// During consolidation the plates and z walls are servo walls at σc like the lateral boundary.
void Driver::set_plate_targets() {
  const Box b = current_box();
  auto& w = run_.engine().walls();
  for (int k : wall_y_) w[static_cast<std::size_t>(k)].target_force = sc_.loading.confining_stress * face_area(b, 1);
  if (wall_z_[0] >= 0)
    for (int k : wall_z_) w[static_cast<std::size_t>(k)].target_force = sc_.loading.confining_stress * face_area(b, 2);
}

void Driver::sort_ids() {
  const auto& s = run_.engine().spheres();
  id_order_.resize(s.size());
  std::iota(id_order_.begin(), id_order_.end(), std::size_t{0});
  std::sort(id_order_.begin(), id_order_.end(), [&](std::size_t a, std::size_t b) { return s.id[a] < s.id[b]; });
}

void Driver::build() {
  // --- specimen (read before anything is written, so a bad packing leaves no trace) ---
  // and checked against what the run will need (unit slips, memory) before anything is allocated.
  const specimen::Packing packing = load_specimen(sc_);
  estimate_ = preflight(sc_, packing, opt_.limits);
  const Box box0 = packing.walls();
  const dem::Material& mat = sc_.material;
  auto spheres = dem::sort_spatially(dem::make_spheres(packing.centres, packing.radii, mat.density));
  sum_.spheres = packing.size();
  // d50, the loading rate, I and dt as the preflight computed them (one formula each).
  sum_.d50 = estimate_.d50;
  sum_.strain_rate = estimate_.strain_rate;
  sum_.inertial_number = estimate_.inertial_number;
  const double sqrt_rho_p = std::sqrt(mat.density / sc_.loading.confining_stress);
  state_.spheres = sum_.spheres;
  state_.strain_rate = sum_.strain_rate;
  state_.settings = fixed_settings(sc_);
  ShearReference& ref = state_.reference;
  ref.solid_volume = packing.solid_volume();
  sum_.initial_void_ratio = (box0.volume() - ref.solid_volume) / ref.solid_volume;
  ref.d50 = sum_.d50;
  ref.density = mat.density;
  ref.confining_stress = sc_.loading.confining_stress;
  ref.triaxial = sc_.type == TestType::Triaxial;
  ref.planar = packing.dimension == 2;
  if (ref.planar) layer_ = box0;

  // --- walls ---
  std::vector<dem::Wall> walls;
  wall_y_[0] = static_cast<int>(walls.size()), walls.push_back(plate(1, false, box0, sc_.wall_material));
  wall_y_[1] = static_cast<int>(walls.size()), walls.push_back(plate(1, true, box0, sc_.wall_material));
  if (sc_.type == TestType::PlaneStrain && !layer_) {
    wall_z_[0] = static_cast<int>(walls.size()), walls.push_back(plate(2, false, box0, sc_.wall_material));
    wall_z_[1] = static_cast<int>(walls.size()), walls.push_back(plate(2, true, box0, sc_.wall_material));
  }
  // Quasi-static bound of every servo wall: it may strain the specimen no faster than the
  // strain rate of the inertial number max_inertial_number, or four times the loading rate if
  // that is larger: in plane strain the lateral rate is ε̇3 = ε̇1 + ε̇v, and a dense sand dilating
  // at dεv/dε1 ≈ 1–1.5 after the peak needs up to 2.5·ε̇1 (a bound of 2·ε̇1 was measured to let
  // σ3 lag by 10 %). The two walls of an axis moving at v strain it at 2v/L.
  const double rate_max = std::max(sc_.servo.max_inertial_number / (sum_.d50 * sqrt_rho_p), 4.0 * sum_.strain_rate);
  max_speed_ = 0.5 * rate_max * box0.size();
  std::vector<int> lateral_axes = {0};
  if (sc_.type == TestType::Triaxial) lateral_axes.push_back(2);
  if (sc_.lateral_boundary == LateralBoundaryType::Membrane) {
    MembraneParams mp;
    mp.confining_stress = sc_.loading.confining_stress;
    mp.grid_spacing = sc_.membrane.grid_spacing > 0 ? sc_.membrane.grid_spacing : 0.5 * packing.radii.minCoeff();
    mp.smoothing = sc_.membrane.smoothing > 0 ? sc_.membrane.smoothing : sum_.d50;
    mp.update_interval = sc_.membrane.update_interval;
    mp.guide_loose_grains = sc_.membrane.loose_grains == LooseGrains::Guided;
    mp.span_pores = sc_.membrane.pores == MembranePores::Spanned;
    mp.planar = ref.planar;
    // Default: the plate speed (ε̇·h; h before consolidation, known already).
    mp.loose_grain_speed = sc_.membrane.loose_grain_speed > 0 ? sc_.membrane.loose_grain_speed : sum_.strain_rate * box0.size()[1];
    membrane_params_ = mp;
    boundary_ = std::make_unique<Membrane>(lateral_axes, mp);
  } else {
    boundary_ = std::make_unique<ServoWalls>(lateral_axes, sc_.loading.confining_stress, sc_.servo.gain, sc_.servo.integral_steps, max_speed_,
                                            sc_.wall_material);
  }
  // Consolidation: the driver's walls (plates, plane strain z walls) are the engine's
  // proportional servo walls at σc; they need not track a steady motion, so no integral term.
  for (dem::Wall& w : walls) {
    w.control = dem::Wall::Control::Force;
    w.servo_gain = sc_.servo.gain;
    w.max_speed = max_speed_[w.axis];
  }
  boundary_->add_walls(box0, walls);

  dem::EngineParams params;
  params.dt = estimate_.time_step;
  params.damping = sc_.engine.damping;
  params.track_energy = sc_.output.energy_balance;
  params.threads = opt_.threads;
  params.planar = ref.planar;
  sum_.time_step = params.dt;
  run_.set(std::make_unique<dem::Engine>(std::move(spheres), mat, std::move(walls), params));
  sort_ids();
}

void Driver::start() {
  start_time_ = last_progress_ = Clock::now();
  build();
  if (run_.writer()) {
    std::filesystem::create_directories(out_ / "snapshots");
    log_file_.reset(std::fopen((out_ / "run.log").c_str(), "a"));
    if (!log_file_) throw RuntimeFailure("cannot write " + (out_ / "run.log").string() + ": " + std::strerror(errno));
  }
  log("grainhodge run%s: %s, %s, %zu spheres, d50 = %.3g mm, dt = %.3g s, strain rate %.4g 1/s (I = %.3g), "
      "about %lld shearing steps, memory estimate %s\n",
      opt_.resume ? " (resumed)" : "", to_string(sc_.type).c_str(), boundary_->name().c_str(), sum_.spheres, sum_.d50 * 1e3,
      sum_.time_step, sum_.strain_rate, sum_.inertial_number, static_cast<long long>(estimate_.shear_steps),
      format_bytes(estimate_.memory_bytes).c_str());
  for (const std::string& w : estimate_.warnings) log("warning: %s\n", w.c_str());
  last_checkpoint_ = Clock::now();
  if (opt_.resume) restore_checkpoint();
  if (opt_.mpi) split_into_domains();
  finished_ = shearing() && eps1() >= sc_.loading.final_strain;
}

void Driver::split_into_domains() {
  run_.split();
  const dem::MpiDomain& d = *run_.domain();
  boundary_->read_through(&d);
  log("split into %d domains, one per MPI rank (%zu spheres and %zu ghosts on rank 0, %d threads each)\n", d.ranks(), d.own_spheres(),
      d.ghosts(), run_.engine().threads());
}

void Driver::boundary_before_step() {
  // On ranks the boundary reads the spheres through the domain and gathers into the engine only
  // those it needs (the membrane: its hit grains); the engine's others stay as they were.
  const bool loads = run_.on_ranks() && boundary_->updates_loads(run_.engine().step_count());
  boundary_->before_step(run_.engine(), current_box());
  if (loads) run_.set_external_loads();
}

bool Driver::agreed(bool clock_due) {
  int e = run_.writer() && clock_due;
  run_.agree({&e, 1});
  return e != 0;
}

RunSummary Driver::advance(double until_strain, const std::function<void()>& on_row, bool write_summary_json) {
  struct Forget {  // the callback is the caller's: never kept past this call, even when it throws
    std::function<void()>& f;
    ~Forget() { f = nullptr; }
  } forget{on_row_};
  on_row_ = on_row;
  if (!finished_) run_stages(until_strain);
  sum_.wall_seconds = state_.earlier_seconds + std::chrono::duration<double>(Clock::now() - start_time_).count();
  sum_.consolidation_steps = state_.consolidation_steps;
  sum_.snapshots = state_.snapshots;
  sum_.plate_speed = state_.reference.plate_speed;
  sum_.peak_phi_deg = outputs_.series.peak_phi_deg();
  sum_.peak_eps1 = outputs_.series.peak_eps1();
  sum_.sigma1_at_start = outputs_.series.sigma1_at_start();
  sum_.max_lateral_error = outputs_.series.max_lateral_error();
  if (finished_ || write_summary_json) write_summary();
  return sum_;
}

void Driver::run_stages(double until_strain) {
  for (;;) {
    switch (state_.stage) {
      case Stage::consolidation_frictionless:
        if (sc_.consolidation.frictionless) {
          // As the packing was made: no friction and no rolling resistance, so the grains slide
          // into a dense arrangement instead of arching behind the walls (a cut specimen starts
          // with gaps at its faces). A run resumed in this stage has the material in its engine.
          if (state_.stage_steps == 0) {
            dem::Material smooth = sc_.material;
            smooth.friction_angle = 0.0;
            smooth.rolling_limit = 0.0;
            run_.set_material(smooth);
          }
          consolidate_stage("frictionless");
          run_.set_material(sc_.material);
        }
        state_.stage = Stage::consolidation;
        state_.stage_steps = 0;
        break;
      case Stage::consolidation:
        consolidate_stage("with friction");
        begin_shear();
        write_checkpoint();  // at ε1 = 0: a stopped run never has to consolidate again
        break;
      case Stage::shearing:
        shear_loop(until_strain);
        return;
    }
  }
}

void Driver::write_summary() const {
  if (!run_.writer()) return;
  Json j;
  j["scenario"] = sc_.source;
  j["test"] = to_string(sc_.type);
  j["lateral_boundary"] = boundary_->name();
  j["spheres"] = sum_.spheres;
  j["d50_m"] = sum_.d50;
  j["initial_void_ratio"] = sum_.initial_void_ratio;  // between the initial walls, as specimen.json's e0
  j["time_step_s"] = sum_.time_step;
  j["strain_rate_per_s"] = sum_.strain_rate;
  j["inertial_number"] = sum_.inertial_number;
  j["plate_speed_m_per_s"] = sum_.plate_speed;
  j["servo_gain"] = sc_.servo.gain;
  j["servo_integral_steps"] = sc_.servo.integral_steps;
  j["servo_max_speed_m_per_s"] = {max_speed_[0], max_speed_[1], max_speed_[2]};
  if (membrane_params_) {
    j["membrane_grid_spacing_m"] = membrane_params_->grid_spacing;
    j["membrane_smoothing_m"] = membrane_params_->smoothing;
    j["membrane_update_interval_steps"] = membrane_params_->update_interval;
  }
  j["sigma1_at_start_pa"] = sum_.sigma1_at_start;
  j["confining_stress_pa"] = sc_.loading.confining_stress;
  j["initial_height_m"] = state_.h0;
  j["consolidation_steps"] = sum_.consolidation_steps;
  j["shear_steps"] = sum_.shear_steps;
  j["final_strain"] = sum_.final_strain;
  j["peak_phi_deg"] = sum_.peak_phi_deg;
  j["peak_eps1"] = sum_.peak_eps1;
  j["max_lateral_stress_error"] = sum_.max_lateral_error;
  j["snapshots"] = sum_.snapshots;
  j["wall_seconds"] = sum_.wall_seconds;
  if (const dem::MpiDomain* d = run_.domain()) {
    j["mpi_ranks"] = d->ranks();
    j["domain_rebuilds"] = d->redistributions();
  } else {
    j["neighbour_rebuilds"] = run_.engine().neighbour_rebuilds();
    j["neighbour_refreshes"] = run_.engine().neighbour_refreshes();
  }
  j["parameters"] = parameters_json(sc_);  // every scenario key as read
  write_json(out_ / "summary.json", j);
}

// Writes a checkpoint when one is due (output.checkpoint_steps / checkpoint_seconds), and always
// when the run is about to stop.
// `clock_due`: output.checkpoint_seconds have passed (events(): rank 0's clock).
void Driver::checkpoint_if_due(bool stopping, bool clock_due) {
  const OutputSpec& o = sc_.output;
  const std::int64_t steps = shearing() ? shear_step() : run_.engine().step_count();
  const bool due = stopping || clock_due || (o.checkpoint_steps > 0 && steps % o.checkpoint_steps == 0);
  if (!due) return;
  write_checkpoint();
  last_checkpoint_ = Clock::now();
}

// Every face at σc (the plates each on its own) and the grains at rest, checked every 50 steps.
void Driver::consolidate_stage(const char* what) {
  const ConsolidationSpec& c = sc_.consolidation;
  const double sc = sc_.loading.confining_stress;
  log("consolidation (%s): target every wall stress within %.2f %% of %.1f kPa and unbalanced force ratio < %.3g; "
      "at most %ld steps\n", what, 100 * c.stress_tolerance, sc / 1e3, c.unbalanced, c.max_steps);
  // The ETA follows the trend of the distance to the target, max(stress error / tolerance,
  // unbalanced / limit) (1: reached), between progress lines: consolidation converges roughly
  // exponentially, so log(distance) is extrapolated to 0 at its latest slope.
  const auto stage_start = Clock::now();
  const std::int64_t stage_step0 = state_.stage_steps;
  double last_distance = 0;
  std::int64_t last_distance_step = -1;
  while (state_.stage_steps < c.max_steps) {
    set_plate_targets();
    boundary_before_step();
    run_.step();
    const std::int64_t k = ++state_.stage_steps;
    ++state_.consolidation_steps;
    const RankedEngine::Events ev = events();
    const int signal = ev.signal;
    const bool stop_for_test = opt_.max_consolidation_steps > 0 && state_.consolidation_steps >= opt_.max_consolidation_steps;
    checkpoint_if_due(signal || stop_for_test, ev.checkpoint_clock);
    if (signal || stop_for_test)
      throw Stopped(std::string("stopped by ") + (stop_for_test ? "RunOptions::max_consolidation_steps" : signal == SIGINT ? "SIGINT" : "SIGTERM") +
                           " during consolidation (" + what + ", step " + std::to_string(k) + "); checkpoint written: " + resume_hint());
    if (k % 50 != 0) continue;
    const Box b = current_box();
    const auto& w = run_.engine().walls();
    double worst = 0;
    const char* worst_face = "";
    auto consider = [&](double stress_pa, const char* face) {
      if (std::abs(stress_pa / sc - 1) >= worst) worst = std::abs(stress_pa / sc - 1), worst_face = face;
    };
    consider(w[static_cast<std::size_t>(wall_y_[0])].normal_force / face_area(b, 1), "bottom plate");
    consider(w[static_cast<std::size_t>(wall_y_[1])].normal_force / face_area(b, 1), "top plate");
    consider(stress(0), "x faces");
    if (!layer_) consider(stress(2), "z faces");
    const auto now = Clock::now();
    if (agreed(std::chrono::duration<double>(now - last_progress_).count() > sc_.output.progress_seconds)) {
      last_progress_ = now;
      run_.gather(true);
      const double unbalanced = run_.engine().unbalanced_force_ratio();
      const double distance = std::max(worst / c.stress_tolerance, unbalanced / c.unbalanced);
      const double rate = static_cast<double>(k - stage_step0) / std::chrono::duration<double>(now - stage_start).count();
      char eta[64] = "ETA unknown (not yet converging)";
      if (last_distance_step >= 0 && distance > 1 && distance < last_distance) {
        const double slope = std::log(distance / last_distance) / static_cast<double>(k - last_distance_step);
        const double steps_left = std::min(std::log(distance) / -slope, static_cast<double>(c.max_steps - k));
        std::snprintf(eta, sizeof eta, "ETA ~%.0f s (trend)", steps_left / rate);
      }
      last_distance = distance, last_distance_step = k;
      log("consolidation (%s): step %lld of at most %ld, %.0f steps/s, worst wall stress error %.2f %% (%s), unbalanced %.3g, %s%s\n",
          what, static_cast<long long>(k), c.max_steps, rate, 100 * worst, worst_face, unbalanced, eta, domain_note().c_str());
    }
    if (worst < c.stress_tolerance && (run_.gather(true), run_.engine().unbalanced_force_ratio() < c.unbalanced)) {
      const double e = (b.volume() - state_.reference.solid_volume) / state_.reference.solid_volume;
      log("consolidation (%s): done after %lld steps (worst wall stress error %.2f %%, void ratio %.4f)\n", what,
          static_cast<long long>(k), 100 * worst, e);
      return;
    }
  }
  throw RuntimeFailure("consolidation (" + std::string(what) + ") to " + std::to_string(sc / 1e3) + " kPa did not converge in " +
                       std::to_string(c.max_steps) +
                       " steps (raise consolidation.max_steps or loosen consolidation.stress_tolerance / unbalanced)");
}

void Driver::begin_shear() {
  // Loading: bottom fixed, top down at constant speed; z walls fixed in plane strain.
  auto& w = run_.engine().walls();
  const Box b0 = current_box();
  state_.h0 = b0.size()[1];
  state_.reference.volume = b0.volume();
  state_.reference.plate_speed = sum_.strain_rate * state_.h0;
  for (int k : wall_y_) w[static_cast<std::size_t>(k)].control = dem::Wall::Control::Velocity;
  w[static_cast<std::size_t>(wall_y_[0])].velocity = 0.0;
  w[static_cast<std::size_t>(wall_y_[1])].velocity = -state_.reference.plate_speed;
  if (wall_z_[0] >= 0)
    for (int k : wall_z_) {
      w[static_cast<std::size_t>(k)].control = dem::Wall::Control::Velocity;
      w[static_cast<std::size_t>(k)].velocity = 0.0;
    }
  state_.stage = Stage::shearing;
  // ε1 = 0: displacements, rotations, time and energies count from here.
  run_.gather(sc_.output.energy_balance);  // the bookkeeping's start needs the contacts' springs too
  run_.reset_reference();
  run_.reset_energy();
  state_.t0 = run_.engine().time();
  state_.step0 = run_.engine().step_count();
  const double strain_per_step = state_.reference.plate_speed * run_.engine().params().dt / state_.h0;
  outputs_.schedule = SnapshotSchedule(sc_.output, sc_.loading.final_strain, strain_per_step);
  // Positions asked anew each time: writing a snapshot may replace the engine with a fresh gather.
  outputs_.schedule.advance(
      0.0, 0, [&]() -> const Vec3Array& { return run_.engine().spheres().position; }, [&](const SnapshotTarget& t) { write_snapshot(t); });
  output_row();
}

void Driver::shear_loop(double until_strain) {
  const OutputSpec& o = sc_.output;
  const double final_strain = sc_.loading.final_strain;
  const double stop_strain = std::min(until_strain, final_strain);
  const auto loop_start = Clock::now();
  const std::int64_t loop_step0 = run_.engine().step_count();
  const auto write = [&](const SnapshotTarget& t) { write_snapshot(t); };
  const auto positions = [&]() -> const Vec3Array& { return run_.positions(); };
  while (eps1() < stop_strain) {
    if (opt_.max_steps > 0 && shear_step() >= opt_.max_steps) break;
    boundary_before_step();
    run_.step();
    outputs_.series.add_step(stresses());
    const double e = eps1();
    outputs_.schedule.advance(e, shear_step(), positions, write);
    if (outputs_.series.due(e, final_strain)) output_row();
    const auto now = Clock::now();
    const RankedEngine::Events ev = events();
    const int signal = ev.signal;
    checkpoint_if_due(signal != 0, ev.checkpoint_clock);
    if (signal)
      throw Stopped(std::string("stopped by ") + (signal == SIGINT ? "SIGINT" : "SIGTERM") + " at shear step " +
                           std::to_string(shear_step()) + ", eps1 = " + std::to_string(e) +
                           "; outputs flushed and checkpoint written: " + resume_hint());
    if (std::chrono::duration<double>(now - last_progress_).count() > o.progress_seconds) {
      last_progress_ = now;
      const double secs = std::chrono::duration<double>(now - loop_start).count();
      const double rate = static_cast<double>(run_.engine().step_count() - loop_step0) / secs;
      const double remaining = (final_strain - e) / (sum_.strain_rate * run_.engine().params().dt) / rate;
      log("step %lld  eps1 %.4f of %.4f  sigma1 %.1f kPa  sigma3 %.1f kPa  %.0f steps/s  ETA %.0f s%s\n",
          static_cast<long long>(shear_step()), e, final_strain, stress(1) / 1e3, stress(0) / 1e3, rate, remaining,
          domain_note().c_str());
    }
  }
  sum_.shear_steps = shear_step();
  sum_.final_strain = eps1();
  // Rounding can leave the final target a hair above the last strain reached.
  if (eps1() >= final_strain) {
    outputs_.schedule.finish(write);
    finished_ = true;
  }
}

void Driver::write_snapshot(const SnapshotTarget& t) {
  run_.gather(true);
  ++state_.snapshots;
  if (!run_.writer()) return;
  const std::vector<int> contacts = run_.engine().contacts_per_sphere();
  SnapshotView v;
  v.dimension = layer_ ? 2 : 3;
  if (layer_) v.wall_faces[4] = v.wall_faces[5] = false;  // no z walls: the plane holds the layer
  v.eps1 = eps1();
  v.step = shear_step();
  v.time = run_.engine().time() - state_.t0;
  v.box = current_box();
  v.spheres = &run_.engine().spheres();
  v.contacts = &contacts;
  v.id_order = &id_order_;
  set_windows(v, t);
  SurfaceMesh membrane;
  if (boundary_->surface(membrane)) {
    v.membrane = &membrane;
    for (int a : boundary_->axes()) v.wall_faces[static_cast<std::size_t>(2 * a)] = v.wall_faces[static_cast<std::size_t>(2 * a + 1)] = false;
  }
  const std::string stem = "eps_" + t.label;
  write_snapshot_files(out_ / "snapshots", stem, v, run_.engine(), sc_.output.contacts, sc_.output.paraview ? &outputs_.paraview : nullptr);
}

void Driver::output_row() {
  run_.gather(true);
  const Box b = current_box();
  // No sphere may leave the specimen (a servo wall running away, an unstable step): through the
  // driver's walls (y, and z in plane strain) or through the lateral boundary.
  std::string escaped = boundary_->containment_problem(run_.engine());
  if (escaped.empty()) {
    std::vector<int> driver_axes;
    const auto& lateral = boundary_->axes();
    for (int a = 0; a < 3; ++a)
      if (std::find(lateral.begin(), lateral.end(), a) == lateral.end()) driver_axes.push_back(a);
    escaped = sphere_outside(run_.engine().spheres(), b, driver_axes);
  }
  if (!escaped.empty())
    throw RuntimeFailure(escaped + " at eps1 = " + std::to_string(eps1()) +
                         " (unstable run: lower engine.time_step_factor, the loading speed or servo.gain)");
  health();
  RowState now;
  now.step = shear_step();
  now.time = run_.engine().time() - state_.t0;
  now.eps1 = eps1();
  now.box = b;
  now.stress = stresses();
  outputs_.series.add_row(run_.engine(), state_.reference, now);
  if (run_.writer()) outputs_.series.write(out_ / "timeseries.csv");
  if (on_row_) on_row_();
}

void Driver::health() const {
  const std::string at = shearing() ? " at shear step " + std::to_string(shear_step()) + " (eps1 = " + std::to_string(eps1()) + ")"
                                    : " at consolidation step " + std::to_string(state_.consolidation_steps);
  check_health(run_.engine(), sc_.watchdog, shearing(), at);
}

void Driver::write_checkpoint() {
  run_.gather(true);
  health();  // the last checkpoint on disk is always of a healthy state
  if (!run_.writer()) return;
  RunState s = state_;
  s.earlier_seconds = state_.earlier_seconds + std::chrono::duration<double>(Clock::now() - start_time_).count();
  write_run_checkpoint(out_ / "checkpoint.bin", s, run_.engine(), *boundary_, outputs_);
}

void Driver::restore_checkpoint() {
  const std::filesystem::path path = out_ / "checkpoint.bin";
  run_.set(std::make_unique<dem::Engine>(read_run_checkpoint(path, state_, *boundary_, outputs_, out_ / "snapshots", opt_.threads)));
  sort_ids();
  if (shearing())
    log("resumed from %s at shear step %lld (eps1 = %.4f)\n", path.c_str(), static_cast<long long>(shear_step()), eps1());
  else
    log("resumed from %s during consolidation (step %lld)\n", path.c_str(), static_cast<long long>(state_.consolidation_steps));
}
CompressionTest::CompressionTest(Scenario scenario, std::filesystem::path out, RunOptions options)
    : scenario_(std::make_unique<Scenario>(std::move(scenario))), out_(std::move(out)), options_(options) {
  validate(*scenario_);
  driver_ = std::make_unique<Driver>(*scenario_, out_, options_);
  driver_->start();
}

CompressionTest::~CompressionTest() = default;
CompressionTest::CompressionTest(CompressionTest&&) noexcept = default;

RunSummary CompressionTest::run(double until_strain, const std::function<void()>& on_row) {
  const StopSignalHandlers handlers;
  return driver_->advance(until_strain, on_row, false);
}

bool CompressionTest::finished() const { return driver_->finished(); }
double CompressionTest::strain() const { return driver_->strain(); }
const dem::Engine& CompressionTest::engine() const { return driver_->engine(); }
const std::string& CompressionTest::time_series_csv() const { return driver_->time_series_text(); }
void CompressionTest::write_checkpoint() { driver_->checkpoint(); }

OutputDir claim_run_folder(const std::filesystem::path& out, bool resume, bool force, const std::filesystem::path& scenario_file,
                           const std::string& what, const std::string& hint) {
  OutputDir dir = OutputDir::claim(out, resume || force ? OutputDir::Existing::reuse : OutputDir::Existing::refuse_nonempty, what, hint);
  if (!resume) {
    // A new run into a reused folder (--force) starts from nothing of an earlier run's: its
    // snapshots would otherwise sit beside the new ones, and analyze would read both.
    std::error_code ec;
    for (const char* name : {"summary.json", "timeseries.csv", "checkpoint.bin"}) std::filesystem::remove(out / name, ec);
    std::filesystem::remove_all(out / "snapshots", ec);
    if (!scenario_file.empty()) {
      Json j;
      j["scenario"] = std::filesystem::absolute(scenario_file).lexically_normal().string();
      write_json(out / "run.json", j);
    }
  }
  return dir;
}

RunSummary run_compression(const Scenario& scenario, const std::filesystem::path& out, const RunOptions& options) {
  validate(scenario);
  const StopSignalHandlers handlers;
  Driver d(scenario, out, options);
  d.start();
  // Also when RunOptions::max_steps ended it early: the tests read that summary.
  return d.advance(std::numeric_limits<double>::infinity(), {}, true);
}

}  // namespace gh::scenario
