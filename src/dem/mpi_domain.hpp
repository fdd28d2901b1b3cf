#pragma once
// The distributed DEM step on MPI (issue 21): one domain per rank, the same algorithm as
// LocalDomains (dem/domains.hpp, which says why the run is the one-engine run to the last bit),
// with messages where LocalDomains copies:
//   - the walls' loads: every rank's own wall contacts, gathered to rank 0 (a few thousand in a
//     specimen), summed there in sphere order, the walls' sums broadcast (7 numbers a wall), so
//     every rank moves the walls identically;
//   - the ghosts: each rank sends its own spheres' new state to the ranks that hold them as ghosts
//     (one neighbourhood all-to-all over a graph of the ranks that share ghosts, made anew at each
//     build: its cost grows with the neighbours, not with the rank count);
//   - whether a sphere that has moved half the ghosts' margin has come near a cut
//     (domain::ghosts_may_miss_partners): one reduction (a maximum, exact);
//   - the rebuild, when one has: every sphere's position and weight (1 + its touching contacts)
//     allgathered (four numbers and the index a sphere), every rank builds the same bricks, and
//     each sphere's state goes to the ranks that hold it in them, each touching contact's history
//     to the new owners of its spheres (all-to-alls). The positions' gather is O(N) per rank: not
//     yet the scalable migration to neighbours only (docs/status.md, issue 21).
// Every rank also keeps the whole run's constant per-sphere data (radius, mass, loads), O(N).
// Collective: every call below on every rank of the communicator, in the same order.
#include <mpi.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "dem/domains.hpp"

namespace gh::dem {

// Whether this process was started by mpiexec (OpenMPI's or PMI's variables are set): the
// commands then split their run into one domain per rank.
bool launched_by_mpiexec();
// The job's rank count and this process's rank as mpiexec's variables give them (1 and 0 without
// mpiexec), before MPI is initialised.
int mpiexec_ranks();
int mpiexec_rank();

// MPI_Init on construction and MPI_Finalize on destruction, for a command run under mpiexec.
struct MpiSession {
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank = 0, size = 1;
};

class MpiDomain {
 public:
  // Every rank passes the same state (with its energy bookkeeping); rank r keeps domain r, its
  // ghosts `margin` beyond the interaction range (0: domain::ghost_margin()). With energy tracking
  // every step sums the ranks' tallies exactly (one reduction of a few hundred bytes) and books it.
  MpiDomain(const Engine& whole, MPI_Comm comm, double margin = 0.0);
  ~MpiDomain();
  MpiDomain(const MpiDomain&) = delete;
  MpiDomain& operator=(const MpiDomain&) = delete;

  void step();
  void run(long steps) {
    for (long i = 0; i < steps; ++i) step();
  }

  Spheres spheres() const;  // the whole run's state, gathered on every rank (whole-run order)
  // Every sphere's motion (domain::copy_motion's fields) written into `whole` (whole-run order),
  // on every rank; its other fields are left as they are.
  void gather_motion(Spheres& whole) const;
  // This rank's spheres as they are after the last step: its own and its ghosts (own_mask), in
  // the whole run's order (local_indices: their whole-run indices). Valid until the next step.
  const Spheres& local_spheres() const { return part_->engine.spheres(); }
  const std::vector<std::int32_t>& local_indices() const { return part_->global; }
  const std::vector<std::uint8_t>& own_mask() const { return part_->own; }
  // Each rank names some of its own spheres (`mine`: indices into local_spheres(), ascending);
  // their motion is written into `whole` on every rank, and their whole-run indices returned,
  // ascending (collective).
  std::vector<std::int32_t> gather_motion_of(Spheres& whole, const std::vector<std::int32_t>& mine) const;
  Engine whole() const;     // the run as one engine, gathered on every rank (for a checkpoint)
  void rebuild_every(long k) { rebuild_every_ = k; }  // as LocalDomains::rebuild_every
  const std::vector<Wall>& walls() const { return part_->engine.walls(); }
  // What a scenario changes between steps, the same on every rank: the walls' controls and
  // targets, the material (consolidation without friction), the external loads of every sphere
  // (from `whole`, whole-run order: the membrane's) and the reference state of displacements and
  // rotations (at ε1 = 0; collective).
  std::vector<Wall>& walls_mutable() { return part_->engine.walls(); }
  void set_material(const Material& m);
  void set_external_loads(const Spheres& whole);
  // The velocity and spin of the spheres `which` names (whole-run indices, ascending: driven
  // grains), on this rank's copies of them, own and ghost (every rank calls it alike).
  void set_velocities(const std::vector<std::int32_t>& which, const Vec3& velocity, const Vec3& spin);
  void reset_reference();
  double time() const { return part_->engine.time(); }
  std::int64_t step_count() const { return part_->engine.step_count(); }
  const Energy& energy() const { return part_->engine.energy(); }  // the same on every rank
  // The bookkeeping from here on starts from `e` (the whole run's Engine::reset_energy()).
  void reset_energy(const Energy& e);
  int rank() const { return rank_; }
  int ranks() const { return size_; }
  long redistributions() const { return redistributions_; }
  const Decomposition& decomposition() const { return decomposition_; }
  std::size_t own_spheres() const;
  std::size_t ghosts() const;                 // this rank's ghost copies
  double ghost_bytes_sent_per_step() const;   // this rank's ghost messages since the last build [B]

 private:
  // On `bricks`, or (null: the first build, `h` holding every touching contact) on bricks weighted
  // by `h`.
  void build(const Spheres& all, domain::Histories h, const std::vector<Wall>& walls, double time, std::int64_t steps,
             const Energy& energy, const Decomposition* bricks = nullptr);
  void book_step_energy();  // every rank's step tallies, summed
  // Every rank's (whole-run index, motion) of its own spheres, gathered into `all`'s layout.
  Spheres gathered_state() const;
  // The motion of every rank's own spheres, or of those `mine` names (local, ascending), into
  // `s` (whole-run order); with `mine`, returns the whole-run indices written, in rank order.
  std::vector<std::int32_t> gather_into(Spheres& s, const std::vector<std::int32_t>* mine = nullptr) const;
  domain::Histories gathered_histories() const;  // every rank's touching contacts
  // Every sphere's current position into the layout and its weight for the bricks (whole-run
  // order; 1 + its touching contacts, counted by its owner), on every rank (collective).
  Eigen::VectorXd gather_positions_and_weights();
  // Each own sphere's state to the ranks whose domain holds it in `next` (into their layouts:
  // every other sphere's there keeps its last gathered motion but for the position; collective).
  void send_states_for(const Decomposition& next);
  // This rank's touching contacts sent to the owners of their spheres in `next`; returns the
  // contacts of the spheres this rank owns there (collective).
  domain::Histories histories_for(const Decomposition& next) const;

  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  Material material_;
  EngineParams params_;
  Spheres layout_;  // the whole run's spheres: constant data, and the state at the last gather
  std::unique_ptr<domain::Part> part_;
  Decomposition decomposition_;
  double range_ = 0.0, margin_ = 0.0;  // the interaction range, the ghosts' margin beyond it
  Vec3Array built_at_;
  // Per rank q: local indices of the own spheres q holds as ghosts, and of the ghosts q owns; both
  // in whole-run order, so the two sides agree on the order without saying it.
  std::vector<std::vector<std::int32_t>> send_, recv_;
  // The ranks we send ghosts to and receive them from (those of send_ and recv_ not empty, in rank
  // order), and the graph communicator over them.
  std::vector<int> send_to_, recv_from_;
  MPI_Comm neighbours_ = MPI_COMM_NULL;
  // With the energy bookkeeping: an ExactSum as an MPI type, and their sum as an MPI reduction.
  MPI_Datatype exact_sum_type_ = MPI_DATATYPE_NULL;
  MPI_Op exact_sum_op_ = MPI_OP_NULL;
  long redistributions_ = 0;
  long rebuild_every_ = 0, steps_since_build_ = 0;
  std::size_t ghost_doubles_sent_ = 0;
  mutable std::vector<double> packed_, gathered_;  // the gathers' buffers, kept from call to call
};

}  // namespace gh::dem
