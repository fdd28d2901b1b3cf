#include "dem/checkpoint.hpp"

#include <type_traits>

#include <algorithm>
#include <string>

namespace gh::dem {

// A new field in one of these structs must be saved and loaded below (and kEngineStateVersion
// bumped), or a resumed run silently differs. The sizes make the compiler say so; update them
// once the field is handled. (Checked on 64-bit hosts, the only ones the project builds for.)
static_assert(sizeof(void*) != 8 || sizeof(Material) == 80, "Material changed: update dem/checkpoint.cpp");
static_assert(sizeof(void*) != 8 || sizeof(WallMaterial) == 32, "WallMaterial changed: update dem/checkpoint.cpp");
static_assert(sizeof(void*) != 8 || sizeof(Wall) == 160, "Wall changed: update dem/checkpoint.cpp");
static_assert(sizeof(void*) != 8 || sizeof(EngineParams) == 56, "EngineParams changed: update dem/checkpoint.cpp");
static_assert(sizeof(void*) != 8 || sizeof(Energy) == 96, "Energy changed: update dem/checkpoint.cpp");
static_assert(sizeof(void*) != 8 || sizeof(Spheres) == 256, "Spheres changed: update dem/checkpoint.cpp");
static_assert(sizeof(void*) != 8 || sizeof(PairContacts) == 96, "PairContacts changed: update dem/checkpoint.cpp");
static_assert(sizeof(void*) != 8 || sizeof(WallContacts) == 64, "WallContacts changed: update dem/checkpoint.cpp");
// Engine's step_tally_ and cross_load_ (one step's scratch), ranges_ (derived from the lists, as
// on construction) and counted_ (a domain's: checkpoints hold the whole run, which counts every
// sphere) are not saved.
static_assert(sizeof(void*) != 8 || sizeof(Engine) == 1376, "Engine changed: update dem/checkpoint.cpp");

namespace {

using I64 = std::int64_t;

// Each struct's stored members are listed once, in file order, for saving and loading alike: the
// list is called with Save (writes each member) or Load (reads it back into the member), so the two
// directions cannot drift apart. Members that need a check or a width conversion on the way in are
// handled next to the list.
// The law's two-valued options (enums) are stored as integers 0 and 1, checked on the way in.
struct Save {
  ArchiveWriter& w;
  template <class T>
  void operator()(const T& x) {
    if constexpr (std::is_enum_v<T>)
      w.put(static_cast<I64>(x));
    else
      w.put(x);
  }
};
struct Load {
  ArchiveReader& r;
  template <class T>
  void operator()(T& x) {
    if constexpr (std::is_enum_v<T>) {
      const std::size_t at = r.offset();
      const I64 v = r.get_int64();
      if (v != 0 && v != 1) r.fail(at, "law option " + std::to_string(v));
      x = static_cast<T>(v);
    } else {
      r.get(x);
    }
  }
};

// io(x) for each member, in this order.
template <class IO, class... T>
void each(IO& io, T&... x) {
  (io(x), ...);
}

template <class IO, class M>
void material_members(IO& io, M& m) {
  each(io, m.young, m.stiffness_ratio, m.friction_angle, m.rolling_stiffness, m.rolling_limit, m.density, m.twisting,
       m.twisting_stiffness, m.twisting_limit, m.rolling_limit_radius, m.kinematics);
}

template <class IO, class P>
void param_members(IO& io, P& p) {  // the thread counts follow, as 64-bit integers
  each(io, p.dt, p.damping, p.gravity, p.skin, p.track_energy, p.planar);
}

// After axis, side, position, velocity and control (checked on load).
template <class IO, class W>
void wall_members(IO& io, W& wall) {
  each(io, wall.material.young, wall.material.stiffness_ratio, wall.material.friction_angle, wall.material.stiffness, wall.target_force,
       wall.servo_gain, wall.max_speed, wall.force, wall.moment, wall.normal_force, wall.stiffness, wall.work);
}

template <class IO, class S>
void sphere_members(IO& io, S& s) {
  each(io, s.id, s.radius, s.mass, s.inertia, s.position, s.velocity, s.angular_velocity, s.orientation, s.rotation,
       s.reference_position, s.force, s.torque, s.external_force, s.external_torque, s.driven);
}

template <class IO, class E>
void energy_members(IO& io, E& e) {
  each(io, e.kinetic_translational, e.kinetic_rotational, e.elastic_normal, e.elastic_shear, e.elastic_rolling,
       e.friction_dissipation, e.rolling_dissipation, e.damping_dissipation, e.opening_loss, e.boundary_work,
       e.gravity_work, e.initial);
}

template <class IO, class C>
void pair_contact_members(IO& io, C& c) {
  each(io, c.pair, c.shear_force, c.moment, c.normal, c.touching);
}

template <class IO, class C>
void wall_contact_members(IO& io, C& c) {
  each(io, c.pair, c.shear_force, c.touching);
}

void put_wall(ArchiveWriter& w, const Wall& wall) {
  Save save{w};
  w.put(I64{wall.axis});
  w.put(I64{wall.side});
  each(save, wall.position, wall.velocity);
  w.put(static_cast<I64>(wall.control));
  wall_members(save, wall);
}
Wall get_wall(ArchiveReader& r) {
  Load load{r};
  const std::size_t at = r.offset();
  Wall wall;
  const I64 axis = r.get_int64(), side = r.get_int64();
  if (axis < 0 || axis > 2 || (side != 1 && side != -1))
    r.fail(at, "wall of axis " + std::to_string(axis) + " and side " + std::to_string(side));
  wall.axis = static_cast<int>(axis);
  wall.side = static_cast<int>(side);
  each(load, wall.position, wall.velocity);
  const I64 control = r.get_int64();
  if (control != static_cast<I64>(Wall::Control::Velocity) && control != static_cast<I64>(Wall::Control::Force))
    r.fail(at, "wall control " + std::to_string(control));
  wall.control = static_cast<Wall::Control>(control);
  wall_members(load, wall);
  return wall;
}

// Size checks after a section is read: `at` is the section's start, for the message.
void expect_size(ArchiveReader& r, std::size_t at, const char* what, Eigen::Index found, Eigen::Index expected) {
  if (found != expected)
    r.fail(at, std::string(what) + " holds " + std::to_string(found) + " entries, expected " + std::to_string(expected));
}

}  // namespace

struct CheckpointAccess {
  // The engine's own counters and its neighbour lists' build state (private members).
  template <class IO, class En>
  static void counter_members(IO& io, En& e) {
    each(io, e.time_, e.steps_, e.rebuilds_, e.refreshes_);
  }
  template <class IO, class En>
  static void neighbour_build_members(IO& io, En& e) {
    each(io, e.built_at_, e.wall_built_at_, e.max_move2_, e.grown_since_build_);
  }

  static void save(const Engine& e, ArchiveWriter& w) {
    Save save{w};
    w.put_tag("dem-engine");
    w.put(kEngineStateVersion);

    w.put_tag("dem-params");
    param_members(save, e.p_);
    w.put(I64{e.p_.threads});
    w.put(I64{e.threads_});  // the resolved count: what bitwise identity depends on
    material_members(save, e.mat_);

    w.put_tag("dem-spheres");
    sphere_members(save, e.s_);

    w.put_tag("dem-walls");
    w.put(static_cast<std::uint64_t>(e.walls_.size()));
    for (const Wall& wall : e.walls_) put_wall(w, wall);

    w.put_tag("dem-counters");
    counter_members(save, e);
    energy_members(save, e.energy_);

    w.put_tag("dem-pair-contacts");
    pair_contact_members(save, e.pairs_);

    w.put_tag("dem-wall-contacts");
    wall_contact_members(save, e.wall_pairs_);

    w.put_tag("dem-neighbour-build");
    neighbour_build_members(save, e);
    w.put_tag("dem-engine-end");
  }

  static Engine load(ArchiveReader& r, int threads) {
    Engine e;
    Load load{r};
    std::size_t at = r.offset();
    r.expect_tag("dem-engine");
    const I64 version = r.get_int64();
    if (version != kEngineStateVersion)
      r.fail(at, "engine state of layout version " + std::to_string(version) + ", this build reads version " +
                     std::to_string(kEngineStateVersion));

    at = r.offset();
    r.expect_tag("dem-params");
    param_members(load, e.p_);
    const I64 requested = r.get_int64(), resolved = r.get_int64();
    // A thread count beyond any machine's is corruption, not a choice.
    if (requested < 0 || requested > 65536 || resolved < 1 || resolved > 65536)
      r.fail(at, "thread counts " + std::to_string(requested) + ", " + std::to_string(resolved));
    e.p_.threads = static_cast<int>(requested);
    e.threads_ = static_cast<int>(resolved);
    if (threads > 0) e.p_.threads = e.threads_ = threads;
    if (!(e.p_.dt > 0) || !(e.p_.skin > 0) || !(e.p_.damping >= 0 && e.p_.damping < 1))
      r.fail(at, "time step, skin or damping out of range");
    material_members(load, e.mat_);

    at = r.offset();
    Spheres& s = e.s_;
    r.expect_tag("dem-spheres");
    sphere_members(load, s);
    const Eigen::Index n = s.radius.size();
    if (n == 0) r.fail(at, "no spheres");
    expect_size(r, at, "id", static_cast<Eigen::Index>(s.id.size()), n);
    expect_size(r, at, "mass", s.mass.size(), n);
    expect_size(r, at, "inertia", s.inertia.size(), n);
    for (const auto* m : {&s.position, &s.velocity, &s.angular_velocity, &s.rotation, &s.reference_position, &s.force,
                          &s.torque, &s.external_force, &s.external_torque})
      expect_size(r, at, "a per-sphere 3-vector array", m->cols(), n);
    expect_size(r, at, "orientation", s.orientation.cols(), n);
    expect_size(r, at, "driven", static_cast<Eigen::Index>(s.driven.size()), n);

    r.expect_tag("dem-walls");
    const std::uint64_t nw = r.get_uint64();
    if (nw > r.remaining()) r.fail(r.offset(), "wall count " + std::to_string(nw) + " exceeds the bytes left");
    for (std::uint64_t k = 0; k < nw; ++k) e.walls_.push_back(get_wall(r));

    r.expect_tag("dem-counters");
    counter_members(load, e);
    energy_members(load, e.energy_);

    at = r.offset();
    r.expect_tag("dem-pair-contacts");
    PairContacts& pc = e.pairs_;
    pair_contact_members(load, pc);
    const auto np = static_cast<Eigen::Index>(pc.pair.size());
    expect_size(r, at, "shear_force", pc.shear_force.cols(), np);
    expect_size(r, at, "moment", pc.moment.cols(), np);
    expect_size(r, at, "normal", pc.normal.cols(), np);
    expect_size(r, at, "touching", static_cast<Eigen::Index>(pc.touching.size()), np);
    // The step indexes spheres by these without checks, and the next rebuild merges histories
    // assuming the list sorted.
    for (const SpherePair& p : pc.pair)
      if (p.a < 0 || p.a >= p.b || p.b >= n) r.fail(at, "pair (" + std::to_string(p.a) + ", " + std::to_string(p.b) + ") out of range");
    if (!std::is_sorted(pc.pair.begin(), pc.pair.end())) r.fail(at, "pairs out of order");

    at = r.offset();
    r.expect_tag("dem-wall-contacts");
    WallContacts& wc = e.wall_pairs_;
    wall_contact_members(load, wc);
    const auto nwp = static_cast<Eigen::Index>(wc.pair.size());
    expect_size(r, at, "shear_force", wc.shear_force.cols(), nwp);
    expect_size(r, at, "touching", static_cast<Eigen::Index>(wc.touching.size()), nwp);
    for (const SphereWallPair& p : wc.pair)
      if (p.sphere < 0 || p.sphere >= n || p.wall < 0 || static_cast<std::uint64_t>(p.wall) >= nw)
        r.fail(at, "sphere–wall pair (" + std::to_string(p.sphere) + ", " + std::to_string(p.wall) + ") out of range");
    if (!std::is_sorted(wc.pair.begin(), wc.pair.end())) r.fail(at, "sphere–wall pairs out of order");

    at = r.offset();
    r.expect_tag("dem-neighbour-build");
    neighbour_build_members(load, e);
    expect_size(r, at, "built_at", e.built_at_.cols(), n);
    expect_size(r, at, "wall_built_at", static_cast<Eigen::Index>(e.wall_built_at_.size()), static_cast<Eigen::Index>(nw));
    r.expect_tag("dem-engine-end");

    // Derived from the lists, as the constructor makes them: the threads' ranges and cross pairs.
    e.index_pairs();
    e.index_wall_pairs();
    return e;
  }
};

void save_engine(const Engine& engine, ArchiveWriter& out) { CheckpointAccess::save(engine, out); }

Engine load_engine(ArchiveReader& in, int threads) { return CheckpointAccess::load(in, threads); }

}  // namespace gh::dem
