#include "dem/engine.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "core/ordered_sum.hpp"
#include "dem/engine_step.hpp"
#include "dem/material_config.hpp"

namespace gh::dem {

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
  const auto n = static_cast<Eigen::Index>(s_.size());
  e.kinetic_translational = 0.5 * ordered_sum(n, [&](Eigen::Index i) { return s_.mass[i] * s_.velocity.col(i).squaredNorm(); });
  e.kinetic_rotational = 0.5 * ordered_sum(n, [&](Eigen::Index i) { return s_.inertia[i] * s_.angular_velocity.col(i).squaredNorm(); });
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

void Engine::book_step_energy(const EnergyTally& t) {
  energy_.kinetic_translational = t.kinetic_t.value();
  energy_.kinetic_rotational = t.kinetic_r.value();
  energy_.elastic_normal = t.elastic_normal.value();
  energy_.elastic_shear = t.elastic_shear.value();
  energy_.elastic_rolling = t.elastic_rolling.value();
  energy_.friction_dissipation += t.friction.value();
  energy_.rolling_dissipation += t.rolling.value();
  energy_.damping_dissipation += t.damping.value();
  energy_.opening_loss += t.opening.value();
  energy_.gravity_work += t.gravity.value();
  energy_.boundary_work += t.driven.value();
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
  index_pairs();
  built_at_ = s_.position;
  rebuild_wall_pairs();
  max_move2_ = 0.0;
  grown_since_build_ = 0;
  ++rebuilds_;
}

void Engine::rebuild_wall_pairs() {
  wall_pairs_ = with_history(find_wall_pairs(built_at_, s_.radius, walls_, p_.skin), wall_pairs_);
  index_wall_pairs();
  wall_built_at_.resize(walls_.size());
  for (std::size_t w = 0; w < walls_.size(); ++w) wall_built_at_[w] = walls_[w].position;
}

void Engine::refresh_neighbours(const std::vector<std::int32_t>& moved) {
  for (const std::int32_t i : moved) built_at_.col(i) = s_.position.col(i);
  // Every pair of a moved sphere is checked anew at built_at_, which restores the invariant for
  // it; pairs already listed (with their history) stay, even if now farther apart.
  if (auto list = merged_with_new(pairs_.pair, find_sphere_pairs_of(built_at_, s_.radius, p_.skin, moved))) {
    pairs_ = with_history(std::move(*list), pairs_);
    index_pairs();
    ++grown_since_build_;
  }
  std::vector<SphereWallPair> near_walls;
  for (std::size_t w = 0; w < walls_.size(); ++w)
    for (const std::int32_t i : moved)
      if (wall_gap(walls_[w], wall_built_at_[w], built_at_.col(i), s_.radius[i]) < p_.skin)
        near_walls.push_back({i, static_cast<std::int32_t>(w)});
  std::sort(near_walls.begin(), near_walls.end());
  if (auto list = merged_with_new(wall_pairs_.pair, std::move(near_walls))) {
    wall_pairs_ = with_history(std::move(*list), wall_pairs_);
    index_wall_pairs();
  }
  ++refreshes_;
}

namespace {
// Counting sort, stable: entries[start[r] .. start[r+1]) are the indices k < count, rising, with
// bucket[k] = r (r < buckets).
void index_by(std::size_t buckets, const std::vector<std::uint32_t>& bucket, std::vector<std::size_t>& start,
              std::vector<std::uint32_t>& entries) {
  start.assign(buckets + 1, 0);
  for (const std::uint32_t r : bucket) ++start[r + 1];
  for (std::size_t r = 0; r < buckets; ++r) start[r + 1] += start[r];
  entries.resize(bucket.size());
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  for (std::size_t k = 0; k < bucket.size(); ++k) entries[fill[bucket[k]]++] = static_cast<std::uint32_t>(k);
}

// The range that holds sphere i.
std::uint32_t range_of(const std::vector<std::int32_t>& sphere_start, std::int32_t i) {
  return static_cast<std::uint32_t>(std::upper_bound(sphere_start.begin(), sphere_start.end(), i) - sphere_start.begin() - 1);
}
}  // namespace

void Engine::index_pairs() {
  // Ranges of about equal work: a sphere weighs its candidate pairs as a plus two for its
  // integration and walls (weighing it one, the second of two threads was the busier by up to
  // 12 % on the 10k bench; two, within ±4 % either way, timed per thread).
  const std::size_t n = s_.size(), np = pairs_.size();
  if (np > std::numeric_limits<std::uint32_t>::max()) throw std::length_error("Engine: more than 2^32 contacts in one process");
  const std::size_t ranges = static_cast<std::size_t>(std::max(1, threads_));
  ThreadRanges& r = ranges_;
  r.sphere.assign(ranges + 1, static_cast<std::int32_t>(n));
  r.pair.assign(ranges + 1, np);
  r.sphere[0] = 0, r.pair[0] = 0;
  std::size_t k = 0, t = 1;
  for (std::size_t i = 0; i < n && t < ranges; ++i) {
    while (t < ranges && 2 * i + k >= (2 * n + np) * t / ranges) r.sphere[t] = static_cast<std::int32_t>(i), r.pair[t] = k, ++t;
    while (k < np && static_cast<std::size_t>(pairs_.pair[k].a) == i) ++k;
  }
  r.cross.clear();
  r.cross_out.assign(ranges + 1, 0);
  std::vector<std::uint32_t> range_of_b;
  for (std::size_t ra = 0; ra < ranges; ++ra) {
    r.cross_out[ra] = r.cross.size();
    for (std::size_t q = r.pair[ra]; q < r.pair[ra + 1]; ++q) {
      if (pairs_.pair[q].b < r.sphere[ra + 1]) continue;  // b > a: in a's range or a higher one
      r.cross.push_back(static_cast<std::uint32_t>(q));
      range_of_b.push_back(range_of(r.sphere, pairs_.pair[q].b));
    }
  }
  r.cross_out[ranges] = r.cross.size();
  index_by(ranges, range_of_b, r.in_start, r.in);  // each range's incoming cross pairs in list order
  cross_load_.resize(9, static_cast<Eigen::Index>(r.cross.size()));
  index_wall_ranges();
}

void Engine::index_wall_ranges() {
  // Each range's sphere–wall pairs in list order (by wall, then sphere: each sphere's in wall order).
  ThreadRanges& r = ranges_;
  std::vector<std::uint32_t> range_of_sphere(wall_pairs_.size());
  for (std::size_t k = 0; k < wall_pairs_.size(); ++k) range_of_sphere[k] = range_of(r.sphere, wall_pairs_.pair[k].sphere);
  index_by(r.sphere.size() - 1, range_of_sphere, r.wall_start, r.wall);
}

void Engine::index_wall_pairs() {
  if (wall_pairs_.size() > std::numeric_limits<std::uint32_t>::max())
    throw std::length_error("Engine: more than 2^32 wall contacts in one process");
  if (!ranges_.sphere.empty()) index_wall_ranges();  // else index_pairs, which comes next, does it
  wall_load_.setZero(10, static_cast<Eigen::Index>(wall_pairs_.size()));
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

// The spring law's steps are compiled in engine_twist_spring.cpp (engine_step.hpp says why).
extern template void Engine::step_impl<true, LawOptions<Twist::spring>>(bool);
extern template void Engine::step_impl<false, LawOptions<Twist::spring>>(bool);

void Engine::step() { step_with(true); }

void Engine::step_motion() { step_with(false); }

void Engine::step_with(bool finish) {
  // The law's compile-time options and the bookkeeping, chosen once per step (contact_law.hpp).
  auto run = [this, finish]<bool TrackEnergy>() {
    switch (twist_of(mat_)) {
      case Twist::shared: return step_impl<TrackEnergy, LawOptions<Twist::shared>>(finish);
      case Twist::none: return step_impl<TrackEnergy, LawOptions<Twist::none>>(finish);
      case Twist::spring: return step_impl<TrackEnergy, LawOptions<Twist::spring>>(finish);
    }
  };
  p_.track_energy ? run.template operator()<true>() : run.template operator()<false>();
}

std::vector<Engine::WallContactLoad> Engine::wall_contact_loads() const {
  std::vector<WallContactLoad> out;
  for (std::size_t k = 0; k < wall_pairs_.size(); ++k) {
    if (!wall_pairs_.touching[k]) continue;
    const auto load = wall_load_.col(static_cast<Eigen::Index>(k));
    out.push_back({wall_pairs_.pair[k].sphere, wall_pairs_.pair[k].wall, load.segment<3>(0), load.segment<3>(6), load[9]});
  }
  return out;
}

void Engine::keep_neighbours_valid() {
  double move2 = 0.0;
  for (Eigen::Index i = 0; i < s_.position.cols(); ++i) move2 = std::max(move2, (s_.position.col(i) - built_at_.col(i)).squaredNorm());
  max_move2_ = move2;
  update_neighbours();
}

void Engine::finish_domain_step() {
  update_walls();
  time_ += p_.dt;
  ++steps_;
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
  const ThreadRanges& r = ranges_;
  b += bytes(r.sphere) + bytes(r.pair) + bytes(r.cross) + bytes(r.cross_out) + bytes(r.in_start) + bytes(r.in) +
       bytes(r.wall_start) + bytes(r.wall) + bytes(cross_load_) + bytes(wall_load_);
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
  // Driven spheres are held by their driver: their net force is not out of balance.
  const auto driven = static_cast<std::size_t>(std::count(s_.driven.begin(), s_.driven.end(), std::uint8_t{1}));
  if (driven == s_.size()) return 0.0;
  double sum = 0.0;
  for (Eigen::Index i = 0; i < net.cols(); ++i)
    if (!s_.driven[static_cast<std::size_t>(i)]) sum += net.col(i).norm();
  return sum / static_cast<double>(s_.size() - driven) / (contact_sum / static_cast<double>(contacts));
}

}  // namespace gh::dem
