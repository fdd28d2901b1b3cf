#pragma once
// A test driver's dynamics, in one process or on MPI ranks (issue 21): the driver reads and steers
// one whole-run Engine; under mpiexec (RunOptions::mpi) this rank's MpiDomain steps, and the engine
// follows it: its walls, clock and energy after every step, its spheres (and contacts) when
// gather() asks for them. The compression test and the passive wall test run through it.
//
// Collective on ranks: every call marked so is made on every rank at the same step. The drivers'
// decisions are the same on every rank because they are taken from the same (reduced or
// gathered) numbers; what only rank 0 knows (its clock) is agreed on first (agree()).
#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "dem/engine.hpp"
#include "dem/mpi_domain.hpp"

namespace gh::scenario {

class RankedEngine {
 public:
  // `mpi`: the run is split over the ranks of MPI_COMM_WORLD (split() makes the domains); rank 0
  // writes the files.
  explicit RankedEngine(bool mpi);

  dem::Engine& engine() { return *engine_; }
  const dem::Engine& engine() const { return *engine_; }
  // A new whole-run engine: built, or restored from a checkpoint (before split()).
  void set(std::unique_ptr<dem::Engine> e) { engine_ = std::move(e); }
  bool writer() const { return writer_; }  // this process writes the files: the one process, or rank 0
  bool on_ranks() const { return domain_ != nullptr; }
  const dem::MpiDomain* domain() const { return domain_.get(); }
  // One domain per rank from the engine's state (collective); the engine keeps following it.
  void split();
  // ", N domain rebuilds" on ranks, "" in one process: for progress lines.
  std::string note() const;

  // One step of the run (collective): the walls' targets and controls the driver set on the
  // engine go to the domain first.
  void step();
  // The engine holds every sphere's current motion (contacts: also every contact's history;
  // collective; no messages if it does already).
  void gather(bool contacts);
  // The engine's state of the spheres in `which` (whole-run indices, ascending), current on every
  // rank; the others are left as they are (collective).
  void gather_spheres(const std::vector<Eigen::Index>& which);
  // Changes the driver makes between steps, on the engine and on this rank's copies (not
  // collective, but made alike on every rank, as every decision of the driver):
  void set_material(const dem::Material& m);
  void set_external_loads();  // the engine's external loads (the membrane's), every sphere's
  // Velocity and spin of the spheres in `which` (driven grains), on every copy of each.
  void set_velocities(const std::vector<Eigen::Index>& which, const Vec3& velocity, const Vec3& spin);
  void reset_reference();  // displacements and rotations count from here (collective; gathers the spheres first)
  void reset_energy();     // the engine's Engine::reset_energy(), on the domain too
  // Each value replaced by its maximum over the ranks (collective; one reduction): a stop signal,
  // or whether rank 0's clock asks for something.
  void agree(std::span<int> values) const;
  // Once per step: the stop signal, and whether rank 0's clock says `checkpoint_seconds` (> 0) have
  // passed since `last`, the same on every rank (collective; one reduction).
  struct Events {
    int signal = 0;
    bool checkpoint_clock = false;
  };
  Events events(double checkpoint_seconds, std::chrono::steady_clock::time_point last) const;
  // Every sphere's current position (gathered first; collective). Ask anew each time: a gather
  // with the contacts replaces the engine.
  const Vec3Array& positions() {
    gather(false);
    return engine_->spheres().position;
  }

 private:
  std::unique_ptr<dem::Engine> engine_;
  std::unique_ptr<dem::MpiDomain> domain_;  // on ranks: this rank's domain, which steps
  bool writer_ = true;
  bool spheres_current_ = true, contacts_current_ = true;  // the engine's spheres and contacts are the run's now
  // gather_spheres(): this rank's own copies of the spheres last asked for, kept until the domain
  // is built anew.
  std::vector<Eigen::Index> asked_;
  std::vector<std::int32_t> own_asked_;
  long asked_at_build_ = -1;
};

}  // namespace gh::scenario
