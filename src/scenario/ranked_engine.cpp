#include "scenario/ranked_engine.hpp"

#include <mpi.h>

#include <algorithm>

#include "dem/domains.hpp"
#include "scenario/stop_signal.hpp"

namespace gh::scenario {

RankedEngine::RankedEngine(bool mpi) {
  if (!mpi) return;
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  writer_ = rank == 0;
}

void RankedEngine::split() {
  domain_ = std::make_unique<dem::MpiDomain>(*engine_, MPI_COMM_WORLD);
}

std::string RankedEngine::note() const {
  return domain_ ? ", " + std::to_string(domain_->redistributions()) + " domain rebuilds" : std::string();
}

void RankedEngine::step() {
  if (!domain_) {
    engine_->step();
    return;
  }
  domain_->walls_mutable() = engine_->walls();  // the targets and controls the driver and the boundary set
  domain_->step();
  dem::domain::follow(*engine_, domain_->walls(), domain_->time(), domain_->step_count(), domain_->energy());
  spheres_current_ = contacts_current_ = false;
}

void RankedEngine::gather(bool contacts) {
  if (!domain_ || (contacts ? contacts_current_ : spheres_current_)) return;
  if (contacts) {
    std::vector<dem::Wall> walls = engine_->walls();  // with what the driver set since the last step
    engine_ = std::make_unique<dem::Engine>(domain_->whole());
    engine_->walls() = std::move(walls);
    contacts_current_ = true;
  } else {
    domain_->gather_motion(engine_->spheres_mutable());
  }
  spheres_current_ = true;
}

void RankedEngine::gather_spheres(const std::vector<Eigen::Index>& which) {
  if (!domain_ || spheres_current_) return;
  if (which != asked_ || domain_->redistributions() != asked_at_build_) {
    // This rank's own copies of them, in the whole run's order (the domain's local order is that too).
    const auto& global = domain_->local_indices();
    const auto& own = domain_->own_mask();
    own_asked_.clear();
    for (std::size_t l = 0; l < global.size(); ++l)
      if (own[l] && std::binary_search(which.begin(), which.end(), static_cast<Eigen::Index>(global[l])))
        own_asked_.push_back(static_cast<std::int32_t>(l));
    asked_ = which;
    asked_at_build_ = domain_->redistributions();
  }
  domain_->gather_motion_of(engine_->spheres_mutable(), own_asked_);
}

void RankedEngine::set_material(const dem::Material& m) {
  engine_->set_material(m);
  if (domain_) domain_->set_material(m);
}

void RankedEngine::set_external_loads() {
  if (domain_) domain_->set_external_loads(engine_->spheres());
}

void RankedEngine::set_velocities(const std::vector<Eigen::Index>& which, const Vec3& velocity, const Vec3& spin) {
  dem::Spheres& s = engine_->spheres_mutable();
  for (const Eigen::Index i : which) s.velocity.col(i) = velocity, s.angular_velocity.col(i) = spin;
  if (domain_) domain_->set_velocities(std::vector<std::int32_t>(which.begin(), which.end()), velocity, spin);
}

void RankedEngine::reset_reference() {
  gather(false);  // the reference is the state now
  engine_->spheres_mutable().reset_reference();
  if (domain_) domain_->reset_reference();
}

void RankedEngine::reset_energy() {
  engine_->reset_energy();
  if (domain_) domain_->reset_energy(engine_->energy());
}

RankedEngine::Events RankedEngine::events(double checkpoint_seconds, std::chrono::steady_clock::time_point last) const {
  int e[2] = {pending_stop_signal(), writer_ && checkpoint_seconds > 0 &&
                                         std::chrono::duration<double>(std::chrono::steady_clock::now() - last).count() > checkpoint_seconds};
  agree(e);
  return {e[0], e[1] != 0};
}

void RankedEngine::agree(std::span<int> values) const {
  if (domain_) MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_INT, MPI_MAX, MPI_COMM_WORLD);
}

}  // namespace gh::scenario
