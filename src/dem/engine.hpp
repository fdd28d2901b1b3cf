#pragma once
// The DEM engine: spheres with contact moments (paper eqs. 1–8), rigid walls, Cundall local
// damping, leapfrog time integration, Verlet-list neighbour search, energy bookkeeping.
//
// One time step (step()):
//   1. forces at x(t) from every touching pair and sphere–wall contact, using the velocities
//      v(t − dt/2) for the tangential and rotational increments over the last step;
//   2. Cundall local damping per component (eq. 8);
//   3. v(t + dt/2) = v(t − dt/2) + dt·F/m,  x(t + dt) = x(t) + dt·v(t + dt/2) (same for rotation);
//   4. walls move (prescribed velocity or servo);
//   5. the candidate lists are kept valid (see update_neighbours()): each sphere remembers where
//      its candidates were last searched for; the few spheres that moved more than half the skin
//      since are searched for again, alone, and when many did the lists are rebuilt from scratch.
// Threads: each OpenMP thread owns a contiguous range of spheres and adds their loads in
// partner-id order (ThreadRanges below: the pairs across two ranges are computed first), and the
// energy tallies are exact sums: a run is the same to the last bit for any thread count
// (docs/physics.md, "Threads, ranks and reproducibility").
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/exact_sum.hpp"
#include "dem/contact_law.hpp"
#include "dem/material.hpp"
#include "dem/neighbours.hpp"
#include "dem/spheres.hpp"
#include "dem/wall.hpp"

namespace gh::dem {

struct EngineParams {
  double dt = 0.0;           // time step [s]; 0: 0.5 · p_wave_time_step()
  double damping = 0.08;     // α of eq. 8, 0 ≤ α < 1
  Vec3 gravity = Vec3::Zero();  // [m/s²]
  double skin = 0.0;         // Verlet skin [m]; 0: 0.1 · smallest radius
  bool track_energy = true;  // accumulate the energy balance every step (costs a few % of speed)
  // 2D (plane motion): every centre keeps its z (v_z = 0) and spheres turn about z only (ω_x =
  // ω_y = 0); the forces' z parts and the moments' x, y parts are the plane's reactions and do not
  // act. Spheres keep their 3D mass and inertia. The engine removes out-of-plane velocities it is
  // built with; a caller that writes velocities between steps must keep them in the plane (zeroing
  // them in the step instead was measured at +0.5 % instructions of every step). The contact law is unchanged: with the centres in
  // one plane its normals lie in the plane and its moments along z (no twisting arises).
  bool planar = false;
  int threads = 0;           // 0: omp_get_max_threads()
};

// Energy bookkeeping [J]. Kinetic and elastic energies are the state at the last step's time t;
// the others are accumulated since the engine started (or since reset_energy()).
struct Energy {
  double kinetic_translational = 0, kinetic_rotational = 0;
  double elastic_normal = 0, elastic_shear = 0, elastic_rolling = 0;
  double friction_dissipation = 0, rolling_dissipation = 0, damping_dissipation = 0;
  double opening_loss = 0;    // spring energy left in a contact at the step it opened
  double boundary_work = 0;   // work done on the spheres by walls, external loads and drivers
  double gravity_work = 0;
  double initial = 0;         // kinetic + elastic at the start of the bookkeeping

  double kinetic() const { return kinetic_translational + kinetic_rotational; }
  double elastic() const { return elastic_normal + elastic_shear + elastic_rolling; }
  double dissipated() const { return friction_dissipation + rolling_dissipation + damping_dissipation + opening_loss; }
  // (stored + dissipated) − (initial + work in); 0 for a closed balance.
  double balance_error() const { return kinetic() + elastic() + dissipated() - initial - boundary_work - gravity_work; }
};

// One step's energy terms, summed exactly (core/exact_sum.hpp) so that a distributed run's domains
// add up to the one-engine run's bits whatever the split [J]. The stored energies (kinetic at the
// step's mean velocities, elastic after it) and the step's increments of the others.
struct EnergyTally {
  ExactSum friction, rolling, opening, damping, gravity, driven;
  ExactSum elastic_normal, elastic_shear, elastic_rolling, kinetic_t, kinetic_r;
  // Every field, in a fixed order (the sum below, messages between ranks).
  static constexpr auto fields() {
    return std::array{&EnergyTally::friction,       &EnergyTally::rolling,        &EnergyTally::opening,
                      &EnergyTally::damping,        &EnergyTally::gravity,        &EnergyTally::driven,
                      &EnergyTally::elastic_normal, &EnergyTally::elastic_shear,  &EnergyTally::elastic_rolling,
                      &EnergyTally::kinetic_t,      &EnergyTally::kinetic_r};
  }
  EnergyTally& operator+=(const EnergyTally& o) {
    for (auto f : fields()) this->*f += o.*f;
    return *this;
  }
};

// Candidate sphere pairs and their contact history (structure of arrays, sorted by (a, b)).
struct PairContacts {
  std::vector<SpherePair> pair;
  Vec3Array shear_force;   // F_s acting on b [N]
  Vec3Array moment;        // M acting on b [N m]
  Vec3Array normal;        // contact normal a → b at the last evaluation
  std::vector<std::uint8_t> touching;
  std::size_t size() const { return pair.size(); }
};

struct WallContacts {
  std::vector<SphereWallPair> pair;
  Vec3Array shear_force;  // on the sphere [N]
  std::vector<std::uint8_t> touching;
  std::size_t size() const { return pair.size(); }
};

// A touching contact as the micromechanics sees it (dem/micromechanics.hpp): sphere `a` and sphere
// `b`, or for a wall contact b = −1 − the wall's index; the force on b (on the sphere a for a wall
// contact); the contact point on the plane of the overlap; the unit normal a → b (wall → sphere);
// the contact moment on b (eqs. 5–7; zero for a wall contact) and whether the shear force is at
// the Coulomb limit (eq. 4: sliding, |F_s| ≥ (1 − kSlidingTolerance)·tan μ·F_n at the current overlap).
inline constexpr double kSlidingTolerance = 1e-3;
struct ContactForce {
  std::int32_t a = 0, b = 0;
  Vec3 force = Vec3::Zero();
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::Zero();
  Vec3 moment = Vec3::Zero();
  bool sliding = false;
  bool wall() const { return b < 0; }
};

struct CheckpointAccess;  // dem/checkpoint.cpp: saves and restores the private state

// YADE's PWaveTimeStep: R_min·sqrt(ρ/E_c), the time a P-wave needs to cross the smallest sphere.
double p_wave_time_step(const Spheres& s, const Material& m);
double p_wave_time_step(double smallest_radius, const Material& m);

class Engine {
 public:
  Engine(Spheres spheres, Material material, std::vector<Wall> walls, EngineParams params = {});

  void step();
  void run(long steps) {
    for (long i = 0; i < steps; ++i) step();
  }

  // One step in two halves, for a caller that holds this engine's spheres as one domain's own
  // spheres and ghosts (dem/domains.hpp, issue 21). step_motion(): every contact's loads and every
  // sphere's motion (a ghost's motion is the caller's to overwrite with its owner's); the caller
  // then sets each wall's force, moment, stiffness and normal_force, summed over all domains' own
  // spheres in index order (wall_contact_loads()), and finish_domain_step() moves the walls and the
  // clock. Once the ghosts hold their owners' new state, keep_neighbours_valid() keeps the
  // candidate lists valid as step() does (from the positions as they are then: a ghost's own
  // integration, overwritten, does not count). With energy tracking, step_tally() then holds the
  // step's energy terms of the domain's own spheres and the contacts it counts (set_counted); the
  // caller sums them over all domains and gives every domain the total (book_step_energy) before
  // finish_domain_step().
  void step_motion();
  const EnergyTally& step_tally() const { return step_tally_; }
  void book_step_energy(const EnergyTally& total);
  // The spheres whose energy terms this engine counts (size: its spheres; empty, the default: all):
  // a domain's own. A contact counts with its sphere a (the lower index) or its wall contact's sphere.
  void set_counted(std::vector<std::uint8_t> counted) { counted_ = std::move(counted); }
  void keep_neighbours_valid();
  struct WallContactLoad {
    std::int32_t sphere = 0, wall = 0;
    Vec3 force = Vec3::Zero();   // on the sphere [N]
    Vec3 moment = Vec3::Zero();  // of that force about the origin, at the contact point [N m]
    double stiffness = 0.0;      // K_n [N/m]
  };
  std::vector<WallContactLoad> wall_contact_loads() const;  // the touching ones, by (wall, sphere)
  void finish_domain_step();

  const Spheres& spheres() const { return s_; }
  Spheres& spheres_mutable() { return s_; }  // callers that move spheres must call invalidate_neighbours()
  std::vector<Wall>& walls() { return walls_; }
  const std::vector<Wall>& walls() const { return walls_; }
  const Material& material() const { return mat_; }
  void set_material(const Material& m) { mat_ = m; }
  const EngineParams& params() const { return p_; }
  int threads() const { return threads_; }  // OpenMP threads the step uses
  void set_time_step(double dt);

  double time() const { return time_; }
  std::int64_t step_count() const { return steps_; }
  // The bookkeeping (without params().track_energy: only the state at the last reset_energy()).
  const Energy& energy() const { return energy_; }
  // Kinetic and elastic energy of the current state, computed now (the other fields zero); with
  // or without the bookkeeping.
  Energy stored_energy() const;
  void reset_energy();  // starts the bookkeeping afresh from the current state
  void set_energy(const Energy& e) { energy_ = e; }  // a domain takes the run's bookkeeping

  const PairContacts& pair_contacts() const { return pairs_; }
  const WallContacts& wall_contacts() const { return wall_pairs_; }
  std::int64_t neighbour_rebuilds() const { return rebuilds_; }    // full rebuilds of the lists
  std::int64_t neighbour_refreshes() const { return refreshes_; }  // searches for a few spheres only
  // Bytes held by the engine's state (spheres, contact lists, the contacts' loads), for the memory target.
  std::size_t memory_bytes() const;
  void invalidate_neighbours() { rebuild_neighbours(); }

  // Every overlapping contact at the current positions: the normal force from the current overlap
  // (eq. 2), the shear force as the last step left it (contact moments are not forces: not here).
  std::vector<ContactForce> contact_forces() const;

  // Sphere–sphere contacts currently touching, and each sphere's count of them.
  std::size_t touching_pairs() const;
  std::vector<int> contacts_per_sphere() const;
  // Mean |net force| on the free (not driven) spheres over the mean |contact force| (YADE's
  // unbalancedForce).
  double unbalanced_force_ratio() const;

 private:
  friend struct CheckpointAccess;
  friend struct DomainAccess;  // dem/domains.cpp: a domain's engine gets the run's clock and histories
  Engine() = default;  // for load_engine (dem/checkpoint.hpp), which fills in every member
  // One step (engine_step.hpp); TrackEnergy and the law's options (contact_law.hpp: LawOptions) are
  // compile-time parameters, chosen in step().
  template <bool TrackEnergy>
  struct ShareSums;  // one share's energy (with the bookkeeping) and displacement sums during a step
  void step_with(bool finish);  // finish = false: step_motion's half
  template <bool TrackEnergy, class Law>
  void step_impl(bool finish);
  template <bool TrackEnergy>
  void finish_step(const std::vector<ShareSums<TrackEnergy>>& sums);
  void update_neighbours();
  void rebuild_neighbours();
  void refresh_neighbours(const std::vector<std::int32_t>& moved);
  void rebuild_wall_pairs();
  void index_pairs();       // after every change of pairs_: ranges_ (the threads' spheres and cross pairs)
  void index_wall_pairs();  // after every change of wall_pairs_: ranges_'s wall part, wall_load_'s size
  void update_walls();
  // Visits every overlapping sphere pair (index, geometry, physics) and sphere–wall contact
  // (index, geometry, physics: contact_law.hpp) at the current positions; for the on-demand diagnostics.
  template <class PairFn, class WallFn>
  void for_each_contact(PairFn&& on_pair, WallFn&& on_wall) const;

  Spheres s_;
  Material mat_;
  std::vector<Wall> walls_;
  EngineParams p_;
  int threads_ = 1;
  double time_ = 0.0;
  std::int64_t steps_ = 0;
  std::int64_t rebuilds_ = 0, refreshes_ = 0;
  Energy energy_;
  EnergyTally step_tally_;              // the last step's terms (energy tracking only)
  std::vector<std::uint8_t> counted_;   // see set_counted
  PairContacts pairs_;
  WallContacts wall_pairs_;
  // Where each sphere's and each wall's candidates were last searched for. Invariant: a sphere
  // pair (or sphere–wall pair) not in the lists is more than the skin apart at these positions.
  Vec3Array built_at_;
  std::vector<double> wall_built_at_;
  double max_move2_ = 0.0;  // largest squared sphere displacement from built_at_
  std::int64_t grown_since_build_ = 0;  // refreshes since the last full rebuild that added pairs
  // The canonical sums (docs/physics.md, "Threads, ranks and reproducibility"): each sphere adds
  // its loads in one order, its partners' indices rising (its pairs as b: partners a < i, then as
  // a: partners b > i; both the pair list's order), then its walls in wall order. One thread adds
  // them as it goes. With more, thread t owns the spheres of range t (contiguous in the Morton
  // order, about equal in pairs) and adds its spheres' loads as one thread would; only the pairs
  // across two ranges ("cross" pairs) are computed first, their loads kept in cross_load_, and
  // added by each range where the one-thread order has them: a cross pair's sphere a is in a lower
  // range than its b, so for b such loads come before all others, for a after all its other pairs.
  // Any thread count adds the same numbers in the same order; a domain that holds the pair will too.
  struct ThreadRanges {
    std::vector<std::int32_t> sphere;   // range t holds the spheres [sphere[t], sphere[t+1])
    std::vector<std::size_t> pair;      // and the pairs with a among them: [pair[t], pair[t+1])
    std::vector<std::uint32_t> cross;   // the cross pairs' list indices, rising
    std::vector<std::size_t> cross_out; // range t's spheres are a of cross[cross_out[t] .. cross_out[t+1])
    std::vector<std::size_t> in_start;  // and b of cross[in[j]], j in [in_start[t], in_start[t+1]), rising
    std::vector<std::uint32_t> in;
    std::vector<std::size_t> wall_start;  // range t's sphere–wall pairs wall[wall_start[t] .. wall_start[t+1])
    std::vector<std::uint32_t> wall;
  };
  ThreadRanges ranges_;
  void index_wall_ranges();  // ranges_'s wall part, after a change of the ranges or the wall list
  // Per cross pair (ranges_.cross order): the torque on b, the force on b, minus the torque on a
  // (rows 0–2, 3–5, 6–8: b adds rows 0–5, a subtracts rows 3–8). Per sphere–wall pair: the force
  // and the torque on the sphere, the moment of the force about the origin (at the contact point),
  // the normal stiffness (rows 0–2, 3–5, 6–8, 9). Scratch of one step; a contact not touching adds
  // nothing.
  Eigen::Matrix<double, 9, Eigen::Dynamic> cross_load_;
  Eigen::Matrix<double, 10, Eigen::Dynamic> wall_load_;
};

}  // namespace gh::dem
