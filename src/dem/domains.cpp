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

namespace domain {

void follow(Engine& e, const std::vector<Wall>& walls, double time, std::int64_t steps, const Energy& energy) {
  e.walls() = walls;
  DomainAccess::set_clock(e, time, steps);
  e.set_energy(energy);
}

void book_step_energy(std::vector<Part>& parts) {
  EnergyTally total;
  for (const Part& p : parts) total += p.engine.step_tally();
  for (Part& p : parts) p.engine.book_step_energy(total);
}

namespace {
bool pair_before(const Histories::Pair& p, const Histories::Pair& q) { return p.a != q.a ? p.a < q.a : p.b < q.b; }
bool wall_before(const Histories::WallPair& p, const Histories::WallPair& q) {
  return p.wall != q.wall ? p.wall < q.wall : p.sphere < q.sphere;
}
}  // namespace

void Histories::add(const Histories& o) {
  pairs.insert(pairs.end(), o.pairs.begin(), o.pairs.end());
  walls.insert(walls.end(), o.walls.begin(), o.walls.end());
}

void Histories::sort_unique() {
  std::sort(pairs.begin(), pairs.end(), pair_before);
  pairs.erase(std::unique(pairs.begin(), pairs.end(), [](const Pair& p, const Pair& q) { return p.a == q.a && p.b == q.b; }),
              pairs.end());
  std::sort(walls.begin(), walls.end(), wall_before);
}

double interaction_range(const Spheres& all, double skin) { return 2.0 * all.radius.maxCoeff() + skin; }

double ghost_margin(const Spheres& all, double skin) { return std::max(skin, all.radius.minCoeff()); }

Eigen::VectorXd contact_weights(std::size_t spheres, const Histories& h) {
  Eigen::VectorXd weight = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(spheres));
  for (const Histories::Pair& c : h.pairs) weight[c.a] += 1.0, weight[c.b] += 1.0;
  for (const Histories::WallPair& c : h.walls) weight[c.sphere] += 1.0;
  return weight;
}

Decomposition decompose(const Spheres& all, int domains, double range, const Eigen::VectorXd& weight) {
  Box box;
  box.lo = all.position.rowwise().minCoeff().array() - range;
  box.hi = all.position.rowwise().maxCoeff().array() + range;
  return bisect(all.position, weight, box, domains, range);
}

Decomposition decompose(const Spheres& all, int domains, double range, const Histories& h) {
  return decompose(all, domains, range, contact_weights(all.size(), h));
}

Part make_part(const Spheres& all, const Decomposition& dec, int d, double ghost_range, const Histories& h,
               const std::vector<Wall>& walls, double time, std::int64_t steps, const Energy& energy,
               const Material& m, const EngineParams& p) {
  // Its own spheres and its ghosts, in the whole run's order.
  std::vector<std::int32_t> members;
  for (Eigen::Index i = 0; i < all.position.cols(); ++i)
    if (dec.owner_of(all.position.col(i)) == d) members.push_back(static_cast<std::int32_t>(i));
  const std::size_t owned = members.size();
  if (owned == 0) throw std::runtime_error("domain decomposition: a domain without spheres (fewer ranks)");
  const std::vector<std::int32_t> ghosts = ghosts_of(dec, d, all.position, ghost_range);
  members.insert(members.end(), ghosts.begin(), ghosts.end());
  std::inplace_merge(members.begin(), members.begin() + static_cast<std::ptrdiff_t>(owned), members.end());
  std::vector<std::uint8_t> own(members.size());
  for (std::size_t l = 0; l < members.size(); ++l) own[l] = dec.owner_of(all.position.col(members[l])) == d;

  Engine e(subset(all, members), m, walls, p);
  DomainAccess::set_clock(e, time, steps);
  for (std::size_t w = 0; w < walls.size(); ++w) e.walls()[w].work = walls[w].work;  // the constructor zeroes it
  e.set_energy(energy);  // the constructor starts its own
  e.set_counted(own);
  // The histories of its candidates, found by the two spheres' whole-run indices.
  PairContacts& pc = DomainAccess::pairs(e);
  for (std::size_t k = 0; k < pc.size(); ++k) {
    Histories::Pair key;
    key.a = members[static_cast<std::size_t>(pc.pair[k].a)];
    key.b = members[static_cast<std::size_t>(pc.pair[k].b)];
    const auto it = std::lower_bound(h.pairs.begin(), h.pairs.end(), key, pair_before);
    if (it == h.pairs.end() || it->a != key.a || it->b != key.b) continue;
    const auto ck = static_cast<Eigen::Index>(k);
    pc.shear_force.col(ck) = it->shear;
    pc.moment.col(ck) = it->moment;
    pc.normal.col(ck) = it->normal;
    pc.touching[k] = 1;
  }
  WallContacts& wc = DomainAccess::wall_pairs(e);
  for (std::size_t k = 0; k < wc.size(); ++k) {
    Histories::WallPair key;
    key.sphere = members[static_cast<std::size_t>(wc.pair[k].sphere)];
    key.wall = wc.pair[k].wall;
    const auto it = std::lower_bound(h.walls.begin(), h.walls.end(), key, wall_before);
    if (it == h.walls.end() || it->sphere != key.sphere || it->wall != key.wall) continue;
    wc.shear_force.col(static_cast<Eigen::Index>(k)) = it->shear;
    wc.touching[k] = 1;
  }
  return Part{std::move(e), std::move(members), std::move(own)};
}

Histories histories_of(const Part& part) {
  Histories h;
  const PairContacts& pc = part.engine.pair_contacts();
  for (std::size_t k = 0; k < pc.size(); ++k) {
    const auto a = static_cast<std::size_t>(pc.pair[k].a), b = static_cast<std::size_t>(pc.pair[k].b);
    if (!pc.touching[k] || !(part.own[a] || part.own[b])) continue;
    const auto ck = static_cast<Eigen::Index>(k);
    h.pairs.push_back({part.global[a], part.global[b], pc.shear_force.col(ck), pc.moment.col(ck), pc.normal.col(ck)});
  }
  const WallContacts& wc = part.engine.wall_contacts();
  for (std::size_t k = 0; k < wc.size(); ++k) {
    const auto i = static_cast<std::size_t>(wc.pair[k].sphere);
    if (wc.touching[k] && part.own[i])
      h.walls.push_back({part.global[i], wc.pair[k].wall, wc.shear_force.col(static_cast<Eigen::Index>(k))});
  }
  return h;
}

Histories histories_of(const Engine& whole) {
  Histories h;
  const PairContacts& pc = whole.pair_contacts();
  for (std::size_t k = 0; k < pc.size(); ++k)
    if (pc.touching[k]) {
      const auto ck = static_cast<Eigen::Index>(k);
      h.pairs.push_back({pc.pair[k].a, pc.pair[k].b, pc.shear_force.col(ck), pc.moment.col(ck), pc.normal.col(ck)});
    }
  const WallContacts& wc = whole.wall_contacts();
  for (std::size_t k = 0; k < wc.size(); ++k)
    if (wc.touching[k]) h.walls.push_back({wc.pair[k].sphere, wc.pair[k].wall, wc.shear_force.col(static_cast<Eigen::Index>(k))});
  return h;
}

Engine whole_engine(const Spheres& all, const Histories& h, const std::vector<Wall>& walls, double time,
                    std::int64_t steps, const Energy& energy, const Material& m, const EngineParams& p) {
  const double range = interaction_range(all, p.skin);
  Engine e = std::move(make_part(all, decompose(all, 1, range, h), 0, range, h, walls, time, steps, energy, m, p).engine);
  e.set_counted({});  // every sphere is its own
  return e;
}

std::vector<WallLoad> own_wall_loads(const Part& part) {
  std::vector<WallLoad> out;
  for (const Engine::WallContactLoad& c : part.engine.wall_contact_loads())
    if (part.own[static_cast<std::size_t>(c.sphere)])
      out.push_back({c.wall, part.global[static_cast<std::size_t>(c.sphere)], c.force, c.moment, c.stiffness});
  return out;
}

void apply_wall_loads(std::vector<WallLoad> loads, Engine& e) {
  std::sort(loads.begin(), loads.end(),
            [](const WallLoad& p, const WallLoad& q) { return p.wall != q.wall ? p.wall < q.wall : p.sphere < q.sphere; });
  const std::size_t nw = e.walls().size();
  std::vector<Vec3> force(nw, Vec3::Zero()), moment(nw, Vec3::Zero());
  std::vector<double> stiffness(nw, 0.0);
  for (const WallLoad& l : loads) {
    const auto w = static_cast<std::size_t>(l.wall);
    force[w] -= l.force;
    moment[w] -= l.moment;
    stiffness[w] += l.stiffness;
  }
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
}

void copy_motion(const Spheres& from, Eigen::Index i, Spheres& to, Eigen::Index j) {
  to.position.col(j) = from.position.col(i);
  to.velocity.col(j) = from.velocity.col(i);
  to.angular_velocity.col(j) = from.angular_velocity.col(i);
  to.orientation.col(j) = from.orientation.col(i);
  to.rotation.col(j) = from.rotation.col(i);
  to.force.col(j) = from.force.col(i);
  to.torque.col(j) = from.torque.col(i);
}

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

bool ghosts_may_miss_partners(const Part& part, int d, const Decomposition& dec, const Vec3Array& built_at, double range,
                              double margin, const std::function<bool(int, std::size_t, std::int32_t)>& held_by) {
  const double half = 0.5 * margin;
  const Spheres& s = part.engine.spheres();
  for (std::size_t l = 0; l < part.global.size(); ++l) {
    if (!part.own[l]) continue;
    const auto x = s.position.col(static_cast<Eigen::Index>(l));
    const std::int32_t g = part.global[l];
    if ((x - built_at.col(g)).squaredNorm() <= half * half) continue;
    if (distance_to(dec.bricks[static_cast<std::size_t>(d)], x) > half) return true;
    for (int q = 0; q < dec.ranks(); ++q)
      if (q != d && distance_to(dec.bricks[static_cast<std::size_t>(q)], x) <= range + half && !held_by(q, l, g)) return true;
  }
  return false;
}

}  // namespace domain

LocalDomains::LocalDomains(const Engine& whole, int domains, double margin)
    : material_(whole.material()), params_(whole.params()), count_(domains),
      margin_(margin > 0 ? margin : domain::ghost_margin(whole.spheres(), whole.params().skin)) {
  if (domains < 1) throw std::invalid_argument("LocalDomains: at least one domain");
  build(whole.spheres(), domain::histories_of(whole), whole.walls(), whole.time(), whole.step_count(), whole.energy());
}

void LocalDomains::build(const Spheres& all, domain::Histories h, const std::vector<Wall>& walls, double time,
                         std::int64_t steps, const Energy& energy) {
  h.sort_unique();
  range_ = domain::interaction_range(all, params_.skin);
  decomposition_ = domain::decompose(all, count_, range_, h);
  parts_.clear();
  for (int d = 0; d < count_; ++d)
    parts_.push_back(domain::make_part(all, decomposition_, d, range_ + margin_, h, walls, time, steps, energy, material_, params_));
  owner_.assign(all.size(), 0);
  owner_local_.assign(all.size(), 0);
  for (std::size_t d = 0; d < parts_.size(); ++d)
    for (std::size_t l = 0; l < parts_[d].global.size(); ++l)
      if (parts_[d].own[l]) {
        owner_[static_cast<std::size_t>(parts_[d].global[l])] = static_cast<std::int32_t>(d);
        owner_local_[static_cast<std::size_t>(parts_[d].global[l])] = static_cast<std::int32_t>(l);
      }
  layout_ = all;
  built_at_ = all.position;
  steps_since_build_ = 0;
}

Engine LocalDomains::whole() const {
  domain::Histories h;
  for (const domain::Part& p : parts_) h.add(domain::histories_of(p));
  h.sort_unique();
  return domain::whole_engine(spheres(), h, walls(), time(), step_count(), energy(), material_, params_);
}

void LocalDomains::step() {
  for (domain::Part& p : parts_) p.engine.step_motion();
  if (params_.track_energy) domain::book_step_energy(parts_);
  std::vector<domain::WallLoad> loads;
  for (const domain::Part& p : parts_) {
    const auto own = domain::own_wall_loads(p);
    loads.insert(loads.end(), own.begin(), own.end());
  }
  for (domain::Part& p : parts_) {
    domain::apply_wall_loads(loads, p.engine);
    p.engine.finish_domain_step();
  }
  // The ghosts take their owners' new state.
  for (domain::Part& p : parts_) {
    Spheres& s = p.engine.spheres_mutable();
    for (std::size_t l = 0; l < p.global.size(); ++l) {
      if (p.own[l]) continue;
      const auto g = static_cast<std::size_t>(p.global[l]);
      domain::copy_motion(parts_[static_cast<std::size_t>(owner_[g])].engine.spheres(), owner_local_[g], s,
                          static_cast<Eigen::Index>(l));
    }
  }
  for (domain::Part& p : parts_) p.engine.keep_neighbours_valid();
  bool stale = rebuild_every_ > 0 && ++steps_since_build_ >= rebuild_every_;
  const auto held_by = [&](int q, std::size_t, std::int32_t g) {
    const auto& members = parts_[static_cast<std::size_t>(q)].global;
    return std::binary_search(members.begin(), members.end(), g);
  };
  for (std::size_t d = 0; d < parts_.size() && !stale; ++d)
    stale = domain::ghosts_may_miss_partners(parts_[d], static_cast<int>(d), decomposition_, built_at_, range_, margin_, held_by);
  if (!stale) return;
  // Gathered: the state and every touching contact's history, and the domains built anew.
  domain::Histories h;
  for (const domain::Part& p : parts_) h.add(domain::histories_of(p));
  const std::vector<Wall> walls_now = walls();
  const double t = time();
  const std::int64_t n = step_count();
  const Energy e = energy();
  ++redistributions_;
  build(spheres(), std::move(h), walls_now, t, n, e);
}

Spheres LocalDomains::spheres() const {
  // A step changes only the motion (radii, masses, loads, flags stay): each sphere's from its owner.
  Spheres out = layout_;
  for (std::size_t g = 0; g < owner_.size(); ++g)
    domain::copy_motion(parts_[static_cast<std::size_t>(owner_[g])].engine.spheres(), owner_local_[g], out,
                        static_cast<Eigen::Index>(g));
  return out;
}

std::size_t LocalDomains::ghosts() const {
  std::size_t g = 0;
  for (const domain::Part& p : parts_) g += static_cast<std::size_t>(std::count(p.own.begin(), p.own.end(), std::uint8_t{0}));
  return g;
}

}  // namespace gh::dem
