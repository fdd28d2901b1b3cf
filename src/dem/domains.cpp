#include "dem/domains.hpp"

#include <algorithm>
#include <stdexcept>
#include <type_traits>

namespace gh::dem {

// What a domain's engine takes from the run besides its spheres and walls.
struct DomainAccess {
  static void set_clock(Engine& e, double time, std::int64_t steps) {
    e.time_ = time;
    e.steps_ = steps;
  }
  static PairContacts& pairs(Engine& e) { return e.pairs_; }
  static WallContacts& wall_pairs(Engine& e) { return e.wall_pairs_; }
};

// A touching contact's history, by the two spheres' indices in the whole run (a < b), or by the
// sphere and the wall.
struct LocalDomains::PairHistory {
  std::int32_t a = 0, b = 0;
  Vec3 shear, moment, normal;
  bool operator<(const PairHistory& o) const { return a != o.a ? a < o.a : b < o.b; }
};
struct LocalDomains::WallHistory {
  std::int32_t sphere = 0, wall = 0;
  Vec3 shear;
  bool operator<(const WallHistory& o) const { return wall != o.wall ? wall < o.wall : sphere < o.sphere; }
};

namespace {

Spheres subset(const Spheres& s, const std::vector<std::int32_t>& which) {
  Spheres out;
  const auto n = static_cast<Eigen::Index>(which.size());
  auto cols = [&](const auto& m) {
    std::remove_cvref_t<decltype(m)> r(m.rows(), n);
    for (Eigen::Index k = 0; k < n; ++k) r.col(k) = m.col(which[static_cast<std::size_t>(k)]);
    return r;
  };
  auto rows = [&](const Eigen::VectorXd& v) {
    Eigen::VectorXd r(n);
    for (Eigen::Index k = 0; k < n; ++k) r[k] = v[which[static_cast<std::size_t>(k)]];
    return r;
  };
  for (const std::int32_t i : which) {
    out.id.push_back(s.id[static_cast<std::size_t>(i)]);
    out.driven.push_back(s.driven[static_cast<std::size_t>(i)]);
  }
  out.radius = rows(s.radius);
  out.mass = rows(s.mass);
  out.inertia = rows(s.inertia);
  out.position = cols(s.position);
  out.velocity = cols(s.velocity);
  out.angular_velocity = cols(s.angular_velocity);
  out.orientation = cols(s.orientation);
  out.rotation = cols(s.rotation);
  out.reference_position = cols(s.reference_position);
  out.force = cols(s.force);
  out.torque = cols(s.torque);
  out.external_force = cols(s.external_force);
  out.external_torque = cols(s.external_torque);
  return out;
}

// The state a step changes, from sphere i of `from` to sphere j of `to`.
void copy_motion(const Spheres& from, Eigen::Index i, Spheres& to, Eigen::Index j) {
  to.position.col(j) = from.position.col(i);
  to.velocity.col(j) = from.velocity.col(i);
  to.angular_velocity.col(j) = from.angular_velocity.col(i);
  to.orientation.col(j) = from.orientation.col(i);
  to.rotation.col(j) = from.rotation.col(i);
  to.force.col(j) = from.force.col(i);
  to.torque.col(j) = from.torque.col(i);
}

}  // namespace

LocalDomains::LocalDomains(const Engine& whole, int domains)
    : material_(whole.material()), params_(whole.params()), time_(whole.time()), steps_(whole.step_count()) {
  if (params_.track_energy) throw std::invalid_argument("LocalDomains: energy tracking is not supported");
  if (domains < 1) throw std::invalid_argument("LocalDomains: at least one domain");
  engines_.reserve(static_cast<std::size_t>(domains));
  decomposition_.bricks.resize(static_cast<std::size_t>(domains));
  std::vector<PairHistory> pairs;
  const PairContacts& pc = whole.pair_contacts();
  for (std::size_t k = 0; k < pc.size(); ++k)
    if (pc.touching[k]) {
      const auto ck = static_cast<Eigen::Index>(k);
      pairs.push_back({pc.pair[k].a, pc.pair[k].b, pc.shear_force.col(ck), pc.moment.col(ck), pc.normal.col(ck)});
    }
  std::vector<WallHistory> walls;
  const WallContacts& wc = whole.wall_contacts();
  for (std::size_t k = 0; k < wc.size(); ++k)
    if (wc.touching[k]) walls.push_back({wc.pair[k].sphere, wc.pair[k].wall, wc.shear_force.col(static_cast<Eigen::Index>(k))});
  walls_at_build_ = whole.walls();
  build(whole.spheres(), std::move(pairs), std::move(walls));
}

void LocalDomains::build(const Spheres& all, std::vector<PairHistory> pairs, std::vector<WallHistory> walls_history) {
  std::sort(pairs.begin(), pairs.end());
  std::sort(walls_history.begin(), walls_history.end());
  const int nd = static_cast<int>(decomposition_.bricks.size());
  const auto n = static_cast<Eigen::Index>(all.size());
  // Every candidate of a brick's sphere lies within 2·R_max + skin of the brick.
  const double range = 2.0 * all.radius.maxCoeff() + params_.skin;
  Box box;
  box.lo = all.position.rowwise().minCoeff().array() - range;
  box.hi = all.position.rowwise().maxCoeff().array() + range;
  decomposition_ = bisect(all.position, Eigen::VectorXd::Ones(n), box, nd, range);

  owner_.assign(static_cast<std::size_t>(n), 0);
  owner_local_.assign(static_cast<std::size_t>(n), 0);
  for (Eigen::Index i = 0; i < n; ++i) owner_[static_cast<std::size_t>(i)] = decomposition_.owner_of(all.position.col(i));
  engines_.clear();
  global_.assign(static_cast<std::size_t>(nd), {});
  own_.assign(static_cast<std::size_t>(nd), {});
  for (int d = 0; d < nd; ++d) {
    // Its own spheres and its ghosts, in the whole run's order.
    std::vector<std::int32_t>& members = global_[static_cast<std::size_t>(d)];
    const std::vector<std::int32_t> ghosts = ghosts_of(decomposition_, d, all.position, range);
    for (Eigen::Index i = 0; i < n; ++i)
      if (owner_[static_cast<std::size_t>(i)] == d) members.push_back(static_cast<std::int32_t>(i));
    const std::size_t owned = members.size();
    members.insert(members.end(), ghosts.begin(), ghosts.end());
    std::inplace_merge(members.begin(), members.begin() + static_cast<std::ptrdiff_t>(owned), members.end());
    std::vector<std::uint8_t>& own = own_[static_cast<std::size_t>(d)];
    own.resize(members.size());
    for (std::size_t l = 0; l < members.size(); ++l) {
      own[l] = owner_[static_cast<std::size_t>(members[l])] == d;
      if (own[l]) owner_local_[static_cast<std::size_t>(members[l])] = static_cast<std::int32_t>(l);
    }
    if (members.empty()) throw std::runtime_error("LocalDomains: a domain without spheres");
    Engine& e = engines_.emplace_back(subset(all, members), material_, walls_at_build_, params_);
    DomainAccess::set_clock(e, time_, steps_);
    for (std::size_t w = 0; w < walls_at_build_.size(); ++w) e.walls()[w].work = walls_at_build_[w].work;  // the constructor zeroes it
    // The histories of its candidate pairs, found by the two spheres' indices in the run.
    PairContacts& pc = DomainAccess::pairs(e);
    for (std::size_t k = 0; k < pc.size(); ++k) {
      const PairHistory key{members[static_cast<std::size_t>(pc.pair[k].a)], members[static_cast<std::size_t>(pc.pair[k].b)], {}, {}, {}};
      const auto it = std::lower_bound(pairs.begin(), pairs.end(), key);
      if (it == pairs.end() || it->a != key.a || it->b != key.b) continue;
      const auto ck = static_cast<Eigen::Index>(k);
      pc.shear_force.col(ck) = it->shear;
      pc.moment.col(ck) = it->moment;
      pc.normal.col(ck) = it->normal;
      pc.touching[k] = 1;
    }
    WallContacts& wc = DomainAccess::wall_pairs(e);
    for (std::size_t k = 0; k < wc.size(); ++k) {
      const WallHistory key{members[static_cast<std::size_t>(wc.pair[k].sphere)], wc.pair[k].wall, {}};
      const auto it = std::lower_bound(walls_history.begin(), walls_history.end(), key);
      if (it == walls_history.end() || it->sphere != key.sphere || it->wall != key.wall) continue;
      wc.shear_force.col(static_cast<Eigen::Index>(k)) = it->shear;
      wc.touching[k] = 1;
    }
  }
  built_at_ = all.position;
}

void LocalDomains::step() {
  for (Engine& e : engines_) e.step_motion();
  // The walls' loads from the domains' own spheres, each wall's contacts in sphere order (as
  // Engine::finish_step adds them).
  struct Load {
    std::int32_t wall, sphere;
    Engine::WallContactLoad load;
  };
  std::vector<Load> loads;
  for (std::size_t d = 0; d < engines_.size(); ++d)
    for (const Engine::WallContactLoad& c : engines_[d].wall_contact_loads())
      if (own_[d][static_cast<std::size_t>(c.sphere)]) loads.push_back({c.wall, global_[d][static_cast<std::size_t>(c.sphere)], c});
  std::sort(loads.begin(), loads.end(), [](const Load& p, const Load& q) {
    return p.wall != q.wall ? p.wall < q.wall : p.sphere < q.sphere;
  });
  const std::size_t nw = engines_.front().walls().size();
  std::vector<Vec3> force(nw, Vec3::Zero()), moment(nw, Vec3::Zero());
  std::vector<double> stiffness(nw, 0.0);
  for (const Load& l : loads) {
    const auto w = static_cast<std::size_t>(l.wall);
    force[w] -= l.load.force;
    moment[w] -= l.load.moment;
    stiffness[w] += l.load.stiffness;
  }
  for (Engine& e : engines_) {
    for (std::size_t w = 0; w < nw; ++w) {
      Wall& wall = e.walls()[w];
      wall.force.setZero();
      wall.moment.setZero();
      wall.stiffness = 0.0;
      wall.force += force[w];
      wall.moment += moment[w];
      wall.stiffness += stiffness[w];
      wall.normal_force = -wall.side * wall.force[wall.axis];
    }
    e.finish_domain_step();
  }
  // The ghosts take their owners' new state.
  for (std::size_t d = 0; d < engines_.size(); ++d) {
    Spheres& s = engines_[d].spheres_mutable();
    for (std::size_t l = 0; l < global_[d].size(); ++l) {
      if (own_[d][l]) continue;
      const auto g = static_cast<std::size_t>(global_[d][l]);
      copy_motion(engines_[static_cast<std::size_t>(owner_[g])].spheres(), owner_local_[g], s, static_cast<Eigen::Index>(l));
    }
  }
  // The lists hold every pair that can touch while no sphere and no wall has moved half the skin.
  const double half = 0.5 * params_.skin;
  bool stale = false;
  for (std::size_t d = 0; d < engines_.size() && !stale; ++d) {
    const Spheres& s = engines_[d].spheres();
    for (std::size_t l = 0; l < global_[d].size() && !stale; ++l)
      stale = own_[d][l] && (s.position.col(static_cast<Eigen::Index>(l)) - built_at_.col(global_[d][l])).squaredNorm() > half * half;
  }
  for (std::size_t w = 0; w < walls_at_build_.size() && !stale; ++w)
    stale = std::abs(walls()[w].position - walls_at_build_[w].position) > half;
  if (stale) redistribute();
}

Spheres LocalDomains::spheres() const {
  const std::size_t n = owner_.size();
  Spheres all;
  all.id.resize(n);
  all.driven.resize(n);
  const Spheres& first = engines_.front().spheres();
  auto shape = [&](auto& m, const auto& like) { m.resize(like.rows(), static_cast<Eigen::Index>(n)); };
  all.radius.resize(static_cast<Eigen::Index>(n));
  all.mass.resize(static_cast<Eigen::Index>(n));
  all.inertia.resize(static_cast<Eigen::Index>(n));
  shape(all.position, first.position);
  shape(all.velocity, first.velocity);
  shape(all.angular_velocity, first.angular_velocity);
  shape(all.orientation, first.orientation);
  shape(all.rotation, first.rotation);
  shape(all.reference_position, first.reference_position);
  shape(all.force, first.force);
  shape(all.torque, first.torque);
  shape(all.external_force, first.external_force);
  shape(all.external_torque, first.external_torque);
  for (std::size_t g = 0; g < n; ++g) {
    const Spheres& s = engines_[static_cast<std::size_t>(owner_[g])].spheres();
    const Eigen::Index l = owner_local_[g];
    const auto j = static_cast<Eigen::Index>(g);
    all.id[g] = s.id[static_cast<std::size_t>(l)];
    all.driven[g] = s.driven[static_cast<std::size_t>(l)];
    all.radius[j] = s.radius[l];
    all.mass[j] = s.mass[l];
    all.inertia[j] = s.inertia[l];
    copy_motion(s, l, all, j);
    all.reference_position.col(j) = s.reference_position.col(l);
    all.external_force.col(j) = s.external_force.col(l);
    all.external_torque.col(j) = s.external_torque.col(l);
  }
  return all;
}

void LocalDomains::redistribute() {
  // Gathered: the state and every touching contact's history (a pair across two domains is in
  // both, the same bits; a contact is kept by the domains that own one of its spheres).
  std::vector<PairHistory> pairs;
  std::vector<WallHistory> wall_histories;
  for (std::size_t d = 0; d < engines_.size(); ++d) {
    const PairContacts& pc = engines_[d].pair_contacts();
    const std::vector<std::int32_t>& g = global_[d];
    for (std::size_t k = 0; k < pc.size(); ++k) {
      const auto a = static_cast<std::size_t>(pc.pair[k].a), b = static_cast<std::size_t>(pc.pair[k].b);
      if (!pc.touching[k] || !(own_[d][a] || own_[d][b])) continue;
      const auto ck = static_cast<Eigen::Index>(k);
      pairs.push_back({g[a], g[b], pc.shear_force.col(ck), pc.moment.col(ck), pc.normal.col(ck)});
    }
    const WallContacts& wc = engines_[d].wall_contacts();
    for (std::size_t k = 0; k < wc.size(); ++k) {
      const auto i = static_cast<std::size_t>(wc.pair[k].sphere);
      if (wc.touching[k] && own_[d][i]) wall_histories.push_back({g[i], wc.pair[k].wall, wc.shear_force.col(static_cast<Eigen::Index>(k))});
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end(), [](const PairHistory& p, const PairHistory& q) { return p.a == q.a && p.b == q.b; }),
              pairs.end());
  walls_at_build_ = walls();
  time_ = time();
  steps_ = step_count();
  ++redistributions_;
  build(spheres(), std::move(pairs), std::move(wall_histories));
}

std::size_t LocalDomains::ghosts() const {
  std::size_t g = 0;
  for (const auto& own : own_) g += static_cast<std::size_t>(std::count(own.begin(), own.end(), std::uint8_t{0}));
  return g;
}

}  // namespace gh::dem
