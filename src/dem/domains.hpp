#pragma once
// The distributed DEM step, run in one process (issue 21): the spheres are split into domains by
// dem/decomposition.hpp, each domain an Engine over its own spheres and the ghosts within the
// interaction range of its brick, and the run is the same to the last bit as one Engine over all
// spheres. It is the reference the MPI version follows, step for step, with messages in place of
// the copies made here:
//   1. each domain computes its contacts and moves its spheres (Engine::step_motion); a pair
//      across two domains is computed by both, identically (the same inputs, the same code);
//   2. each wall's load is summed over the domains' own spheres' contacts in sphere order, the
//      order one Engine uses (MPI: gathered, a few thousand contacts), and the walls move
//      (Engine::finish_domain_step), identically in every domain;
//   3. each ghost takes its owner's new state;
//   4. each domain keeps its candidate lists valid itself, as one engine does (the few spheres
//      that moved half the skin searched for again); its ghosts are all spheres within the
//      interaction range plus a margin (ghost_margin) of its brick, so they hold every partner
//      its own spheres can have while no sphere that moved half the margin comes near a cut
//      (ghosts_may_miss_partners);
//   5. when one does, the domains are built anew from the gathered state: new bricks, the spheres migrate,
//      and every contact's history goes with it, keyed by the two spheres (MPI: sent to the new
//      owners).
// Why bit for bit: every sphere adds its loads in its partners' order (docs/physics.md, "Threads
// and reproducibility"), and each domain's spheres keep the order of the whole run (a domain's
// arrays are sorted by the sphere's index in it); which candidate pairs a list holds does not
// matter, since a pair apart adds zeros and a touching pair is in every valid list.
// With energy tracking each domain counts the terms of its own spheres and of the contacts whose
// sphere a (the lower index) is its own, and every domain books the step's sum over all domains:
// the sums are exact (core/exact_sum.hpp), so the split does not change their bits. A compression
// test on ranks drives MpiDomain from its driver (scenario/compression_test.cpp: RunOptions::mpi).
#include <cstdint>
#include <functional>
#include <vector>

#include "dem/decomposition.hpp"
#include "dem/engine.hpp"

namespace gh::dem {

// The pieces of the distributed step, shared by LocalDomains (every domain in one process) and
// MpiDomain (dem/mpi_domain.hpp: one domain per MPI rank). Spheres are named by their index in the
// whole run (the one-engine run's order, fixed when the run starts).
namespace domain {

// The histories of touching contacts, by whole-run indices: a pair (a < b) or a sphere and a wall.
struct Histories {
  struct Pair {
    std::int32_t a = 0, b = 0;
    Vec3 shear = Vec3::Zero(), moment = Vec3::Zero(), normal = Vec3::Zero();
  };
  struct WallPair {
    std::int32_t sphere = 0, wall = 0;
    Vec3 shear = Vec3::Zero();
  };
  std::vector<Pair> pairs;
  std::vector<WallPair> walls;
  void add(const Histories& o);
  void sort_unique();  // sorted for lookup; a pair held by two domains (the same bits) kept once
};

// One domain: its engine over its own spheres and ghosts (sorted by whole-run index) and, per
// local sphere, its whole-run index and whether it is the domain's own.
struct Part {
  Engine engine;
  std::vector<std::int32_t> global;
  std::vector<std::uint8_t> own;
};

// Every candidate of a sphere lies within 2·R_max + skin of it.
double interaction_range(const Spheres& all, double skin);
// How far beyond the interaction range a domain's ghosts reach by default: the smallest radius (at
// least the skin). The domains are built anew when an own sphere has moved half of it; the skin's
// half, where one engine searches again, would rebuild them ten times as often (measured: every
// 4–6 steps in a compression test), each time gathering the whole state.
double ghost_margin(const Spheres& all, double skin);
// The bricks for `all`, in a box one range beyond the centres, balancing the work: each sphere
// weighs 1 + its touching contacts in `h` (sorted), so a dense region's brick holds fewer spheres
// than a loose one's. Every rank computes the same bricks from the same gathered state.
Decomposition decompose(const Spheres& all, int domains, double range, const Histories& h);
// The same with the weights given (1 + each sphere's touching contacts, whole-run order).
Decomposition decompose(const Spheres& all, int domains, double range, const Eigen::VectorXd& weight);
// Each sphere's weight for decompose: 1 + its touching contacts in `h`.
Eigen::VectorXd contact_weights(std::size_t spheres, const Histories& h);
// Domain d of `dec` over `all` at the run's clock and with its energy bookkeeping, with the ghosts
// within `ghost_range` of its brick, its contacts taking their histories from `h` (sorted) and its
// walls `walls` (their work kept); its engine counts the energy terms of its own spheres.
Part make_part(const Spheres& all, const Decomposition& dec, int d, double ghost_range, const Histories& h,
               const std::vector<Wall>& walls, double time, std::int64_t steps, const Energy& energy,
               const Material& m, const EngineParams& p);
// The touching contacts of a domain's own spheres (a pair when either sphere is its own).
Histories histories_of(const Part& part);
// The touching contacts of one engine over the whole run.
Histories histories_of(const Engine& whole);
// One engine over every sphere with the run's histories (sorted), walls and clock: the whole run
// as one engine, to checkpoint it (dem/checkpoint.hpp) or to go on with another domain count.
Engine whole_engine(const Spheres& all, const Histories& h, const std::vector<Wall>& walls, double time,
                    std::int64_t steps, const Energy& energy, const Material& m, const EngineParams& p);

// Gives `e` (a copy of the whole run that is not stepped itself: the scenario's view of a
// distributed run) the run's walls, clock and energy bookkeeping.
void follow(Engine& e, const std::vector<Wall>& walls, double time, std::int64_t steps, const Energy& energy);
// The sum of every domain's step tallies (Engine::step_tally), given to each (book_step_energy).
void book_step_energy(std::vector<Part>& parts);

// A wall contact's load, by wall and whole-run sphere index.
struct WallLoad {
  std::int32_t wall = 0, sphere = 0;
  Vec3 force = Vec3::Zero(), moment = Vec3::Zero();
  double stiffness = 0.0;
};
std::vector<WallLoad> own_wall_loads(const Part& part);
// Sets every wall of `e` to the sum of `loads` (all domains' own), each wall's in sphere order as
// Engine::finish_step adds them.
void apply_wall_loads(std::vector<WallLoad> loads, Engine& e);

// The state a step changes (position, velocities, orientation, rotation, force, torque), from
// sphere i of `from` to sphere j of `to`.
void copy_motion(const Spheres& from, Eigen::Index i, Spheres& to, Eigen::Index j);
// Those spheres of s, in that order.
Spheres subset(const Spheres& s, const std::vector<std::int32_t>& which);
// Whether the ghosts may no longer hold every partner of domain d's own spheres, or its own spheres
// every partner of the ghosts it lends: an own sphere that has moved more than half the margin
// from `built_at` (whole-run positions at the build) and is now more than half the margin outside
// its brick, or within range + half the margin of another brick q that does not hold it
// (`held_by(q, local index, whole-run index)`). While every sphere that moved that far is neither,
// any two spheres within range of each other, one of them d's own, are both in d: a sphere that
// moved less is within the margin of where it was, and one that moved more keeps its distance
// (docs/physics.md). So a rattler deep inside a brick moves freely, and only a sphere that may
// change its neighbours across a cut builds the domains anew.
bool ghosts_may_miss_partners(const Part& part, int d, const Decomposition& dec, const Vec3Array& built_at, double range,
                              double margin, const std::function<bool(int, std::size_t, std::int32_t)>& held_by);

}  // namespace domain

class LocalDomains {
 public:
  // Splits the state of `whole` (its spheres, walls, clock, contact histories and energy
  // bookkeeping) into `domains` domains, their ghosts `margin` beyond the interaction range (0: ghost_margin()).
  LocalDomains(const Engine& whole, int domains, double margin = 0.0);

  void step();
  void run(long steps) {
    for (long i = 0; i < steps; ++i) step();
  }

  Spheres spheres() const;  // every sphere's state, in the whole run's order
  Engine whole() const;     // the run as one engine (histories included)
  // Rebuilds the domains also every k steps (0: only when the lists may be stale), for tests of
  // migration and rebalancing.
  void rebuild_every(long k) { rebuild_every_ = k; }
  const std::vector<Wall>& walls() const { return parts_.front().engine.walls(); }
  double time() const { return parts_.front().engine.time(); }
  std::int64_t step_count() const { return parts_.front().engine.step_count(); }
  const Energy& energy() const { return parts_.front().engine.energy(); }  // the same in every domain
  int domains() const { return static_cast<int>(parts_.size()); }
  long redistributions() const { return redistributions_; }  // domain builds after the first
  const Decomposition& decomposition() const { return decomposition_; }
  std::size_t ghosts() const;  // ghost copies over all domains

 private:
  void build(const Spheres& all, domain::Histories h, const std::vector<Wall>& walls, double time, std::int64_t steps,
             const Energy& energy);

  Material material_;
  EngineParams params_;
  int count_ = 1;
  double range_ = 0.0, margin_ = 0.0;  // the interaction range (at the build), the ghosts' margin beyond it
  long redistributions_ = 0;
  long rebuild_every_ = 0, steps_since_build_ = 0;
  Decomposition decomposition_;
  std::vector<domain::Part> parts_;
  std::vector<std::int32_t> owner_, owner_local_;  // by whole-run index: owning domain, index there
  Vec3Array built_at_;                             // by whole-run index: position at the build
  Spheres layout_;  // the whole run's spheres at the build: the constant data, and the motion then
};

}  // namespace gh::dem
