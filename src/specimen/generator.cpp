#include "specimen/generator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <numeric>
#include <random>
#include <sstream>
#include <tuple>

#include "core/error.hpp"
#include "io/xdmf.hpp"
#include "dem/domains.hpp"
#include "dem/engine.hpp"
#include "dem/material_config.hpp"
#include "dem/mpi_domain.hpp"

namespace gh::specimen {

namespace {
// The space the specimen fills: the target box's volume, or in 2D its area in the plane.
double target_space(const SpecimenParams& p) { return p.dimension == 2 ? p.box_size[0] * p.box_size[1] : p.box_size.prod(); }
}  // namespace

double lowest_reachable_e0(const GradingCurve& g, int dimension) {
  const double ratio = g.d_max() / g.d_min();
  const double bound = dimension == 2 ? 0.18 : 0.50, widest = dimension == 2 ? 0.05 : 0.10;
  if (ratio <= 3.0) return bound;
  const double t = std::min(1.0, std::log(ratio / 3.0) / std::log(10.0 / 3.0));
  return bound - widest * t;
}

void validate(const SpecimenParams& p) {
  std::vector<std::string> problems;
  auto num = [](double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  };
  const char* axis_name[3] = {"width_x", "height_y", "depth_z"};
  if (p.dimension != 2 && p.dimension != 3) problems.push_back("dimension = " + std::to_string(p.dimension) + " must be 2 or 3");
  for (int a = 0; a < 3; ++a) {
    if (!(p.box_size[a] > 0.0)) problems.push_back(std::string("box ") + axis_name[a] + " = " + num(p.box_size[a]) + " m must be positive");
    else if (p.box_size[a] < p.grading.d_max() && !(a == 2 && p.dimension == 2))  // 2D: z is the layer's thickness
      problems.push_back(std::string("box ") + axis_name[a] + " = " + num(p.box_size[a]) + " m is smaller than the largest grain d_max = " + num(p.grading.d_max()) + " m");
  }
  if (!(p.confining_stress > 0.0)) problems.push_back("confining_stress = " + num(p.confining_stress) + " Pa must be positive");
  if (!(p.material.density > 0.0)) problems.push_back("material density = " + num(p.material.density) + " kg/m³ must be positive");
  if (!(p.material.young > 0.0)) problems.push_back("material young = " + num(p.material.young) + " Pa must be positive");
  if (!(p.wall_material.young > 0.0)) problems.push_back("wall young = " + num(p.wall_material.young) + " Pa must be positive");
  if (const std::string m = dem::material_problem(p.material); !m.empty()) problems.push_back(m);
  const auto& c = p.compaction;
  if (!(c.loose_solid_fraction > 0.0 && c.loose_solid_fraction <= 0.4))
    problems.push_back("compaction loose_solid_fraction = " + num(c.loose_solid_fraction) + " must lie in (0, 0.4] (random placement jams above)");
  const double lowest = lowest_reachable_e0(p.grading, p.dimension);
  if (!(p.e0 >= lowest))
    problems.push_back("e0 = " + num(p.e0) + " is below " + num(lowest) + ", the lowest void ratio reduced-friction compaction can reach for d_max/d_min = " +
                       num(p.grading.d_max() / p.grading.d_min()) + (p.dimension == 2 ? " in 2D" : ""));
  else if (c.loose_solid_fraction > 0.0 && !(p.e0 < 1.0 / c.loose_solid_fraction - 1.0))
    problems.push_back("e0 = " + num(p.e0) + " is not denser than the loose cloud (e = " + num(1.0 / c.loose_solid_fraction - 1.0) + ")");
  if (!(c.friction_factor > 0.0 && c.friction_factor < 1.0)) problems.push_back("compaction friction_factor must lie in (0, 1)");
  if (!(c.initial_friction >= 0.0 && c.initial_friction < M_PI / 2)) problems.push_back("compaction initial friction must lie in [0°, 90°)");
  if (!(c.strain_rate > 0.0)) problems.push_back("compaction strain_rate must be positive");
  if (!(c.damping >= 0.0 && c.damping < 1.0)) problems.push_back("compaction damping must lie in [0, 1)");
  if (!(c.servo_gain > 0.0 && c.servo_gain <= 1.0)) problems.push_back("compaction servo_gain must lie in (0, 1]");
  if (!(c.time_step_factor > 0.0 && c.time_step_factor <= 1.0)) problems.push_back("compaction time_step_factor must lie in (0, 1]");
  if (!(c.e0_tolerance > 0.0)) problems.push_back("compaction e0_tolerance must be positive");
  if (!(c.stress_tolerance > 0.0)) problems.push_back("compaction stress_tolerance must be positive");
  if (!(c.unbalanced_tolerance > 0.0) || !(c.stage_unbalanced > 0.0)) problems.push_back("compaction unbalanced tolerances must be positive");
  if (c.max_steps <= 0 || c.check_interval <= 0 || c.progress_interval <= 0) problems.push_back("compaction step counts must be positive");
  if (!problems.empty()) {
    std::string msg = "specimen: ";
    for (std::size_t k = 0; k < problems.size(); ++k) msg += (k ? "; " : "") + problems[k];
    throw InputError(msg);
  }
}

SpecimenEstimate preflight(const SpecimenParams& p, const GuardLimits& limits) {
  Guards g(limits);
  dem::check_material_plausible(g, p.material, p.wall_material);
  g.confining_stress("confining_stress", p.confining_stress);
  SpecimenEstimate e;
  const double volume = p.box_size.prod();
  e.spheres = target_space(p) / (1.0 + p.e0) / (p.dimension == 2 ? p.grading.mean_grain_area() : p.grading.mean_grain_volume());
  // Bytes per sphere of a generation: the engine's state, contacts and neighbour lists (as a
  // run's, scenario/preflight.cpp), the placement grid and the growth stages' copies; the paper's
  // 64k specimen peaked below this per sphere.
  constexpr double kBytesPerSphere = 4096, kBaseBytes = 64.0 * 1024 * 1024;
  e.memory_bytes = kBaseBytes + e.spheres * kBytesPerSphere;
  char detail[96];
  std::snprintf(detail, sizeof detail, "about %.3g spheres in a %.3g m³ box", e.spheres, volume);
  g.memory("the specimen", e.memory_bytes, detail);
  g.finish("specimen");
  e.warnings = g.warnings();
  return e;
}

Vec3Array place_randomly(const Eigen::VectorXd& radii, const Box& box, std::uint64_t seed, bool planar) {
  const auto n = static_cast<std::size_t>(radii.size());
  std::mt19937_64 rng(seed);
  auto uniform = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  const double r_max = radii.maxCoeff();
  const double cell = 2.0 * r_max;  // two spheres in non-adjacent cells cannot overlap
  Eigen::Vector3i cells;
  for (int a = 0; a < 3; ++a) cells[a] = std::max(1, static_cast<int>(box.size()[a] / cell));
  const Vec3 cell_size = box.size().array() / cells.cast<double>().array();
  std::vector<std::vector<int>> grid(static_cast<std::size_t>(cells.prod()));
  auto cell_of = [&](const Vec3& x) {
    Eigen::Vector3i c;
    for (int a = 0; a < 3; ++a) c[a] = std::clamp(static_cast<int>((x[a] - box.lo[a]) / cell_size[a]), 0, cells[a] - 1);
    return c;
  };
  auto index = [&](const Eigen::Vector3i& c) { return static_cast<std::size_t>((c[2] * cells[1] + c[1]) * cells[0] + c[0]); };

  // Largest first: big grains find room while the box is empty, small ones fill the gaps.
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return radii[a] > radii[b]; });
  Vec3Array x(3, static_cast<Eigen::Index>(n));
  for (int i : order) {
    const double r = radii[i];
    bool placed = false;
    for (int attempt = 0; attempt < 10000 && !placed; ++attempt) {
      Vec3 p;
      for (int a = 0; a < 3; ++a) p[a] = box.lo[a] + r + uniform() * (box.size()[a] - 2.0 * r);
      if (planar) p[2] = 0.5 * (box.lo[2] + box.hi[2]);
      const Eigen::Vector3i c = cell_of(p);
      bool free = true;
      for (int dz = -1; dz <= 1 && free; ++dz)
        for (int dy = -1; dy <= 1 && free; ++dy)
          for (int dx = -1; dx <= 1 && free; ++dx) {
            const Eigen::Vector3i q = c + Eigen::Vector3i(dx, dy, dz);
            if ((q.array() < 0).any() || (q.array() >= cells.array()).any()) continue;
            for (int j : grid[index(q)]) {
              const double reach = r + radii[j];
              if ((x.col(j) - p).squaredNorm() < reach * reach) {
                free = false;
                break;
              }
            }
          }
      if (free) {
        x.col(i) = p;
        grid[index(c)].push_back(i);
        placed = true;
      }
    }
    if (!placed)
      throw RuntimeFailure("specimen: random placement found no room for a sphere of radius " + std::to_string(r) +
                           " m after 10000 tries; lower compaction.loose_solid_fraction");
  }
  return x;
}

double void_ratio(const Packing& p) {
  if (!p.box) throw InputError("void ratio: the packing has no box");
  const double vs = p.solid_volume();
  return (p.box->volume() - vs) / vs;
}

void write_paraview(const std::filesystem::path& xdmf, const Packing& p) {
  xdmf::Grid g = xdmf::Grid::point_cloud(p.centres);
  g.point_field("radius", p.radii.transpose());
  xdmf::write(xdmf, g, "spheres");
}

namespace {

// The walls' box: lengths between opposite walls (order x−, x+, y−, y+, z−, z+); in 2D (four
// walls) the z range is `layer`'s.
Box wall_box(const std::vector<dem::Wall>& w, const Box& layer) {
  Box b = layer;
  for (std::size_t k = 0; k < w.size(); ++k) (w[k].side > 0 ? b.lo : b.hi)[w[k].axis] = w[k].position;
  return b;
}

// Area of the box's face normal to `axis` (box lengths `len`).
double face_area(const Vec3& len, int axis) { return len[(axis + 1) % 3] * len[(axis + 2) % 3]; }

struct State {
  double e = 0.0;
  double stress[6] = {};
  double worst_stress = 0.0;  // max |σ − σc|/σc
  double mean_stress = 0.0;   // |mean of the six σ − σc|/σc
  double unbalanced = 0.0;
};

// The engine of the generation: the loose cloud between six walls, with the compaction's friction,
// density scaling (the time step then that of the largest sphere) and damping.
dem::Engine compaction_engine(const SpecimenParams& p, const Vec3Array& centres, const Eigen::VectorXd& radii, const Box& loose) {
  const auto& c = p.compaction;
  dem::Material compaction_mat = p.material;
  compaction_mat.friction_angle = std::min(c.initial_friction, p.material.friction_angle);
  auto spheres = dem::sort_spatially(dem::make_spheres(centres, radii, p.material.density));
  dem::EngineParams ep;
  ep.dt = c.time_step_factor * dem::p_wave_time_step(spheres, p.material);
  if (c.density_scaling) {
    // m ∝ ρ·R³ and K_n ∝ E·R: with ρ·(R_max/R)² every sphere has m/K_n of the largest, whose
    // stable step (docs/physics.md, the bound per sphere) then holds for all: dt grows by R_max/R_min.
    const double r_max = spheres.radius.maxCoeff();
    spheres.mass.array() *= (r_max / spheres.radius.array()).square();
    spheres.inertia = 0.4 * spheres.mass.array() * spheres.radius.array().square();
    ep.dt *= r_max / spheres.radius.minCoeff();
  }
  ep.damping = c.damping;
  ep.track_energy = false;
  ep.threads = p.threads;
  ep.planar = p.dimension == 2;
  auto walls = dem::box_walls(loose, p.wall_material);
  if (ep.planar) walls.resize(4);  // x and y: the plane holds the layer in z
  for (auto& w : walls) w.servo_gain = c.servo_gain;  // Compaction::steer_walls sets the control each step
  return dem::Engine(std::move(spheres), compaction_mat, std::move(walls), ep);
}

// The walls' steering and the equilibrium checks of docs/specimen.md §3, around the engine. With
// SpecimenParams::mpi a domain per rank steps the run (as the compression test's driver does):
// engine_ then holds the whole run's walls and clock after every step, which the steering and
// the checks read, and its spheres only where a check needs them (the unbalanced force ratio) and
// at the end, gathered from every rank.
class Compaction {
 public:
  Compaction(const SpecimenParams& p, dem::Engine engine, double solid, const Box& layer)
      : p_(p), c_(p.compaction), engine_(std::move(engine)), solid_(solid), layer_(layer),
        friction_(std::min(p.compaction.initial_friction, p.material.friction_angle)) {
    if (p.mpi) domain_ = std::make_unique<dem::MpiDomain>(engine_, MPI_COMM_WORLD);
  }

  // The whole run now (collective with SpecimenParams::mpi).
  const dem::Engine& engine() {
    if (domain_) engine_ = domain_->whole();
    return engine_;
  }
  double friction() const { return friction_; }
  int ranks() const { return domain_ ? domain_->ranks() : 1; }
  long domain_rebuilds() const { return domain_ ? domain_->redistributions() : 0; }

  // Densification stages: compact to equilibrium at σc, lower the friction while e is too high.
  // Returns the number of stages.
  int densify() {
    int stages = 1;
    const double sc = p_.confining_stress;
    for (;;) {
      // A stage that reaches the target need not settle first: the relaxation does that.
      const State s = run_to_equilibrium("compact", c_.stage_unbalanced, p_.e0 + c_.e0_tolerance);
      if (s.e <= p_.e0 + c_.e0_tolerance) return stages;
      if (friction_ == 0.0)
        throw RuntimeFailure("specimen: frictionless compaction under " + std::to_string(sc) + " Pa stops at e = " + std::to_string(s.e) +
                             ", above the target e0 = " + std::to_string(p_.e0) + "; the method cannot reach it for this grading and box");
      friction_ *= c_.friction_factor;
      if (friction_ < c_.min_friction) friction_ = 0.0;
      dem::Material m = p_.material;
      m.friction_angle = friction_;
      set_material(m);
      ++stages;
      if (!p_.quiet)
        std::fprintf(stderr, "specimen stage %d: e = %.4f > %.4f, friction lowered to %.3f deg\n", stages, s.e, p_.e0 + c_.e0_tolerance,
                     friction_ * 180.0 / M_PI);
    }
  }

  // CompactionParams::opening_strain: the densified assembly settled at its stage's friction (to
  // equilibrium, or until e comes down to e0), its
  // centres and walls dilated about the box centre (in 2D in the plane), the velocities zeroed,
  // and compressed again to σc with the paper's friction, the box keeping its shape. Returns the
  // settled state's e and coordination.
  std::pair<double, double> open_and_close() {
    // Settled, but not below the target e0, whatever the walls' stresses then (the assembly is
    // opened and compressed again): the opening loosens it only a little.
    const State dense = run_to_equilibrium("settle", c_.stage_unbalanced, p_.e0, Stop::at_any_stress);
    const dem::Engine& whole = engine();  // gathered on every rank (SpecimenParams::mpi)
    const double dense_z = 2.0 * static_cast<double>(whole.touching_pairs()) / static_cast<double>(whole.spheres().size());
    const double stretch = 1.0 + c_.opening_strain;
    const Box box = wall_box(engine_.walls(), layer_);
    const Vec3 centre = 0.5 * (box.lo + box.hi);
    const int axes = p_.dimension == 2 ? 2 : 3;
    dem::Spheres& sp = engine_.spheres_mutable();
    for (Eigen::Index i = 0; i < sp.position.cols(); ++i)
      for (int a = 0; a < axes; ++a) sp.position(a, i) = centre[a] + stretch * (sp.position(a, i) - centre[a]);
    sp.velocity.setZero();
    sp.angular_velocity.setZero();
    engine_.invalidate_neighbours();
    for (auto& w : engine_.walls()) w.position = centre[w.axis] + stretch * (w.position - centre[w.axis]);
    if (!p_.quiet)
      std::fprintf(stderr, "specimen opened: e = %.4f, Z = %.3f at %.3f deg, dilated by %.3g %%, the paper's friction restored\n", dense.e, dense_z,
                   friction_ * 180.0 / M_PI, 100.0 * c_.opening_strain);
    if (domain_) domain_ = std::make_unique<dem::MpiDomain>(engine_, MPI_COMM_WORLD);
    set_material(p_.material);
    friction_ = p_.material.friction_angle;
    run_to_equilibrium("close", c_.stage_unbalanced, -1.0);
    return {dense.e, dense_z};
  }

  // The paper's friction back, relaxed to the final equilibrium criterion, each wall on its own.
  State relax() {
    shape_kept_ = false;
    set_material(p_.material);
    friction_ = p_.material.friction_angle;
    const State s = run_to_equilibrium("relax", c_.unbalanced_tolerance, -1.0);
    progress("done", s);
    return s;
  }

 private:
  void step() {
    if (!domain_) return engine_.step();
    domain_->walls_mutable() = engine_.walls();  // the controls and targets steer_walls() set
    domain_->step();
    dem::domain::follow(engine_, domain_->walls(), domain_->time(), domain_->step_count(), domain_->energy());
  }
  void set_material(const dem::Material& m) {
    engine_.set_material(m);
    if (domain_) domain_->set_material(m);
  }
  double unbalanced_force_ratio() { return engine().unbalanced_force_ratio(); }

  // How the walls move each step. While densifying, the box keeps the target's shape: one
  // isotropic strain increment δε for all walls, the least-squares fit of the six walls' force
  // errors with their contact stiffnesses, δε = gain·Σ_k (σc A_k − F_k) h_k / Σ_k K_k h_k² (h_k the
  // half box length along the wall's axis), at most strain_rate·dt; the mean wall stress then
  // servoes to σc. Independent stress servos on the six walls instead let the box drift to another
  // aspect (measured: height +11 %, width −10 % on the paper specimen). In the final relaxation each
  // wall is servoed to σc on its own, which only evens out the few per cent of stress anisotropy.
  void steer_walls() {
    const double sc = p_.confining_stress, dt = engine_.params().dt;
    const Box b = wall_box(engine_.walls(), layer_);
    const Vec3 len = b.size();
    double num = 0.0, den = 0.0;
    for (const auto& w : engine_.walls()) {
      const int a = w.axis;
      const double half = 0.5 * len[a];
      num += (sc * face_area(len, a) - w.normal_force) * half;
      den += w.stiffness * half * half;
    }
    const double max_strain = c_.strain_rate * dt;
    const double strain = den > 0.0 ? std::clamp(c_.servo_gain * num / den, -max_strain, max_strain) : max_strain;
    for (auto& w : engine_.walls()) {
      const int a = w.axis;
      w.target_force = sc * face_area(len, a);
      // Closing speed proportional to the half length: all walls arrive together (isotropic strain).
      w.max_speed = c_.strain_rate * 0.5 * len[a];
      w.control = shape_kept_ ? dem::Wall::Control::Velocity : dem::Wall::Control::Force;
      if (shape_kept_) w.velocity = w.side * strain * 0.5 * len[a] / dt;
    }
  }

  // e and the wall stresses now (the unbalanced ratio, costlier, only where a check needs it).
  State measure() {
    const double sc = p_.confining_stress;
    State s;
    const Box b = wall_box(engine_.walls(), layer_);
    const Vec3 len = b.size();
    s.e = (b.volume() - solid_) / solid_;
    const std::size_t nw = engine_.walls().size();
    for (std::size_t k = 0; k < nw; ++k) {
      const auto& w = engine_.walls()[k];
      s.stress[k] = w.normal_force / face_area(len, w.axis);
      s.worst_stress = std::max(s.worst_stress, std::abs(s.stress[k] - sc) / sc);
      s.mean_stress += s.stress[k] / static_cast<double>(nw);
    }
    s.mean_stress = std::abs(s.mean_stress - sc) / sc;
    return s;
  }

  void progress(const char* phase, const State& s) {
    if (p_.quiet) return;
    std::string stresses;
    for (std::size_t k = 0; k < engine_.walls().size(); ++k) {
      char v[24];
      std::snprintf(v, sizeof v, " %.1f", s.stress[k] / 1e3);
      stresses += v;
    }
    std::fprintf(stderr, "specimen %-8s step %8lld  e=%.4f  sigma[kPa]%s  unbalanced=%.2e  friction=%.3f deg\n", phase,
                 static_cast<long long>(engine_.step_count()), s.e, stresses.c_str(), s.unbalanced, friction_ * 180.0 / M_PI);
  }

  // Steps until the walls hold σc (within the stress tolerance) and the unbalanced force ratio is
  // below `unbalanced`, or, while the walls hold σc, e has come down to `e_stop`; the state then.
  // Stop::at_any_stress: down to e_stop whatever the walls' stresses.
  enum class Stop { at_confining_stress, at_any_stress };
  State run_to_equilibrium(const char* phase, double unbalanced, double e_stop, Stop stop = Stop::at_confining_stress) {
    for (;;) {
      steer_walls();
      step();
      if (engine_.step_count() >= c_.max_steps)
        throw RuntimeFailure("specimen: no equilibrium within compaction.max_steps = " + std::to_string(c_.max_steps) + " steps (e = " +
                             std::to_string(measure().e) + ")");
      const long k = static_cast<long>(engine_.step_count());
      if (k % c_.check_interval != 0) continue;
      State s = measure();
      const bool stresses_ok = (shape_kept_ ? s.mean_stress : s.worst_stress) <= c_.stress_tolerance;
      const bool report = k % c_.progress_interval == 0;
      if (stresses_ok || report) s.unbalanced = unbalanced_force_ratio();
      if (report) progress(phase, s);
      if (stresses_ok && (s.unbalanced < unbalanced || s.e <= e_stop)) return s;
      if (stop == Stop::at_any_stress && s.e <= e_stop) return s;
    }
  }

  const SpecimenParams& p_;
  const CompactionParams& c_;
  dem::Engine engine_;
  double solid_;  // Σ grain volumes (2D: disc areas × thickness)
  Box layer_;     // 2D: the layer's z range
  double friction_;
  bool shape_kept_ = true;
  std::unique_ptr<dem::MpiDomain> domain_;  // SpecimenParams::mpi: this rank's domain, which steps
};

// Overlaps of every sphere pair in the candidate list (which holds all touching pairs) and of the
// walls, relative to the smaller radius.
void measure_overlaps(const dem::Engine& engine, SpecimenResult& r) {
  const auto& sp = engine.spheres();
  const auto& pc = engine.pair_contacts();
  double sum = 0.0;
  long touching = 0;
  for (std::size_t k = 0; k < pc.size(); ++k) {
    const auto [a, b] = pc.pair[k];
    const double ov = sp.radius[a] + sp.radius[b] - (sp.position.col(a) - sp.position.col(b)).norm();
    if (ov <= 0.0) continue;
    const double rel = ov / std::min(sp.radius[a], sp.radius[b]);
    sum += rel;
    r.max_overlap = std::max(r.max_overlap, rel);
    ++touching;
  }
  r.mean_overlap = touching ? sum / static_cast<double>(touching) : 0.0;
  for (const auto& w : engine.walls())
    for (Eigen::Index i = 0; i < sp.position.cols(); ++i) {
      const double pen = sp.radius[i] - w.side * (sp.position(w.axis, i) - w.position);
      if (pen > 0.0) r.max_wall_overlap = std::max(r.max_wall_overlap, pen / sp.radius[i]);
    }
}

}  // namespace

SpecimenResult generate(const SpecimenParams& p) {
  validate(p);
  const auto t0 = std::chrono::steady_clock::now();
  const auto& c = p.compaction;

  // Grain sizes: the solid volume the target box holds at e0 (2D: the discs' area in the plane).
  const bool planar = p.dimension == 2;
  const double thickness = p.box_size[2];
  const double space = target_space(p);
  const double target_solid = space / (1.0 + p.e0);
  const GradingSample sample = draw_grading(p.grading, target_solid, p.seed, p.dimension);
  const Eigen::VectorXd radii = sample.diameters / 2.0;

  // Loose cloud in the box enlarged about the target's centre so its solid fraction is the loose
  // one (2D: enlarged in x and y only, the layer keeps its thickness).
  const double grow = sample.solid / c.loose_solid_fraction / space;
  const double scale = planar ? std::sqrt(grow) : std::cbrt(grow);
  Box loose;
  loose.lo = 0.5 * p.box_size * (1.0 - scale);
  loose.hi = 0.5 * p.box_size * (1.0 + scale);
  if (planar) loose.lo[2] = 0.0, loose.hi[2] = thickness;
  // A separate stream for placement, so that changing the placement does not change the grading.
  const Vec3Array centres = place_randomly(radii, loose, p.seed ^ 0x9E3779B97F4A7C15ull, planar);

  Compaction compaction(p, compaction_engine(p, centres, radii, loose), planar ? sample.solid * thickness : sample.solid, loose);
  SpecimenResult r;
  r.stages = compaction.densify();
  r.compaction_friction = compaction.friction();
  if (c.opening_strain > 0.0) std::tie(r.dense_e, r.dense_coordination) = compaction.open_and_close();
  const State s = compaction.relax();

  const dem::Engine& engine = compaction.engine();
  r.mpi_ranks = compaction.ranks();
  r.domain_rebuilds = compaction.domain_rebuilds();
  const auto& sp = engine.spheres();
  r.packing.centres = sp.position;
  r.packing.radii = sp.radius;
  r.packing.box = wall_box(engine.walls(), loose);
  r.packing.dimension = p.dimension;
  r.e0 = s.e;
  r.coordination = 2.0 * static_cast<double>(engine.touching_pairs()) / static_cast<double>(sp.size());
  for (int k = 0; k < 6; ++k) r.wall_stress[k] = s.stress[k];
  r.grading_deviation = grading_deviation(p.grading, sample.diameters);
  r.unbalanced = s.unbalanced;
  measure_overlaps(engine, r);
  r.steps = static_cast<long>(engine.step_count());
  r.dt = engine.params().dt;
  r.e0_met = std::abs(r.e0 - p.e0) <= c.e0_tolerance;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace gh::specimen
