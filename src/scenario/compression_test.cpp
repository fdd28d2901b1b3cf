#include "scenario/compression_test.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <numeric>

#include "core/archive.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "core/json.hpp"
#include "dem/checkpoint.hpp"
#include "dem/engine.hpp"
#include "scenario/lateral_boundary.hpp"
#include "scenario/membrane.hpp"
#include "scenario/output.hpp"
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
constexpr double kRad2Deg = 180.0 / std::numbers::pi;

// SIGINT / SIGTERM only raise a flag (all a signal handler may safely do); the shearing loop
// looks at it after every step, writes a checkpoint and stops. SA_RESETHAND: a second signal
// takes the default action, so a second Ctrl-C still kills a run that does not react.
std::atomic<int> g_stop_signal{0};
extern "C" void on_stop_signal(int sig) { g_stop_signal.store(sig, std::memory_order_relaxed); }
int pending_stop_signal() { return g_stop_signal.load(std::memory_order_relaxed); }

class StopSignalHandlers {
 public:
  StopSignalHandlers() {
    g_stop_signal.store(0);
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignalHandlers() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignalHandlers(const StopSignalHandlers&) = delete;
  StopSignalHandlers& operator=(const StopSignalHandlers&) = delete;

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

constexpr const char* kCheckpointKind = "grainhodge-checkpoint";
// Version 2: a phase flag after the run's identity, so checkpoints are written during consolidation.
constexpr std::uint64_t kCheckpointVersion = 2;

// The spheres lying wholly inside `box`.
specimen::Packing cut(const specimen::Packing& p, const Box& box) {
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(p.size()); ++i) {
    const double r = p.radii[i];
    const Vec3 c = p.centres.col(i);
    if (((c.array() - r) >= box.lo.array()).all() && ((c.array() + r) <= box.hi.array()).all()) keep.push_back(i);
  }
  specimen::Packing out;
  out.centres.resize(3, static_cast<Eigen::Index>(keep.size()));
  out.radii.resize(static_cast<Eigen::Index>(keep.size()));
  for (std::size_t k = 0; k < keep.size(); ++k) {
    out.centres.col(static_cast<Eigen::Index>(k)) = p.centres.col(keep[k]);
    out.radii[static_cast<Eigen::Index>(k)] = p.radii[keep[k]];
  }
  out.box = box;
  return out;
}

dem::Wall plate(int axis, bool high, const Box& box) {
  dem::Wall w;
  w.axis = axis;
  w.side = high ? -1 : +1;
  w.position = high ? box.hi[axis] : box.lo[axis];
  w.material = dem::WallMaterial{};  // frictionless (the paper)
  return w;
}

// A snapshot requested at strain `eps`, with its increment window starting at `start`.
struct SnapshotTarget {
  double eps, start;
  std::string label;
  bool started = false, written = false;
  Vec3Array start_position;
  std::int64_t start_step = 0;  // shear step at which the strain window started
  // output.increment_steps: captured at the predicted snapshot step minus k (shear steps).
  struct StepWindow {
    long nominal = 0;
    std::int64_t capture_at = 0, captured_at = -1;
    Vec3Array position;
  };
  std::vector<StepWindow> step_windows;
};

// Mean sphere–sphere contacts per sphere, with and without rattlers (spheres with < 2
// sphere–sphere contacts; contacts of non-rattlers with rattlers are not counted either).
struct Coordination {
  double all = 0, no_rattlers = 0, rattler_fraction = 0;
};

Coordination coordination(const dem::Engine& e, const std::vector<int>& per_sphere) {
  Coordination c;
  const auto n = static_cast<double>(per_sphere.size());
  const long total = std::accumulate(per_sphere.begin(), per_sphere.end(), 0L);
  c.all = static_cast<double>(total) / n;
  std::size_t rattlers = 0;
  for (int k : per_sphere) rattlers += k < 2;
  const auto& pc = e.pair_contacts();
  long inner = 0;
  for (std::size_t k = 0; k < pc.size(); ++k)
    if (pc.touching[k] && per_sphere[static_cast<std::size_t>(pc.pair[k].a)] >= 2 &&
        per_sphere[static_cast<std::size_t>(pc.pair[k].b)] >= 2)
      ++inner;
  const double active = n - static_cast<double>(rattlers);
  c.no_rattlers = active > 0 ? 2.0 * static_cast<double>(inner) / active : 0.0;
  c.rattler_fraction = static_cast<double>(rattlers) / n;
  return c;
}

// The energy bookkeeping's columns (output.energy_balance) come last.
std::vector<std::string> timeseries_columns(bool energy_balance) {
  std::vector<std::string> c = {"step", "time", "eps1", "sigma1", "sigma2", "sigma3", "phi_deg", "epsv", "void_ratio",
                                "coordination", "coordination_no_rattlers", "rattler_fraction", "unbalanced",
                                "inertial_number", "kinetic_energy", "elastic_energy", "width", "height", "depth"};
  if (energy_balance)
    c.insert(c.end(), {"boundary_work", "friction_dissipation", "rolling_dissipation", "damping_dissipation", "opening_loss",
                       "energy_balance_error"});
  return c;
}

class Driver {
 public:
  Driver(const Scenario& sc, const std::filesystem::path& out, const RunOptions& opt)
      : sc_(sc), out_(out), opt_(opt), series_(std::make_unique<CsvWriter>(timeseries_columns(sc.output.energy_balance))) {}

  RunSummary run();

 private:
  void log(const char* fmt, auto... args) {
    if (opt_.quiet) return;
    std::fprintf(stderr, fmt, args...);
    std::fflush(stderr);
  }
  Box current_box() const;
  void consolidate();
  void consolidate_stage(const char* what);
  void checkpoint_if_due(bool stopping);
  std::string resume_hint() const { return "continue with 'grainhodge run --resume " + out_.string() + "'"; }
  void begin_shear();
  void shear_loop();
  void write_checkpoint();
  void restore_checkpoint();
  void restore_shear_state(ArchiveReader& r);
  void check_health() const;
  void set_plate_targets(bool all_servo);
  void output_row();
  void handle_snapshots();
  void write_snapshot(SnapshotTarget& t);
  double eps1() const { return shearing_ ? (h0_ - current_box().size()[1]) / h0_ : 0.0; }
  double stress(int axis) const;  // mean normal stress on the faces normal to axis [Pa]

  const Scenario& sc_;
  std::filesystem::path out_;
  RunOptions opt_;
  RunSummary sum_;
  // Consolidation runs in stages (0: frictionless, when configured; 1: the test material); a
  // checkpoint during consolidation records the stage and the steps done in it.
  bool shearing_ = false;
  int consolidation_stage_ = 0;
  std::int64_t stage_steps_ = 0;
  Clock::time_point last_checkpoint_;
  std::unique_ptr<dem::Engine> engine_;
  std::unique_ptr<LateralBoundary> boundary_;
  std::optional<MembraneParams> membrane_params_;
  int wall_y_[2] = {-1, -1}, wall_z_[2] = {-1, -1};  // driver-owned walls (z only in plane strain)
  double solid_volume_ = 0, h0_ = 0, v0_ = 0;
  double t0_ = 0;
  std::int64_t step0_ = 0;
  std::vector<std::size_t> id_order_;
  std::vector<SnapshotTarget> targets_;
  std::optional<ParaviewSeries> paraview_;  // snapshots/*.xdmf, from the first snapshot on
  std::unique_ptr<CsvWriter> series_;
  double earlier_seconds_ = 0;  // wall time of the runs this one continues
  double next_row_eps_ = 0;
  Vec3 stress_sum_ = Vec3::Zero();  // Σ over steps since the last row of the stress on x, y, z faces [Pa]
  long stress_count_ = 0;
  Clock::time_point start_time_, last_progress_;
};

Box Driver::current_box() const {
  Box b;
  const auto& w = engine_->walls();
  b.lo[1] = w[static_cast<std::size_t>(wall_y_[0])].position;
  b.hi[1] = w[static_cast<std::size_t>(wall_y_[1])].position;
  if (wall_z_[0] >= 0) {
    b.lo[2] = w[static_cast<std::size_t>(wall_z_[0])].position;
    b.hi[2] = w[static_cast<std::size_t>(wall_z_[1])].position;
  }
  boundary_->extents(*engine_, b);
  return b;
}

double Driver::stress(int axis) const {
  const Box b = current_box();
  const auto& w = engine_->walls();
  if (axis == 1)  // σ1: the top plate, the one that is driven
    return w[static_cast<std::size_t>(wall_y_[1])].normal_force / face_area(b, 1);
  if (axis == 2 && wall_z_[0] >= 0)
    return 0.5 * (w[static_cast<std::size_t>(wall_z_[0])].normal_force + w[static_cast<std::size_t>(wall_z_[1])].normal_force) /
           face_area(b, 2);
  return boundary_->stress(*engine_, axis, b);
}

// During consolidation the plates and z walls are servo walls at σc like the lateral boundary.
void Driver::set_plate_targets(bool all_servo) {
  if (!all_servo) return;
  const Box b = current_box();
  auto& w = engine_->walls();
  for (int k : wall_y_) w[static_cast<std::size_t>(k)].target_force = sc_.loading.confining_stress * face_area(b, 1);
  if (wall_z_[0] >= 0)
    for (int k : wall_z_) w[static_cast<std::size_t>(k)].target_force = sc_.loading.confining_stress * face_area(b, 2);
}

RunSummary Driver::run() {
  start_time_ = last_progress_ = Clock::now();
  // --- specimen (read before anything is written, so a bad packing leaves no trace) ---
  specimen::Packing packing = specimen::read_packing(sc_.specimen.packing);
  if (sc_.specimen.sub_box) packing = cut(packing, *sc_.specimen.sub_box);
  if (packing.size() < 10)
    throw InputError(sc_.source + ": the specimen has " + std::to_string(packing.size()) +
                     " spheres (at least 10 needed; check specimen.sub_box)");
  const Box box0 = packing.walls();
  if (!box0.valid()) throw InputError(sc_.specimen.packing.string() + ": the box is empty");
  const dem::Material& mat = sc_.material;
  auto spheres = dem::sort_spatially(dem::make_spheres(packing.centres, packing.radii, mat.density));
  solid_volume_ = packing.solid_volume();
  sum_.spheres = packing.size();
  sum_.d50 = mass_median_diameter(packing.radii);
  sum_.strain_rate = loading_strain_rate(sc_.loading, sum_.d50, mat.density);
  const double sqrt_rho_p = std::sqrt(mat.density / sc_.loading.confining_stress);
  sum_.inertial_number = sum_.strain_rate * sum_.d50 * sqrt_rho_p;

  // --- walls ---
  std::vector<dem::Wall> walls;
  wall_y_[0] = static_cast<int>(walls.size()), walls.push_back(plate(1, false, box0));
  wall_y_[1] = static_cast<int>(walls.size()), walls.push_back(plate(1, true, box0));
  if (sc_.type == TestType::PlaneStrain) {
    wall_z_[0] = static_cast<int>(walls.size()), walls.push_back(plate(2, false, box0));
    wall_z_[1] = static_cast<int>(walls.size()), walls.push_back(plate(2, true, box0));
  }
  // Quasi-static bound of every servo wall: it may strain the specimen no faster than the
  // strain rate of the inertial number max_inertial_number, or four times the loading rate if
  // that is larger: in plane strain the lateral rate is ε̇3 = ε̇1 + ε̇v, and a dense sand dilating
  // at dεv/dε1 ≈ 1–1.5 after the peak needs up to 2.5·ε̇1 (a bound of 2·ε̇1 was measured to let
  // σ3 lag by 10 %). The two walls of an axis moving at v strain it at 2v/L.
  const double rate_max = std::max(sc_.servo.max_inertial_number / (sum_.d50 * sqrt_rho_p), 4.0 * sum_.strain_rate);
  const Vec3 max_speed = 0.5 * rate_max * box0.size();
  std::vector<int> lateral_axes = {0};
  if (sc_.type == TestType::Triaxial) lateral_axes.push_back(2);
  if (sc_.lateral_boundary == LateralBoundaryType::Membrane) {
    MembraneParams mp;
    mp.confining_stress = sc_.loading.confining_stress;
    mp.grid_spacing = sc_.membrane.grid_spacing > 0 ? sc_.membrane.grid_spacing : 0.5 * packing.radii.minCoeff();
    mp.smoothing = sc_.membrane.smoothing > 0 ? sc_.membrane.smoothing : sum_.d50;
    mp.update_interval = sc_.membrane.update_interval;
    membrane_params_ = mp;
    boundary_ = std::make_unique<Membrane>(lateral_axes, mp);
  } else {
    boundary_ = std::make_unique<ServoWalls>(lateral_axes, sc_.loading.confining_stress, sc_.servo.gain, sc_.servo.integral_steps, max_speed);
  }
  // Consolidation: the driver's walls (plates, plane strain z walls) are the engine's
  // proportional servo walls at σc; they need not track a steady motion, so no integral term.
  for (dem::Wall& w : walls) {
    w.control = dem::Wall::Control::Force;
    w.servo_gain = sc_.servo.gain;
    w.max_speed = max_speed[w.axis];
  }
  boundary_->add_walls(box0, walls);

  dem::EngineParams params;
  params.dt = sc_.engine.time_step_factor * dem::p_wave_time_step(spheres, mat);
  params.damping = sc_.engine.damping;
  params.track_energy = sc_.output.energy_balance;
  params.threads = opt_.threads;
  sum_.time_step = params.dt;
  engine_ = std::make_unique<dem::Engine>(std::move(spheres), mat, std::move(walls), params);
  const auto& s = engine_->spheres();
  id_order_.resize(s.size());
  std::iota(id_order_.begin(), id_order_.end(), std::size_t{0});
  std::sort(id_order_.begin(), id_order_.end(), [&](std::size_t a, std::size_t b) { return s.id[a] < s.id[b]; });

  std::filesystem::create_directories(out_ / "snapshots");
  log("grainhodge run: %s, %s, %zu spheres, d50 = %.3g mm, dt = %.3g s, strain rate %.4g 1/s (I = %.3g)\n",
      to_string(sc_.type).c_str(), boundary_->name().c_str(), sum_.spheres, sum_.d50 * 1e3, sum_.time_step,
      sum_.strain_rate, sum_.inertial_number);

  last_checkpoint_ = Clock::now();
  if (opt_.resume) restore_checkpoint();
  if (!shearing_) {
    consolidate();
    begin_shear();
    write_checkpoint();  // at ε1 = 0: a stopped run never has to consolidate again
  }
  shear_loop();
  sum_.wall_seconds = earlier_seconds_ + std::chrono::duration<double>(Clock::now() - start_time_).count();

  Json j;
  j["scenario"] = sc_.source;
  j["test"] = to_string(sc_.type);
  j["lateral_boundary"] = boundary_->name();
  j["spheres"] = sum_.spheres;
  j["d50_m"] = sum_.d50;
  j["time_step_s"] = sum_.time_step;
  j["strain_rate_per_s"] = sum_.strain_rate;
  j["inertial_number"] = sum_.inertial_number;
  j["plate_speed_m_per_s"] = sum_.plate_speed;
  j["servo_gain"] = sc_.servo.gain;
  j["servo_integral_steps"] = sc_.servo.integral_steps;
  j["servo_max_speed_m_per_s"] = {max_speed[0], max_speed[1], max_speed[2]};
  if (membrane_params_) {
    j["membrane_grid_spacing_m"] = membrane_params_->grid_spacing;
    j["membrane_smoothing_m"] = membrane_params_->smoothing;
    j["membrane_update_interval_steps"] = membrane_params_->update_interval;
  }
  j["sigma1_at_start_pa"] = sum_.sigma1_at_start;
  j["confining_stress_pa"] = sc_.loading.confining_stress;
  j["initial_height_m"] = h0_;
  j["consolidation_steps"] = sum_.consolidation_steps;
  j["shear_steps"] = sum_.shear_steps;
  j["final_strain"] = sum_.final_strain;
  j["peak_phi_deg"] = sum_.peak_phi_deg;
  j["peak_eps1"] = sum_.peak_eps1;
  j["max_lateral_stress_error"] = sum_.max_lateral_error;
  j["snapshots"] = sum_.snapshots;
  j["wall_seconds"] = sum_.wall_seconds;
  j["neighbour_rebuilds"] = engine_->neighbour_rebuilds();
  j["neighbour_refreshes"] = engine_->neighbour_refreshes();
  write_json(out_ / "summary.json", j);
  return sum_;
}

// Resumable: a run restored from a checkpoint written during consolidation continues in the
// stage and at the step it was stopped (the engine's material is part of the checkpoint).
void Driver::consolidate() {
  if (consolidation_stage_ == 0) {
    if (sc_.consolidation.frictionless) {
      // Stage 0 as the packing was made: no friction and no rolling resistance, so the grains
      // slide into a dense arrangement instead of arching behind the walls (a cut specimen starts
      // with gaps at its faces).
      if (stage_steps_ == 0) {
        dem::Material smooth = sc_.material;
        smooth.friction_angle = 0.0;
        smooth.rolling_limit = 0.0;
        engine_->set_material(smooth);
      }
      consolidate_stage("frictionless");
      engine_->set_material(sc_.material);
    }
    consolidation_stage_ = 1;
    stage_steps_ = 0;
  }
  consolidate_stage("with friction");
}

// Writes a checkpoint when one is due (output.checkpoint_steps / checkpoint_seconds), and always
// when the run is about to stop.
void Driver::checkpoint_if_due(bool stopping) {
  const OutputSpec& o = sc_.output;
  const std::int64_t steps = shearing_ ? engine_->step_count() - step0_ : engine_->step_count();
  const bool due = stopping || (o.checkpoint_steps > 0 && steps % o.checkpoint_steps == 0) ||
                   (o.checkpoint_seconds > 0 &&
                    std::chrono::duration<double>(Clock::now() - last_checkpoint_).count() > o.checkpoint_seconds);
  if (!due) return;
  write_checkpoint();
  last_checkpoint_ = Clock::now();
}

void Driver::consolidate_stage(const char* what) {
  const ConsolidationSpec& c = sc_.consolidation;
  const double sc = sc_.loading.confining_stress;
  while (stage_steps_ < c.max_steps) {
    set_plate_targets(true);
    boundary_->before_step(*engine_, current_box());
    engine_->step();
    const std::int64_t k = ++stage_steps_;
    ++sum_.consolidation_steps;
    const int signal = pending_stop_signal();
    const bool stop_for_test = opt_.max_consolidation_steps > 0 && sum_.consolidation_steps >= opt_.max_consolidation_steps;
    checkpoint_if_due(signal || stop_for_test);
    if (signal || stop_for_test)
      throw RuntimeFailure(std::string("stopped by ") + (stop_for_test ? "RunOptions::max_consolidation_steps" : signal == SIGINT ? "SIGINT" : "SIGTERM") +
                           " during consolidation (" + what + ", step " + std::to_string(k) + "); checkpoint written: " + resume_hint());
    if (k % 50 != 0) continue;
    // Every face at σc (the plates each on its own), and the grains at rest.
    const Box b = current_box();
    const auto& w = engine_->walls();
    double worst = 0;
    const char* worst_face = "";
    auto consider = [&](double stress_pa, const char* face) {
      if (std::abs(stress_pa / sc - 1) >= worst) worst = std::abs(stress_pa / sc - 1), worst_face = face;
    };
    consider(w[static_cast<std::size_t>(wall_y_[0])].normal_force / face_area(b, 1), "bottom plate");
    consider(w[static_cast<std::size_t>(wall_y_[1])].normal_force / face_area(b, 1), "top plate");
    consider(stress(0), "x faces");
    consider(stress(2), "z faces");
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last_progress_).count() > sc_.output.progress_seconds) {
      last_progress_ = now;
      log("consolidation (%s): step %lld, worst wall stress error %.2f %% (%s), unbalanced %.3g\n", what, static_cast<long long>(k),
          100 * worst, worst_face, engine_->unbalanced_force_ratio());
    }
    if (worst < c.stress_tolerance && engine_->unbalanced_force_ratio() < c.unbalanced) {
      const double e = (b.volume() - solid_volume_) / solid_volume_;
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
  auto& w = engine_->walls();
  const Box b0 = current_box();
  h0_ = b0.size()[1];
  v0_ = b0.volume();
  sum_.plate_speed = sum_.strain_rate * h0_;
  for (int k : wall_y_) w[static_cast<std::size_t>(k)].control = dem::Wall::Control::Velocity;
  w[static_cast<std::size_t>(wall_y_[0])].velocity = 0.0;
  w[static_cast<std::size_t>(wall_y_[1])].velocity = -sum_.plate_speed;
  if (wall_z_[0] >= 0)
    for (int k : wall_z_) {
      w[static_cast<std::size_t>(k)].control = dem::Wall::Control::Velocity;
      w[static_cast<std::size_t>(k)].velocity = 0.0;
    }
  shearing_ = true;
  // ε1 = 0: displacements, rotations, time and energies count from here.
  engine_->spheres_mutable().reset_reference();
  engine_->reset_energy();
  t0_ = engine_->time();
  step0_ = engine_->step_count();

  // Snapshot targets: the requested strains and the regular ones, merged by their label.
  const OutputSpec& o = sc_.output;
  std::vector<double> eps = o.snapshot_strains;
  if (o.snapshot_interval > 0)
    for (long k = 0; k * o.snapshot_interval <= sc_.loading.final_strain + 1e-12; ++k) eps.push_back(static_cast<double>(k) * o.snapshot_interval);
  std::sort(eps.begin(), eps.end());
  for (double e : eps) {
    e = std::min(e, sc_.loading.final_strain);
    if (!targets_.empty() && strain_label(e) == targets_.back().label) continue;
    targets_.push_back({e, std::max(0.0, e - o.increment_window), strain_label(e), false, false, {}, 0, {}});
    // The plate moves at a constant speed, so ε1 grows by the same Δε every step and the step that
    // reaches the target is known now; the k-step windows start k steps before it.
    const double per_step = sum_.plate_speed * engine_->params().dt / h0_;
    const auto at = static_cast<std::int64_t>(std::ceil((e - 1e-12) / per_step));
    for (const long k : o.increment_steps) targets_.back().step_windows.push_back({k, std::max<std::int64_t>(0, at - k), -1, {}});
  }

  next_row_eps_ = 0;
  handle_snapshots();
  output_row();
}

void Driver::shear_loop() {
  const OutputSpec& o = sc_.output;
  const double final_strain = sc_.loading.final_strain;
  const auto loop_start = Clock::now();
  const std::int64_t loop_step0 = engine_->step_count();
  while (eps1() < final_strain) {
    if (opt_.max_steps > 0 && engine_->step_count() - step0_ >= opt_.max_steps) break;
    boundary_->before_step(*engine_, current_box());
    engine_->step();
    for (int a = 0; a < 3; ++a) stress_sum_[a] += stress(a);
    ++stress_count_;
    const double e = eps1();
    handle_snapshots();
    if (e >= next_row_eps_ || e >= final_strain) output_row();
    const auto now = Clock::now();
    const int signal = pending_stop_signal();
    checkpoint_if_due(signal != 0);
    if (signal)
      throw RuntimeFailure(std::string("stopped by ") + (signal == SIGINT ? "SIGINT" : "SIGTERM") + " at shear step " +
                           std::to_string(engine_->step_count() - step0_) + ", eps1 = " + std::to_string(e) +
                           "; outputs flushed and checkpoint written: " + resume_hint());
    if (!opt_.quiet && std::chrono::duration<double>(now - last_progress_).count() > o.progress_seconds) {
      last_progress_ = now;
      const double secs = std::chrono::duration<double>(now - loop_start).count();
      const double rate = static_cast<double>(engine_->step_count() - loop_step0) / secs;
      const double remaining = (final_strain - e) / (sum_.strain_rate * engine_->params().dt) / rate;
      log("step %lld  eps1 %.4f  sigma1 %.1f kPa  sigma3 %.1f kPa  %.0f steps/s  ETA %.0f s\n",
          static_cast<long long>(engine_->step_count() - step0_), e, stress(1) / 1e3, stress(0) / 1e3, rate, remaining);
    }
  }
  sum_.shear_steps = engine_->step_count() - step0_;
  sum_.final_strain = eps1();
  if (!targets_.empty() && eps1() >= final_strain) {
    // Rounding can leave the final target a hair above the last strain reached.
    for (auto& t : targets_)
      if (!t.written && t.started) write_snapshot(t);
  }
}

void Driver::handle_snapshots() {
  const double e = eps1();
  const auto& s = engine_->spheres();
  const std::int64_t step = engine_->step_count() - step0_;
  for (auto& t : targets_) {
    if (!t.started && e >= t.start - 1e-12) {
      t.started = true;
      t.start_position = s.position;
      t.start_step = step;
    }
    for (auto& w : t.step_windows)
      if (!t.written && w.captured_at < 0 && step >= w.capture_at) {
        w.captured_at = step;
        w.position = s.position;
      }
    if (t.started && !t.written && e >= t.eps - 1e-12) write_snapshot(t);
  }
}

void Driver::write_snapshot(SnapshotTarget& t) {
  const std::vector<int> contacts = engine_->contacts_per_sphere();
  SnapshotView v;
  v.eps1 = eps1();
  v.step = engine_->step_count() - step0_;
  v.time = engine_->time() - t0_;
  v.box = current_box();
  v.spheres = &engine_->spheres();
  v.contacts = &contacts;
  v.window_start = &t.start_position;
  v.id_order = &id_order_;
  v.window_steps = v.step - t.start_step;
  for (const auto& w : t.step_windows)
    if (w.captured_at >= 0) v.step_windows.push_back({w.nominal, v.step - w.captured_at, &w.position});
  SurfaceMesh membrane;
  if (boundary_->surface(membrane)) {
    v.membrane = &membrane;
    for (int a : boundary_->axes()) v.wall_faces[static_cast<std::size_t>(2 * a)] = v.wall_faces[static_cast<std::size_t>(2 * a + 1)] = false;
  }
  const std::string stem = "eps_" + t.label;
  write_snapshot_csv(out_ / "snapshots" / (stem + ".csv"), v);
  if (sc_.output.paraview) {
    if (!paraview_) paraview_.emplace(out_ / "snapshots");
    paraview_->add(stem, v);
  }
  t.written = true;
  t.start_position.resize(3, 0);  // the windows are no longer needed
  for (auto& w : t.step_windows) w.position.resize(3, 0);
  ++sum_.snapshots;
}

void Driver::output_row() {
  const double e = eps1();
  while (next_row_eps_ <= e + 1e-12) next_row_eps_ += sc_.output.interval_strain;
  const Box b = current_box();
  const auto& s = engine_->spheres();
  // No sphere may leave the specimen (a servo wall running away, an unstable step): through the
  // driver's walls (y, and z in plane strain) or through the lateral boundary.
  std::string escaped = boundary_->containment_problem(*engine_);
  const auto& lateral = boundary_->axes();
  for (int a = 0; a < 3 && escaped.empty(); ++a) {
    if (std::find(lateral.begin(), lateral.end(), a) != lateral.end()) continue;
    for (Eigen::Index i = 0; i < s.position.cols(); ++i)
      if (s.position(a, i) < b.lo[a] - s.radius[i] || s.position(a, i) > b.hi[a] + s.radius[i]) {
        escaped = "sphere " + std::to_string(s.id[static_cast<std::size_t>(i)]) + " is behind the wall normal to axis " + std::to_string(a);
        break;
      }
  }
  if (!escaped.empty())
    throw RuntimeFailure(escaped + " at eps1 = " + std::to_string(e) +
                         " (unstable run: lower engine.time_step_factor, the loading speed or servo.gain)");
  check_health();
  // Stresses averaged over the steps since the previous row (a few hundred): the force on a rigid
  // wall touched by a few dozen grains fluctuates step by step; the mean is what a load cell
  // with a finite bandwidth records. Row 0 (no steps yet) takes the instantaneous values.
  Vec3 mean;
  for (int a = 0; a < 3; ++a) mean[a] = stress_count_ > 0 ? stress_sum_[a] / static_cast<double>(stress_count_) : stress(a);
  stress_sum_ = Vec3::Zero();
  stress_count_ = 0;
  const double s1 = mean[1], s2 = mean[2], s3 = mean[0];
  const double phi = std::asin(std::clamp((s1 - s3) / (s1 + s3), -1.0, 1.0)) * kRad2Deg;
  const double volume = b.volume();
  const double epsv = (volume - v0_) / v0_;  // > 0: dilation
  const double void_ratio = (volume - solid_volume_) / solid_volume_;
  const auto per_sphere = engine_->contacts_per_sphere();
  const Coordination c = coordination(*engine_, per_sphere);
  // Inertial number of the actual deformation: current axial strain rate v/h, mean stress p.
  const double p = (s1 + s2 + s3) / 3.0;
  const double rate = sum_.plate_speed / b.size()[1];
  const double inertial = p > 0 ? rate * sum_.d50 * std::sqrt(sc_.material.density / p) : 0.0;
  // The stored energies computed now; work and dissipation only with the bookkeeping.
  const dem::Energy stored = engine_->stored_energy();
  std::vector<double> row = {static_cast<double>(engine_->step_count() - step0_), engine_->time() - t0_, e, s1, s2, s3, phi,
                             epsv, void_ratio, c.all, c.no_rattlers, c.rattler_fraction, engine_->unbalanced_force_ratio(),
                             inertial, stored.kinetic(), stored.elastic(), b.size()[0], b.size()[1], b.size()[2]};
  if (sc_.output.energy_balance) {
    const dem::Energy& en = engine_->energy();
    row.insert(row.end(), {en.boundary_work, en.friction_dissipation, en.rolling_dissipation, en.damping_dissipation,
                           en.opening_loss, en.balance_error()});
  }
  series_->row(row.data(), row.size());
  series_->write(out_ / "timeseries.csv");
  if (phi > sum_.peak_phi_deg) sum_.peak_phi_deg = phi, sum_.peak_eps1 = e;
  if (engine_->step_count() == step0_) sum_.sigma1_at_start = s1;
  if (e >= 0.001) {
    const double sc = sc_.loading.confining_stress;
    sum_.max_lateral_error = std::max(sum_.max_lateral_error, std::abs(s3 / sc - 1));
    if (sc_.type == TestType::Triaxial) sum_.max_lateral_error = std::max(sum_.max_lateral_error, std::abs(s2 / sc - 1));
  }
}

// The numerical watchdog (scenario.hpp, WatchdogSpec). Runs before every checkpoint, so the last
// checkpoint on disk is always of a healthy state.
void Driver::check_health() const {
  const auto& s = engine_->spheres();
  const std::string at = shearing_ ? " at shear step " + std::to_string(engine_->step_count() - step0_) + " (eps1 = " + std::to_string(eps1()) + ")"
                                   : " at consolidation step " + std::to_string(sum_.consolidation_steps);
  for (Eigen::Index i = 0; i < s.position.cols(); ++i)
    if (!s.position.col(i).allFinite() || !s.velocity.col(i).allFinite() || !s.angular_velocity.col(i).allFinite())
      throw RuntimeFailure("watchdog: NaN or Inf in the position or velocity of sphere " + std::to_string(s.id[static_cast<std::size_t>(i)]) +
                           at + ": the time step is too large for the contact stiffness (lower engine.time_step_factor)");
  const auto& pc = engine_->pair_contacts();
  for (std::size_t k = 0; k < pc.size(); ++k) {
    if (!pc.touching[k]) continue;
    const auto a = static_cast<Eigen::Index>(pc.pair[k].a), b = static_cast<Eigen::Index>(pc.pair[k].b);
    const double overlap = s.radius[a] + s.radius[b] - (s.position.col(b) - s.position.col(a)).norm();
    const double rel = overlap / std::min(s.radius[a], s.radius[b]);
    if (rel > sc_.watchdog.max_overlap)
      throw RuntimeFailure("watchdog: spheres " + std::to_string(s.id[static_cast<std::size_t>(a)]) + " and " +
                           std::to_string(s.id[static_cast<std::size_t>(b)]) + " overlap by " + std::to_string(100 * rel) +
                           " % of the smaller radius" + at + " (limit watchdog.max_overlap = " +
                           std::to_string(100 * sc_.watchdog.max_overlap) +
                           " %): loading too fast or time step too large (lower test.inertial_number or engine.time_step_factor)");
  }
  // Quasi-static is a requirement of the test, not of consolidation, where a cut specimen's grains
  // fall into the gaps at its faces.
  if (!shearing_) return;
  const dem::Energy en = engine_->stored_energy();
  if (en.kinetic() > sc_.watchdog.max_kinetic_ratio * en.elastic())
    throw RuntimeFailure("watchdog: kinetic energy " + std::to_string(en.kinetic()) + " J exceeds " +
                         std::to_string(sc_.watchdog.max_kinetic_ratio) + " x the elastic energy " + std::to_string(en.elastic()) +
                         " J" + at + ": the test is no longer quasi-static (loading too fast: lower test.inertial_number or strain_rate)");
}

// checkpoint.bin (written atomically: the previous one stays until the new one is complete):
// the engine (dem/checkpoint.hpp), the lateral boundary's controller, the driver's counters and
// output schedule, the time series so far and the ParaView series' steps.
void Driver::write_checkpoint() {
  check_health();
  ArchiveWriter w;
  w.put_tag("run");
  w.put(static_cast<std::uint64_t>(sum_.spheres));
  w.put(sum_.strain_rate);
  w.put(shearing_);
  dem::save_engine(*engine_, w);
  boundary_->save(w);
  if (!shearing_) {
    w.put_tag("consolidation");
    w.put(static_cast<std::int64_t>(consolidation_stage_));
    w.put(stage_steps_);
    w.put(sum_.consolidation_steps);
    w.put(earlier_seconds_ + std::chrono::duration<double>(Clock::now() - start_time_).count());
    write_archive_file(out_ / "checkpoint.bin", kCheckpointKind, kCheckpointVersion, w);
    return;
  }
  w.put_tag("driver");
  for (double v : {h0_, v0_, t0_, next_row_eps_, sum_.plate_speed, sum_.peak_phi_deg, sum_.peak_eps1, sum_.max_lateral_error,
                   sum_.sigma1_at_start})
    w.put(v);
  w.put(step0_);
  w.put(sum_.consolidation_steps);
  w.put(static_cast<std::uint64_t>(sum_.snapshots));
  w.put(stress_sum_);
  w.put(static_cast<std::int64_t>(stress_count_));
  w.put(earlier_seconds_ + std::chrono::duration<double>(Clock::now() - start_time_).count());
  w.put(static_cast<std::uint64_t>(targets_.size()));
  for (const SnapshotTarget& t : targets_) {
    w.put(t.eps);
    w.put(t.start);
    w.put(t.label);
    w.put(t.started);
    w.put(t.written);
    w.put(t.start_position);
    w.put(t.start_step);
    w.put(static_cast<std::uint64_t>(t.step_windows.size()));
    for (const auto& sw : t.step_windows) {
      w.put(static_cast<std::int64_t>(sw.nominal));
      w.put(sw.capture_at);
      w.put(sw.captured_at);
      w.put(sw.position);
    }
  }
  w.put(series_->text());
  w.put(paraview_.has_value());
  if (paraview_) paraview_->save(w);
  write_archive_file(out_ / "checkpoint.bin", kCheckpointKind, kCheckpointVersion, w);
}

void Driver::restore_checkpoint() {
  const std::filesystem::path path = out_ / "checkpoint.bin";
  if (!std::filesystem::is_regular_file(path))
    throw InputError("--resume: no checkpoint '" + path.string() + "' (a run writes one when shearing starts)");
  ArchiveReader r = read_archive_file(path, kCheckpointKind, kCheckpointVersion);
  r.expect_tag("run");
  const std::uint64_t spheres = r.get_uint64();
  const double rate = r.get_double();
  if (spheres != sum_.spheres || rate != sum_.strain_rate)
    throw InputError(path.string() + ": written by a run of another scenario (" + std::to_string(spheres) + " spheres at " +
                     std::to_string(rate) + " 1/s; this one: " + std::to_string(sum_.spheres) + " at " +
                     std::to_string(sum_.strain_rate) + " 1/s)");
  shearing_ = r.get_bool();
  engine_ = std::make_unique<dem::Engine>(dem::load_engine(r, opt_.threads));
  boundary_->load(r);
  if (shearing_) {
    restore_shear_state(r);
  } else {
    r.expect_tag("consolidation");
    const std::int64_t stage = r.get_int64();
    if (stage != 0 && stage != 1) r.fail(r.offset(), "consolidation: bad stage");
    consolidation_stage_ = static_cast<int>(stage);
    stage_steps_ = r.get_int64();
    sum_.consolidation_steps = r.get_int64();
    earlier_seconds_ = r.get_double();
    r.expect_end();
  }
  const auto& s = engine_->spheres();
  std::iota(id_order_.begin(), id_order_.end(), std::size_t{0});
  std::sort(id_order_.begin(), id_order_.end(), [&](std::size_t a, std::size_t b) { return s.id[a] < s.id[b]; });
  if (shearing_)
    log("resumed from %s at shear step %lld (eps1 = %.4f)\n", path.c_str(), static_cast<long long>(engine_->step_count() - step0_), eps1());
  else
    log("resumed from %s during consolidation (step %lld)\n", path.c_str(), static_cast<long long>(sum_.consolidation_steps));
}

void Driver::restore_shear_state(ArchiveReader& r) {
  r.expect_tag("driver");
  for (double* v : {&h0_, &v0_, &t0_, &next_row_eps_, &sum_.plate_speed, &sum_.peak_phi_deg, &sum_.peak_eps1, &sum_.max_lateral_error,
                    &sum_.sigma1_at_start})
    *v = r.get_double();
  step0_ = r.get_int64();
  sum_.consolidation_steps = r.get_int64();
  sum_.snapshots = static_cast<std::size_t>(r.get_uint64());
  stress_sum_ = r.get<Vec3>();
  stress_count_ = static_cast<long>(r.get_int64());
  earlier_seconds_ = r.get_double();
  const std::uint64_t targets = r.get_uint64();
  if (targets > r.remaining()) r.fail(r.offset(), "driver: bad snapshot count");
  targets_.clear();
  for (std::uint64_t k = 0; k < targets; ++k) {
    SnapshotTarget t;
    t.eps = r.get_double();
    t.start = r.get_double();
    t.label = r.get_string();
    t.started = r.get_bool();
    t.written = r.get_bool();
    t.start_position = r.get<Vec3Array>();
    t.start_step = r.get_int64();
    const std::uint64_t windows = r.get_uint64();
    if (windows > r.remaining()) r.fail(r.offset(), "driver: bad increment window count");
    for (std::uint64_t k = 0; k < windows; ++k) {
      SnapshotTarget::StepWindow sw;
      sw.nominal = static_cast<long>(r.get_int64());
      sw.capture_at = r.get_int64();
      sw.captured_at = r.get_int64();
      sw.position = r.get<Vec3Array>();
      t.step_windows.push_back(std::move(sw));
    }
    targets_.push_back(std::move(t));
  }
  try {
    series_->restore(r.get_string());
  } catch (const std::invalid_argument&) {
    r.fail(r.offset(), "driver: the time series does not have this run's columns (another version, or output.energy_balance changed)");
  }
  if (r.get_bool()) {
    paraview_.emplace(out_ / "snapshots");
    paraview_->load(r);
  }
  r.expect_end();
}

}  // namespace

RunSummary run_compression(const Scenario& scenario, const std::filesystem::path& out, const RunOptions& options) {
  validate(scenario);
  const StopSignalHandlers handlers;
  Driver d(scenario, out, options);
  return d.run();
}

}  // namespace gh::scenario
