#include "dem/checkpoint.hpp"

#include <algorithm>
#include <string>

namespace gh::dem {

// A new field in one of these structs must be saved and loaded below (and kEngineStateVersion
// bumped), or a resumed run silently differs. The sizes make the compiler say so; update them
// once the field is handled. (Checked on 64-bit hosts, the only ones the project builds for.)
static_assert(sizeof(void*) != 8 || sizeof(Material) == 56, "Material changed: update dem/checkpoint.cpp");
static_assert(sizeof(void*) != 8 || sizeof(WallMaterial) == 24, "WallMaterial changed: update dem/checkpoint.cpp");
static_assert(sizeof(void*) != 8 || sizeof(Wall) == 152, "Wall changed: update dem/checkpoint.cpp");
static_assert(sizeof(void*) != 8 || sizeof(EngineParams) == 56, "EngineParams changed: update dem/checkpoint.cpp");
static_assert(sizeof(void*) != 8 || sizeof(Energy) == 96, "Energy changed: update dem/checkpoint.cpp");
static_assert(sizeof(void*) != 8 || sizeof(Spheres) == 256, "Spheres changed: update dem/checkpoint.cpp");
static_assert(sizeof(void*) != 8 || sizeof(PairContacts) == 96, "PairContacts changed: update dem/checkpoint.cpp");
static_assert(sizeof(void*) != 8 || sizeof(WallContacts) == 64, "WallContacts changed: update dem/checkpoint.cpp");
static_assert(sizeof(void*) != 8 || sizeof(Engine) == 792, "Engine changed: update dem/checkpoint.cpp");

namespace {

using I64 = std::int64_t;

void put_material(ArchiveWriter& w, const Material& m) {
  w.put(m.young);
  w.put(m.stiffness_ratio);
  w.put(m.friction_angle);
  w.put(m.rolling_stiffness);
  w.put(m.rolling_limit);
  w.put(m.density);
  w.put(m.twisting);
}
Material get_material(ArchiveReader& r) {
  Material m;
  r.get(m.young);
  r.get(m.stiffness_ratio);
  r.get(m.friction_angle);
  r.get(m.rolling_stiffness);
  r.get(m.rolling_limit);
  r.get(m.density);
  r.get(m.twisting);
  return m;
}

void put_wall(ArchiveWriter& w, const Wall& wall) {
  w.put(I64{wall.axis});
  w.put(I64{wall.side});
  w.put(wall.position);
  w.put(wall.velocity);
  w.put(static_cast<I64>(wall.control));
  w.put(wall.material.young);
  w.put(wall.material.stiffness_ratio);
  w.put(wall.material.friction_angle);
  w.put(wall.target_force);
  w.put(wall.servo_gain);
  w.put(wall.max_speed);
  w.put(wall.force);
  w.put(wall.moment);
  w.put(wall.normal_force);
  w.put(wall.stiffness);
  w.put(wall.work);
}
Wall get_wall(ArchiveReader& r) {
  const std::size_t at = r.offset();
  Wall wall;
  const I64 axis = r.get_int64(), side = r.get_int64();
  if (axis < 0 || axis > 2 || (side != 1 && side != -1))
    r.fail(at, "wall of axis " + std::to_string(axis) + " and side " + std::to_string(side));
  wall.axis = static_cast<int>(axis);
  wall.side = static_cast<int>(side);
  r.get(wall.position);
  r.get(wall.velocity);
  const I64 control = r.get_int64();
  if (control != static_cast<I64>(Wall::Control::Velocity) && control != static_cast<I64>(Wall::Control::Force))
    r.fail(at, "wall control " + std::to_string(control));
  wall.control = static_cast<Wall::Control>(control);
  r.get(wall.material.young);
  r.get(wall.material.stiffness_ratio);
  r.get(wall.material.friction_angle);
  r.get(wall.target_force);
  r.get(wall.servo_gain);
  r.get(wall.max_speed);
  r.get(wall.force);
  r.get(wall.moment);
  r.get(wall.normal_force);
  r.get(wall.stiffness);
  r.get(wall.work);
  return wall;
}

void put_energy(ArchiveWriter& w, const Energy& e) {
  for (double v : {e.kinetic_translational, e.kinetic_rotational, e.elastic_normal, e.elastic_shear, e.elastic_rolling,
                   e.friction_dissipation, e.rolling_dissipation, e.damping_dissipation, e.opening_loss, e.boundary_work,
                   e.gravity_work, e.initial})
    w.put(v);
}
Energy get_energy(ArchiveReader& r) {
  Energy e;
  for (double* v : {&e.kinetic_translational, &e.kinetic_rotational, &e.elastic_normal, &e.elastic_shear, &e.elastic_rolling,
                    &e.friction_dissipation, &e.rolling_dissipation, &e.damping_dissipation, &e.opening_loss,
                    &e.boundary_work, &e.gravity_work, &e.initial})
    r.get(*v);
  return e;
}

// Size checks after a section is read: `at` is the section's start, for the message.
void expect_size(ArchiveReader& r, std::size_t at, const char* what, Eigen::Index found, Eigen::Index expected) {
  if (found != expected)
    r.fail(at, std::string(what) + " holds " + std::to_string(found) + " entries, expected " + std::to_string(expected));
}

}  // namespace

struct CheckpointAccess {
  static void save(const Engine& e, ArchiveWriter& w) {
    w.put_tag("dem-engine");
    w.put(kEngineStateVersion);

    w.put_tag("dem-params");
    w.put(e.p_.dt);
    w.put(e.p_.damping);
    w.put(e.p_.gravity);
    w.put(e.p_.skin);
    w.put(e.p_.track_energy);
    w.put(I64{e.p_.threads});
    w.put(I64{e.threads_});  // the resolved count: what bitwise identity depends on
    put_material(w, e.mat_);

    const Spheres& s = e.s_;
    w.put_tag("dem-spheres");
    w.put(s.id);
    w.put(s.radius);
    w.put(s.mass);
    w.put(s.inertia);
    w.put(s.position);
    w.put(s.velocity);
    w.put(s.angular_velocity);
    w.put(s.orientation);
    w.put(s.rotation);
    w.put(s.reference_position);
    w.put(s.force);
    w.put(s.torque);
    w.put(s.external_force);
    w.put(s.external_torque);
    w.put(s.driven);

    w.put_tag("dem-walls");
    w.put(static_cast<std::uint64_t>(e.walls_.size()));
    for (const Wall& wall : e.walls_) put_wall(w, wall);

    w.put_tag("dem-counters");
    w.put(e.time_);
    w.put(I64{e.steps_});
    w.put(I64{e.rebuilds_});
    w.put(I64{e.refreshes_});
    put_energy(w, e.energy_);

    w.put_tag("dem-pair-contacts");
    w.put(e.pairs_.pair);
    w.put(e.pairs_.shear_force);
    w.put(e.pairs_.moment);
    w.put(e.pairs_.normal);
    w.put(e.pairs_.touching);

    w.put_tag("dem-wall-contacts");
    w.put(e.wall_pairs_.pair);
    w.put(e.wall_pairs_.shear_force);
    w.put(e.wall_pairs_.touching);

    w.put_tag("dem-neighbour-build");
    w.put(e.built_at_);
    w.put(e.wall_built_at_);
    w.put(e.max_move2_);
    w.put(I64{e.grown_since_build_});
    w.put_tag("dem-engine-end");
  }

  static Engine load(ArchiveReader& r, int threads) {
    Engine e;
    std::size_t at = r.offset();
    r.expect_tag("dem-engine");
    const I64 version = r.get_int64();
    if (version != kEngineStateVersion)
      r.fail(at, "engine state of layout version " + std::to_string(version) + ", this build reads version " +
                     std::to_string(kEngineStateVersion));

    at = r.offset();
    r.expect_tag("dem-params");
    r.get(e.p_.dt);
    r.get(e.p_.damping);
    r.get(e.p_.gravity);
    r.get(e.p_.skin);
    r.get(e.p_.track_energy);
    const I64 requested = r.get_int64(), resolved = r.get_int64();
    // A thread count beyond any machine's is corruption, not a choice.
    if (requested < 0 || requested > 65536 || resolved < 1 || resolved > 65536)
      r.fail(at, "thread counts " + std::to_string(requested) + ", " + std::to_string(resolved));
    e.p_.threads = static_cast<int>(requested);
    e.threads_ = static_cast<int>(resolved);
    if (threads > 0) e.p_.threads = e.threads_ = threads;
    if (!(e.p_.dt > 0) || !(e.p_.skin > 0) || !(e.p_.damping >= 0 && e.p_.damping < 1))
      r.fail(at, "time step, skin or damping out of range");
    e.mat_ = get_material(r);

    at = r.offset();
    Spheres& s = e.s_;
    r.expect_tag("dem-spheres");
    r.get(s.id);
    r.get(s.radius);
    r.get(s.mass);
    r.get(s.inertia);
    r.get(s.position);
    r.get(s.velocity);
    r.get(s.angular_velocity);
    r.get(s.orientation);
    r.get(s.rotation);
    r.get(s.reference_position);
    r.get(s.force);
    r.get(s.torque);
    r.get(s.external_force);
    r.get(s.external_torque);
    r.get(s.driven);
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
    r.get(e.time_);
    r.get(e.steps_);
    r.get(e.rebuilds_);
    r.get(e.refreshes_);
    e.energy_ = get_energy(r);

    at = r.offset();
    r.expect_tag("dem-pair-contacts");
    PairContacts& pc = e.pairs_;
    r.get(pc.pair);
    r.get(pc.shear_force);
    r.get(pc.moment);
    r.get(pc.normal);
    r.get(pc.touching);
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
    r.get(wc.pair);
    r.get(wc.shear_force);
    r.get(wc.touching);
    const auto nwp = static_cast<Eigen::Index>(wc.pair.size());
    expect_size(r, at, "shear_force", wc.shear_force.cols(), nwp);
    expect_size(r, at, "touching", static_cast<Eigen::Index>(wc.touching.size()), nwp);
    for (const SphereWallPair& p : wc.pair)
      if (p.sphere < 0 || p.sphere >= n || p.wall < 0 || static_cast<std::uint64_t>(p.wall) >= nw)
        r.fail(at, "sphere–wall pair (" + std::to_string(p.sphere) + ", " + std::to_string(p.wall) + ") out of range");
    if (!std::is_sorted(wc.pair.begin(), wc.pair.end())) r.fail(at, "sphere–wall pairs out of order");

    at = r.offset();
    r.expect_tag("dem-neighbour-build");
    r.get(e.built_at_);
    r.get(e.wall_built_at_);
    r.get(e.max_move2_);
    r.get(e.grown_since_build_);
    expect_size(r, at, "built_at", e.built_at_.cols(), n);
    expect_size(r, at, "wall_built_at", static_cast<Eigen::Index>(e.wall_built_at_.size()), static_cast<Eigen::Index>(nw));
    r.expect_tag("dem-engine-end");

    // Scratch: the force buffers of threads 1..T−1, as the constructor makes them.
    for (int t = 1; t < e.threads_; ++t) {
      e.thread_force_.emplace_back(Vec3Array::Zero(3, n));
      e.thread_torque_.emplace_back(Vec3Array::Zero(3, n));
    }
    return e;
  }
};

void save_engine(const Engine& engine, ArchiveWriter& out) { CheckpointAccess::save(engine, out); }

Engine load_engine(ArchiveReader& in, int threads) { return CheckpointAccess::load(in, threads); }

}  // namespace gh::dem
