#include "dem/engine.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "dem/material_config.hpp"

namespace gh::dem {

namespace {

inline double sign(double v) { return (v > 0.0) - (v < 0.0); }

// Eq. 8 on one 3-vector: f_k − α·sgn(v_k)·|f_k| with v the velocity predicted at time t.
// Returns the damped force; adds α·|f_k|·sgn(v_k)·v̄_k·dt to `dissipated` via the caller.
inline Vec3 cundall_damp(const Vec3& f, const Vec3& v_predicted, double alpha) {
  Vec3 out;
  for (int k = 0; k < 3; ++k) out[k] = f[k] - alpha * sign(v_predicted[k]) * std::abs(f[k]);
  return out;
}

}  // namespace

// Per-thread accumulators, padded to a cache line so threads do not share one.
struct alignas(64) Engine::ThreadSums {
  double friction = 0, rolling = 0, opening = 0;
  double elastic_normal = 0, elastic_shear = 0, elastic_rolling = 0;
  double kinetic_t = 0, kinetic_r = 0, damping = 0, gravity = 0, driven = 0;
  double move2 = 0;

  ThreadSums& operator+=(const ThreadSums& o) {
    friction += o.friction, rolling += o.rolling, opening += o.opening;
    elastic_normal += o.elastic_normal, elastic_shear += o.elastic_shear, elastic_rolling += o.elastic_rolling;
    kinetic_t += o.kinetic_t, kinetic_r += o.kinetic_r, damping += o.damping, gravity += o.gravity, driven += o.driven;
    move2 = std::max(move2, o.move2);
    return *this;
  }
};

// Each thread's share of each wall's load, slot t·walls + w (summed in thread order).
struct Engine::WallLoads {
  std::vector<Vec3> force, moment;
  std::vector<double> stiffness;
};

double p_wave_time_step(const Spheres& s, const Material& m) {
  if (s.size() == 0) throw std::invalid_argument("p_wave_time_step: no spheres");
  return p_wave_time_step(s.radius.minCoeff(), m);
}

double p_wave_time_step(double smallest_radius, const Material& m) { return smallest_radius * std::sqrt(m.density / m.young); }

Engine::Engine(Spheres spheres, Material material, std::vector<Wall> walls, EngineParams params)
    : s_(std::move(spheres)), mat_(material), walls_(std::move(walls)), p_(params) {
  if (s_.size() == 0) throw std::invalid_argument("Engine: no spheres");
  if (!(p_.damping >= 0.0 && p_.damping < 1.0)) throw std::invalid_argument("Engine: damping must be in [0, 1)");
  if (const std::string m = material_problem(mat_); !m.empty()) throw std::invalid_argument("Engine: " + m);
  if (p_.dt <= 0.0) p_.dt = 0.5 * p_wave_time_step(s_, mat_);
  if (p_.skin <= 0.0) p_.skin = 0.1 * s_.radius.minCoeff();
  threads_ = p_.threads > 0 ? p_.threads : omp_get_max_threads();
  if (p_.planar) {
    // The motions the plane forbids are removed from the start (the step keeps them zero).
    s_.velocity.row(2).setZero();
    s_.angular_velocity.topRows<2>().setZero();
  }
  for (int t = 1; t < threads_; ++t) {
    thread_force_.emplace_back(Vec3Array::Zero(3, static_cast<Eigen::Index>(s_.size())));
    thread_torque_.emplace_back(Vec3Array::Zero(3, static_cast<Eigen::Index>(s_.size())));
  }
  rebuild_neighbours();
  reset_energy();
}

void Engine::set_time_step(double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("Engine: time step must be positive");
  p_.dt = dt;
}

template <class PairFn, class WallFn>
void Engine::for_each_contact(PairFn&& on_pair, WallFn&& on_wall) const {
  const PairMaterial mat(mat_);
  const bool twist_spring = twist_of(mat_) == Twist::spring;
  // By overlap, not by the `touching` flag of the last step: a packing loaded from a file overlaps
  // before any step, and its normal springs hold energy already (their shear springs are still 0).
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const auto [a, b] = pairs_.pair[k];
    ContactGeometry g;
    if (!sphere_sphere_geometry(s_.position.col(a), s_.position.col(b), s_.radius[a], s_.radius[b], g)) continue;
    ContactPhysics ph = sphere_sphere_physics(mat, s_.radius[a], s_.radius[b]);
    if (twist_spring) add_twisting_spring(mat, s_.radius[a], s_.radius[b], ph);
    on_pair(static_cast<Eigen::Index>(k), g, ph);
  }
  for (std::size_t k = 0; k < wall_pairs_.size(); ++k) {
    const auto [i, wi] = wall_pairs_.pair[k];
    const Wall& wall = walls_[static_cast<std::size_t>(wi)];
    ContactGeometry g;
    if (!sphere_wall_geometry(wall, s_.position.col(i), s_.radius[i], g)) continue;
    on_wall(static_cast<Eigen::Index>(k), g, sphere_wall_physics(wall.material, s_.radius[i]));
  }
}

namespace {
// The shear force was capped at μ·F_n by the last step (eq. 4) with the overlap before that step's
// move; F_n here is from the current overlap, which differs by a step's motion (relative changes
// of about 1e-4 in a quasi-static test): a contact counts as sliding within 0.1 % of the limit.
bool at_coulomb_limit(double shear, double limit) { return limit > 0.0 && shear >= limit * (1.0 - kSlidingTolerance); }
}  // namespace

std::vector<ContactForce> Engine::contact_forces() const {
  std::vector<ContactForce> out;
  for_each_contact(
      [&](Eigen::Index k, const ContactGeometry& g, const ContactPhysics& ph) {
        const auto [a, b] = pairs_.pair[static_cast<std::size_t>(k)];
        ContactForce c;
        c.a = a;
        c.b = b;
        c.normal = g.normal;
        const double fn = normal_force(ph, g);
        c.force = fn * g.normal + pairs_.shear_force.col(k);
        c.point = s_.position.col(a) + g.branch_a * g.normal;
        c.moment = pairs_.moment.col(k);
        c.sliding = at_coulomb_limit(pairs_.shear_force.col(k).norm(), ph.tan_friction * fn);
        out.push_back(c);
      },
      [&](Eigen::Index k, const ContactGeometry& g, const ContactPhysics& ph) {
        const auto [i, wi] = wall_pairs_.pair[static_cast<std::size_t>(k)];
        ContactForce c;
        c.a = i;
        c.b = -1 - wi;
        c.normal = g.normal;  // wall → sphere
        const double fn = normal_force(ph, g);
        const Vec3 fs = ph.tan_friction > 0.0 ? Vec3(wall_pairs_.shear_force.col(k)) : Vec3::Zero();
        c.force = fn * g.normal + fs;
        c.point = s_.position.col(i) - g.branch_b * g.normal;
        c.sliding = at_coulomb_limit(fs.norm(), ph.tan_friction * fn);  // false on frictionless walls (limit 0)
        out.push_back(c);
      });
  return out;
}

Energy Engine::stored_energy() const {
  // Kinetic from the current (half-step) velocities, elastic from the stored springs and the
  // current overlaps.
  Energy e;
  e.kinetic_translational = 0.5 * (s_.mass.transpose().array() * s_.velocity.colwise().squaredNorm().array()).sum();
  e.kinetic_rotational = 0.5 * (s_.inertia.transpose().array() * s_.angular_velocity.colwise().squaredNorm().array()).sum();
  for_each_contact(
      [&](Eigen::Index k, const ContactGeometry& g, const ContactPhysics& ph) {
        e.elastic_normal += 0.5 * ph.kn * g.overlap * g.overlap;
        e.elastic_shear += pairs_.shear_force.col(k).squaredNorm() / (2.0 * ph.ks);
        e.elastic_rolling += moment_spring_energy(ph, g.normal, pairs_.moment.col(k));
      },
      [&](Eigen::Index k, const ContactGeometry& g, const ContactPhysics& ph) {
        e.elastic_normal += 0.5 * ph.kn * g.overlap * g.overlap;
        if (ph.ks > 0) e.elastic_shear += wall_pairs_.shear_force.col(k).squaredNorm() / (2.0 * ph.ks);
      });
  return e;
}

void Engine::reset_energy() {
  energy_ = stored_energy();
  energy_.initial = energy_.kinetic() + energy_.elastic();
  for (auto& w : walls_) w.work = 0.0;
}

namespace {

// Walks the candidate list `next` (sorted) against the previous one `old` (sorted): copy(j, i)
// for a pair of both (next[j] == old[i]), clear(j) for a new one. A pair that was not a candidate
// had to be apart by more than the skin, so it had no history.
template <class Pair, class Copy, class Clear>
void carry_history(const std::vector<Pair>& next, const std::vector<Pair>& old, Copy&& copy, Clear&& clear) {
  std::size_t i = 0;
  for (std::size_t j = 0; j < next.size(); ++j) {
    while (i < old.size() && old[i] < next[j]) ++i;
    if (i < old.size() && old[i] == next[j])
      copy(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i));
    else
      clear(static_cast<Eigen::Index>(j));
  }
}

// The list `pair` with the history of `old` where they share pairs. Every column is written once
// (no zero fill first: this runs on every list change).
PairContacts with_history(std::vector<SpherePair> pair, const PairContacts& old) {
  PairContacts next;
  next.pair = std::move(pair);
  const auto np = static_cast<Eigen::Index>(next.pair.size());
  next.shear_force.resize(3, np);
  next.moment.resize(3, np);
  next.normal.resize(3, np);
  next.touching.resize(next.pair.size());
  carry_history(
      next.pair, old.pair,
      [&](Eigen::Index j, Eigen::Index i) {
        next.shear_force.col(j) = old.shear_force.col(i);
        next.moment.col(j) = old.moment.col(i);
        next.normal.col(j) = old.normal.col(i);
        next.touching[static_cast<std::size_t>(j)] = old.touching[static_cast<std::size_t>(i)];
      },
      [&](Eigen::Index j) {
        next.shear_force.col(j).setZero();
        next.moment.col(j).setZero();
        next.normal.col(j).setZero();
        next.touching[static_cast<std::size_t>(j)] = 0;
      });
  return next;
}

WallContacts with_history(std::vector<SphereWallPair> pair, const WallContacts& old) {
  WallContacts next;
  next.pair = std::move(pair);
  next.shear_force.resize(3, static_cast<Eigen::Index>(next.pair.size()));
  next.touching.resize(next.pair.size());
  carry_history(
      next.pair, old.pair,
      [&](Eigen::Index j, Eigen::Index i) {
        next.shear_force.col(j) = old.shear_force.col(i);
        next.touching[static_cast<std::size_t>(j)] = old.touching[static_cast<std::size_t>(i)];
      },
      [&](Eigen::Index j) {
        next.shear_force.col(j).setZero();
        next.touching[static_cast<std::size_t>(j)] = 0;
      });
  return next;
}

// A copy of `list` (sorted) with the elements of `extra` (sorted) that it lacks merged in; none
// when it lacks none.
template <class Pair>
std::optional<std::vector<Pair>> merged_with_new(const std::vector<Pair>& list, std::vector<Pair> extra) {
  extra.erase(std::remove_if(extra.begin(), extra.end(),
                             [&](const Pair& p) { return std::binary_search(list.begin(), list.end(), p); }),
              extra.end());
  if (extra.empty()) return std::nullopt;
  std::vector<Pair> merged(list.size() + extra.size());
  std::merge(list.begin(), list.end(), extra.begin(), extra.end(), merged.begin());
  return merged;
}

}  // namespace

void Engine::rebuild_neighbours() {
  pairs_ = with_history(find_sphere_pairs(s_.position, s_.radius, p_.skin), pairs_);
  built_at_ = s_.position;
  rebuild_wall_pairs();
  max_move2_ = 0.0;
  grown_since_build_ = 0;
  ++rebuilds_;
}

void Engine::rebuild_wall_pairs() {
  wall_pairs_ = with_history(find_wall_pairs(built_at_, s_.radius, walls_, p_.skin), wall_pairs_);
  wall_built_at_.resize(walls_.size());
  for (std::size_t w = 0; w < walls_.size(); ++w) wall_built_at_[w] = walls_[w].position;
}

void Engine::refresh_neighbours(const std::vector<std::int32_t>& moved) {
  for (const std::int32_t i : moved) built_at_.col(i) = s_.position.col(i);
  // Every pair of a moved sphere is checked anew at built_at_, which restores the invariant for
  // it; pairs already listed (with their history) stay, even if now farther apart.
  if (auto list = merged_with_new(pairs_.pair, find_sphere_pairs_of(built_at_, s_.radius, p_.skin, moved))) {
    pairs_ = with_history(std::move(*list), pairs_);
    ++grown_since_build_;
  }
  std::vector<SphereWallPair> near_walls;
  for (std::size_t w = 0; w < walls_.size(); ++w)
    for (const std::int32_t i : moved)
      if (wall_gap(walls_[w], wall_built_at_[w], built_at_.col(i), s_.radius[i]) < p_.skin)
        near_walls.push_back({i, static_cast<std::int32_t>(w)});
  std::sort(near_walls.begin(), near_walls.end());
  if (auto list = merged_with_new(wall_pairs_.pair, std::move(near_walls))) wall_pairs_ = with_history(std::move(*list), wall_pairs_);
  ++refreshes_;
}

void Engine::update_neighbours() {
  // A listed-out pair was more than the skin apart at built_at_; it cannot touch while each of
  // its spheres has moved less than half the skin from there. So only the spheres beyond that
  // need a search. A few (rattlers, grains kicked by a membrane) are searched for alone; when
  // many are, one full rebuild is cheaper. A refresh that finds new pairs copies the whole list
  // to insert them, about a tenth of a rebuild's cost (measured on 64 000 spheres); so after 8
  // such refreshes, or with more than 1/64 of the spheres to search at once, the lists are
  // rebuilt, which also drops the pairs that have moved apart.
  const double half = 0.5 * p_.skin;
  if (max_move2_ > half * half) {
    std::vector<std::int32_t> moved;
    for (Eigen::Index i = 0; i < s_.position.cols(); ++i)
      if ((s_.position.col(i) - built_at_.col(i)).squaredNorm() > half * half) moved.push_back(static_cast<std::int32_t>(i));
    if (grown_since_build_ >= 8 || moved.size() > s_.size() / 64) {
      rebuild_neighbours();
      return;
    }
    refresh_neighbours(moved);
  }
  // The same for walls: a wall may move half the skin from where its pairs were searched for.
  for (std::size_t w = 0; w < walls_.size(); ++w)
    if (std::abs(walls_[w].position - wall_built_at_[w]) > half) {
      rebuild_wall_pairs();
      break;
    }
}

// After the forces and the integration: the threads' sums and wall loads reduced in thread order
// (deterministic for a given thread count), the energy bookkeeping, the walls' motion, the clock and
// the neighbour lists.
template <bool TrackEnergy>
void Engine::finish_step(const std::vector<ThreadSums>& sums, const WallLoads& loads) {
  const int nthreads = threads_;
  const std::size_t nw = walls_.size();
  ThreadSums total;
  for (const auto& a : sums) total += a;
  for (std::size_t wi = 0; wi < nw; ++wi) {
    Wall& wall = walls_[wi];
    wall.force.setZero();
    wall.moment.setZero();
    wall.stiffness = 0.0;
    for (int t = 0; t < nthreads; ++t) {
      wall.force += loads.force[static_cast<std::size_t>(t) * nw + wi];
      wall.moment += loads.moment[static_cast<std::size_t>(t) * nw + wi];
      wall.stiffness += loads.stiffness[static_cast<std::size_t>(t) * nw + wi];
    }
    wall.normal_force = -wall.side * wall.force[wall.axis];
  }
  if constexpr (TrackEnergy) {
    energy_.kinetic_translational = total.kinetic_t;
    energy_.kinetic_rotational = total.kinetic_r;
    energy_.elastic_normal = total.elastic_normal;
    energy_.elastic_shear = total.elastic_shear;
    energy_.elastic_rolling = total.elastic_rolling;
    energy_.friction_dissipation += total.friction;
    energy_.rolling_dissipation += total.rolling;
    energy_.damping_dissipation += total.damping;
    energy_.opening_loss += total.opening;
    energy_.gravity_work += total.gravity;
    energy_.boundary_work += total.driven;
  }
  update_walls();
  time_ += p_.dt;
  ++steps_;

  max_move2_ = total.move2;
  update_neighbours();
}

void Engine::step() {
  // The law's compile-time options and the bookkeeping, chosen once per step (contact_law.hpp).
  auto run = [this]<bool TrackEnergy>() {
    switch (twist_of(mat_)) {
      case Twist::shared: return step_impl<TrackEnergy, LawOptions<Twist::shared>>();
      case Twist::none: return step_impl<TrackEnergy, LawOptions<Twist::none>>();
      case Twist::spring: return step_impl<TrackEnergy, LawOptions<Twist::spring>>();
    }
  };
  p_.track_energy ? run.template operator()<true>() : run.template operator()<false>();
}

// One step: the contacts' forces and the integration in one OpenMP region (below), then
// finish_step. The three loops stay in this one function: written as phases in functions of their
// own (whole loops, or the body of one contact), all inlined, the step took 3–5 % more
// instructions on the 10k bench (callgrind; docs/performance.md), the compiler keeping less in
// registers across the calls.
template <bool TrackEnergy, class Law>
void Engine::step_impl() {
  const double dt = p_.dt;
  const double alpha = p_.damping;
  const Vec3 gravity = p_.gravity;
  const Eigen::Index n = static_cast<Eigen::Index>(s_.size());
  const std::size_t np = pairs_.size();
  const std::size_t nwp = wall_pairs_.size();
  const std::size_t nw = walls_.size();
  const int nthreads = threads_;
  const bool planar = p_.planar;

  std::vector<ThreadSums> sums(static_cast<std::size_t>(nthreads));
  WallLoads loads{std::vector<Vec3>(static_cast<std::size_t>(nthreads) * nw, Vec3::Zero()),
                  std::vector<Vec3>(static_cast<std::size_t>(nthreads) * nw, Vec3::Zero()),
                  std::vector<double>(static_cast<std::size_t>(nthreads) * nw, 0.0)};
  std::vector<Vec3>& wall_force = loads.force;
  std::vector<Vec3>& wall_moment = loads.moment;
  std::vector<double>& wall_stiffness = loads.stiffness;

  const Vec3Array& x = s_.position;
  const Vec3Array& v = s_.velocity;
  const Vec3Array& w = s_.angular_velocity;
  const Eigen::VectorXd& r = s_.radius;
  const PairMaterial mat(mat_);

#pragma omp parallel num_threads(nthreads)
  {
    const int t = omp_get_thread_num();
    Vec3Array& F = t == 0 ? s_.force : thread_force_[static_cast<std::size_t>(t - 1)];
    Vec3Array& T = t == 0 ? s_.torque : thread_torque_[static_cast<std::size_t>(t - 1)];
    F.setZero();
    T.setZero();
    ThreadSums acc;
    LawDissipation diss;

    // --- sphere–sphere contacts ---
#pragma omp for schedule(static) nowait
    for (std::size_t k = 0; k < np; ++k) {
      const std::int32_t a = pairs_.pair[k].a, b = pairs_.pair[k].b;
      const auto ck = static_cast<Eigen::Index>(k);
      ContactGeometry g;
      if (!sphere_sphere_geometry(x.col(a), x.col(b), r[a], r[b], g)) {
        if (pairs_.touching[k]) {
          // Opening: whatever the springs still hold is released (it is tiny, since the limits
          // shrink with F_n to zero before the spheres separate).
          if constexpr (TrackEnergy) {
            ContactPhysics ph = sphere_sphere_physics(mat, r[a], r[b]);
            if constexpr (Law::twist == Twist::spring) add_twisting_spring(mat, r[a], r[b], ph);
            acc.opening += pairs_.shear_force.col(ck).squaredNorm() / (2.0 * ph.ks) +
                           moment_spring_energy(ph, pairs_.normal.col(ck), pairs_.moment.col(ck));
          }
          pairs_.shear_force.col(ck).setZero();
          pairs_.moment.col(ck).setZero();
          pairs_.touching[k] = 0;
        }
        continue;
      }
      ContactPhysics ph = sphere_sphere_physics(mat, r[a], r[b]);
      if constexpr (Law::twist == Twist::spring) add_twisting_spring(mat, r[a], r[b], ph);
      const Vec3& nrm = g.normal;
      const Vec3 wa = w.col(a), wb = w.col(b);
      Vec3 fs, mom;
      if (pairs_.touching[k]) {
        fs = pairs_.shear_force.col(ck);
        mom = pairs_.moment.col(ck);
        rotate_with_contact(pairs_.normal.col(ck), nrm, 0.5 * dt * (wa + wb).dot(nrm), fs, mom);
      } else {
        fs.setZero();
        mom.setZero();
        pairs_.touching[k] = 1;
      }
      // Velocity of B's contact point relative to A's (v_B + ω_B×c_B − v_A − ω_A×c_A by default).
      const Vec3 rel_v = contact_velocity(mat, g, r[a], r[b], v.col(a), v.col(b), wa, wb);
      const double fn = apply_contact_law<Law>(ph, g, rel_v, wb - wa, dt, fs, mom, diss);
      pairs_.shear_force.col(ck) = fs;
      pairs_.moment.col(ck) = mom;
      pairs_.normal.col(ck) = nrm;
      const Vec3 f_on_b = fn * nrm + fs;
      const Vec3 n_x_fs = nrm.cross(fs);
      F.col(b) += f_on_b;
      F.col(a) -= f_on_b;
      T.col(b) += mom - g.branch_b * n_x_fs;  // c_B × F_s = −(R_B − U/2)·n × F_s
      T.col(a) -= mom + g.branch_a * n_x_fs;  // c_A × (−F_s) − M
      if constexpr (TrackEnergy) {
        acc.elastic_normal += 0.5 * fn * g.overlap;
        acc.elastic_shear += fs.squaredNorm() / (2.0 * ph.ks);
        acc.elastic_rolling += moment_spring_energy(ph, nrm, mom);
      }
    }

    // --- sphere–wall contacts: the same law in the wall limit (contact_law.hpp: no moment) ---
#pragma omp for schedule(static) nowait
    for (std::size_t k = 0; k < nwp; ++k) {
      const std::int32_t i = wall_pairs_.pair[k].sphere, wi = wall_pairs_.pair[k].wall;
      const auto ck = static_cast<Eigen::Index>(k);
      const Wall& wall = walls_[static_cast<std::size_t>(wi)];
      ContactGeometry g;
      if (!sphere_wall_geometry(wall, x.col(i), r[i], g)) {
        if (wall_pairs_.touching[k]) {
          if constexpr (TrackEnergy) {
            const ContactPhysics ph = sphere_wall_physics(wall.material, r[i]);
            if (ph.ks > 0) acc.opening += wall_pairs_.shear_force.col(ck).squaredNorm() / (2.0 * ph.ks);
          }
          wall_pairs_.shear_force.col(ck).setZero();
          wall_pairs_.touching[k] = 0;
        }
        continue;
      }
      const ContactPhysics ph = sphere_wall_physics(wall.material, r[i]);
      const Vec3& nrm = g.normal;  // wall → sphere
      const double fn = normal_force(ph, g);
      Vec3 f = fn * nrm;
      const bool was_touching = wall_pairs_.touching[k];
      wall_pairs_.touching[k] = 1;
      if (ph.tan_friction > 0.0) {
        // The shear spring as for pairs: the wall is body A (fixed orientation, moving with its
        // velocity), the sphere body B with branch c = −(R − U/2)·n; it turns with the sphere's
        // spin about n.
        Vec3 fs = was_touching ? Vec3(wall_pairs_.shear_force.col(ck)) : Vec3::Zero();
        Vec3 no_moment = Vec3::Zero();
        if (was_touching) rotate_with_contact(nrm, nrm, 0.5 * dt * w.col(i).dot(nrm), fs, no_moment);
        Vec3 wall_v = Vec3::Zero();
        wall_v[wall.axis] = wall.velocity;
        const Vec3 rel_v = v.col(i) - g.branch_b * w.col(i).cross(nrm) - wall_v;
        shear_spring(ph, nrm, fn, rel_v, dt, fs, diss);
        wall_pairs_.shear_force.col(ck) = fs;
        f += fs;
        T.col(i) -= g.branch_b * nrm.cross(fs);
        if constexpr (TrackEnergy) acc.elastic_shear += fs.squaredNorm() / (2.0 * ph.ks);
      }
      F.col(i) += f;
      const std::size_t slot = static_cast<std::size_t>(t) * nw + static_cast<std::size_t>(wi);
      wall_force[slot] -= f;
      wall_stiffness[slot] += ph.kn;
      wall_moment[slot] -= (x.col(i) - g.branch_b * nrm).cross(f);  // at the contact point
      if constexpr (TrackEnergy) acc.elastic_normal += 0.5 * fn * g.overlap;
    }
#pragma omp barrier

    // --- damping and leapfrog integration ---
#pragma omp for schedule(static)
    for (Eigen::Index i = 0; i < n; ++i) {
      Vec3 f = s_.force.col(i);
      Vec3 tq = s_.torque.col(i);
      for (int o = 1; o < nthreads; ++o) {
        f += thread_force_[static_cast<std::size_t>(o - 1)].col(i);
        tq += thread_torque_[static_cast<std::size_t>(o - 1)].col(i);
      }
      s_.force.col(i) = f;
      s_.torque.col(i) = tq;
      const double m = s_.mass[i], inertia = s_.inertia[i];
      const Vec3 v_old = s_.velocity.col(i), w_old = s_.angular_velocity.col(i);
      Vec3 v_new = v_old, w_new = w_old;
      if (s_.driven[static_cast<std::size_t>(i)]) {
        if constexpr (TrackEnergy) acc.driven += -(f.dot(v_old) + tq.dot(w_old)) * dt;  // work of the driver
      } else {
        const Vec3 f_total = f + m * gravity + s_.external_force.col(i);
        const Vec3 t_total = tq + s_.external_torque.col(i);
        Vec3 f_damped = cundall_damp(f_total, v_old + (0.5 * dt / m) * f_total, alpha);
        Vec3 t_damped = cundall_damp(t_total, w_old + (0.5 * dt / inertia) * t_total, alpha);
        if (planar) {
          // The plane's reaction cancels what would move the sphere out of it (it does no work:
          // v_z = ω_x = ω_y = 0, so the damping and work sums below are unchanged by it).
          f_damped[2] = 0.0;
          t_damped[0] = t_damped[1] = 0.0;
        }
        v_new += (dt / m) * f_damped;
        w_new += (dt / inertia) * t_damped;
        if constexpr (TrackEnergy) {
          // Leapfrog's exact kinetic energy change over the step is F·v̄·dt with v̄ the mean of
          // the two half-step velocities, so every force's work is taken with v̄.
          const Vec3 vbar = 0.5 * (v_old + v_new), wbar = 0.5 * (w_old + w_new);
          acc.kinetic_t += 0.5 * m * vbar.squaredNorm();
          acc.kinetic_r += 0.5 * inertia * wbar.squaredNorm();
          acc.damping += ((f_total - f_damped).dot(vbar) + (t_total - t_damped).dot(wbar)) * dt;
          acc.gravity += m * gravity.dot(vbar) * dt;
          acc.driven += (s_.external_force.col(i).dot(vbar) + s_.external_torque.col(i).dot(wbar)) * dt;
        }
      }
      s_.velocity.col(i) = v_new;
      s_.angular_velocity.col(i) = w_new;
      s_.position.col(i) += dt * v_new;
      const Vec3 dphi = dt * w_new;
      s_.rotation.col(i) += dphi;
      // Orientation: q ← (1, ½·dφ) ⊗ q (ω is in the world frame), renormalised by one Newton step
      // for 1/|q| about 1: |q|² − 1 = |½·dφ|² ≈ 1e-12, so the error left is of order 1e-24.
      const Eigen::Vector4d q = s_.orientation.col(i);
      const Vec3 h = 0.5 * dphi;
      Eigen::Vector4d qn;
      qn[0] = q[0] - h.dot(q.tail<3>());
      qn.tail<3>() = q[0] * h + q.tail<3>() + h.cross(Vec3(q.tail<3>()));
      s_.orientation.col(i) = qn * (1.5 - 0.5 * qn.squaredNorm());
      acc.move2 = std::max(acc.move2, (s_.position.col(i) - built_at_.col(i)).squaredNorm());
    }
    sums[static_cast<std::size_t>(t)] = acc;
    sums[static_cast<std::size_t>(t)].friction = diss.friction;
    sums[static_cast<std::size_t>(t)].rolling = diss.rolling;
  }

  finish_step<TrackEnergy>(sums, loads);
}

void Engine::update_walls() {
  const double dt = p_.dt;
  for (Wall& wall : walls_) {
    if (wall.control == Wall::Control::Force) {
      // Move outward (−side) when pushed harder than the target, inward when less.
      double step_move = 0.0;
      if (wall.stiffness > 0.0)
        step_move = -wall.side * wall.servo_gain * (wall.normal_force - wall.target_force) / wall.stiffness;
      else
        step_move = wall.side * wall.max_speed * dt;  // not touching: approach the specimen
      double speed = step_move / dt;
      if (wall.max_speed > 0.0) speed = std::clamp(speed, -wall.max_speed, wall.max_speed);
      wall.velocity = speed;
    }
    // Work done on the spheres: the wall pushes them with −force.
    const double dw = -wall.force[wall.axis] * wall.velocity * dt;
    wall.work += dw;
    if (p_.track_energy) energy_.boundary_work += dw;
    wall.position += wall.velocity * dt;
  }
}

namespace {
template <class M>
std::size_t bytes(const M& m) {
  return static_cast<std::size_t>(m.size()) * sizeof(typename M::Scalar);
}
template <class T>
std::size_t bytes(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}
}  // namespace

std::size_t Engine::memory_bytes() const {
  std::size_t b = bytes(s_.id) + bytes(s_.radius) + bytes(s_.mass) + bytes(s_.inertia) + bytes(s_.position) +
                  bytes(s_.velocity) + bytes(s_.angular_velocity) + bytes(s_.orientation) + bytes(s_.rotation) +
                  bytes(s_.reference_position) + bytes(s_.force) + bytes(s_.torque) + bytes(s_.external_force) +
                  bytes(s_.external_torque) + bytes(s_.driven) + bytes(built_at_);
  b += bytes(pairs_.pair) + bytes(pairs_.shear_force) + bytes(pairs_.moment) + bytes(pairs_.normal) + bytes(pairs_.touching);
  b += bytes(wall_pairs_.pair) + bytes(wall_pairs_.shear_force) + bytes(wall_pairs_.touching);
  for (const auto& f : thread_force_) b += bytes(f);
  for (const auto& t : thread_torque_) b += bytes(t);
  return b;
}

std::size_t Engine::touching_pairs() const {
  return static_cast<std::size_t>(std::count(pairs_.touching.begin(), pairs_.touching.end(), 1));
}

std::vector<int> Engine::contacts_per_sphere() const {
  std::vector<int> c(s_.size(), 0);
  for (std::size_t k = 0; k < pairs_.size(); ++k)
    if (pairs_.touching[k]) {
      ++c[static_cast<std::size_t>(pairs_.pair[k].a)];
      ++c[static_cast<std::size_t>(pairs_.pair[k].b)];
    }
  return c;
}

double Engine::unbalanced_force_ratio() const {
  double contact_sum = 0.0;
  std::size_t contacts = 0;
  for_each_contact(
      [&](Eigen::Index k, const ContactGeometry& g, const ContactPhysics& ph) {
        contact_sum += (ph.kn * g.overlap * g.normal + pairs_.shear_force.col(k)).norm();
        ++contacts;
      },
      [&](Eigen::Index, const ContactGeometry& g, const ContactPhysics& ph) {
        contact_sum += ph.kn * g.overlap;
        ++contacts;
      });
  if (contacts == 0 || contact_sum == 0.0) return 0.0;
  // Every force that moves a sphere: contacts, gravity and the external loads (a membrane's
  // pressure balances the contacts of the surface grains).
  Vec3Array net = s_.force + s_.external_force;
  for (Eigen::Index i = 0; i < net.cols(); ++i) net.col(i) += s_.mass[i] * p_.gravity;
  const double mean_net = net.colwise().norm().sum() / static_cast<double>(net.cols());
  return mean_net / (contact_sum / static_cast<double>(contacts));
}

}  // namespace gh::dem
