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
//   4. when a sphere has moved half the skin since the domains were built, or a wall has, the
//      domains are built anew from the gathered state: new bricks, the spheres migrate, and every
//      contact's history goes with it, keyed by the two spheres (MPI: sent to the new owners).
// Why bit for bit: every sphere adds its loads in its partners' order (docs/physics.md, "Threads
// and reproducibility"), and each domain's spheres keep the order of the whole run (a domain's
// arrays are sorted by the sphere's index in it); which candidate pairs a list holds does not
// matter, since a pair apart adds zeros and a touching pair is in every valid list.
// Not here yet: energy tracking (its tallies would need exact sums across domains), the scenario's
// membrane, snapshots and checkpoints of a distributed run.
#include <cstdint>
#include <vector>

#include "dem/decomposition.hpp"
#include "dem/engine.hpp"

namespace gh::dem {

class LocalDomains {
 public:
  // Splits the state of `whole` (its spheres, walls, clock and contact histories; energy tracking
  // off) into `domains` domains.
  LocalDomains(const Engine& whole, int domains);

  void step();
  void run(long steps) {
    for (long i = 0; i < steps; ++i) step();
  }

  Spheres spheres() const;  // every sphere's state, in the whole run's order
  const std::vector<Wall>& walls() const { return engines_.front().walls(); }
  double time() const { return engines_.front().time(); }
  std::int64_t step_count() const { return engines_.front().step_count(); }
  int domains() const { return static_cast<int>(engines_.size()); }
  long redistributions() const { return redistributions_; }  // domain builds after the first
  const Decomposition& decomposition() const { return decomposition_; }
  std::size_t ghosts() const;  // ghost copies over all domains

 private:
  struct PairHistory;
  struct WallHistory;
  void build(const Spheres& all, std::vector<PairHistory> pairs, std::vector<WallHistory> walls_history);
  void redistribute();

  Material material_;
  EngineParams params_;
  std::vector<Wall> walls_at_build_;
  double time_ = 0.0;
  std::int64_t steps_ = 0;
  long redistributions_ = 0;
  Decomposition decomposition_;
  std::vector<Engine> engines_;
  // For domain d: local index → the sphere's index in the whole run (rising), and whether it is d's own.
  std::vector<std::vector<std::int32_t>> global_;
  std::vector<std::vector<std::uint8_t>> own_;
  std::vector<std::int32_t> owner_, owner_local_;  // by whole-run index: owning domain, index there
  Vec3Array built_at_;                             // by whole-run index: position at the build
};

}  // namespace gh::dem
