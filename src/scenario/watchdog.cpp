#include "scenario/watchdog.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace gh::scenario {

void check_health(const dem::Engine& engine, const WatchdogSpec& limits, bool shearing, const std::string& at) {
  const auto& s = engine.spheres();
  for (Eigen::Index i = 0; i < s.position.cols(); ++i)
    if (!s.position.col(i).allFinite() || !s.velocity.col(i).allFinite() || !s.angular_velocity.col(i).allFinite())
      throw RuntimeFailure("watchdog: NaN or Inf in the position or velocity of sphere " + std::to_string(s.id[static_cast<std::size_t>(i)]) +
                           at + ": the time step is too large for the contact stiffness (lower engine.time_step_factor)");
  const auto& pc = engine.pair_contacts();
  for (std::size_t k = 0; k < pc.size(); ++k) {
    if (!pc.touching[k]) continue;
    const auto a = static_cast<Eigen::Index>(pc.pair[k].a), b = static_cast<Eigen::Index>(pc.pair[k].b);
    const double overlap = s.radius[a] + s.radius[b] - (s.position.col(b) - s.position.col(a)).norm();
    const double rel = overlap / std::min(s.radius[a], s.radius[b]);
    if (rel > limits.max_overlap)
      throw RuntimeFailure("watchdog: spheres " + std::to_string(s.id[static_cast<std::size_t>(a)]) + " and " +
                           std::to_string(s.id[static_cast<std::size_t>(b)]) + " overlap by " + std::to_string(100 * rel) +
                           " % of the smaller radius" + at + " (limit watchdog.max_overlap = " +
                           std::to_string(100 * limits.max_overlap) +
                           " %): loading too fast or time step too large (lower test.inertial_number or engine.time_step_factor)");
  }
  if (!shearing) return;
  const dem::Energy en = engine.stored_energy();
  if (en.kinetic() > limits.max_kinetic_ratio * en.elastic())
    throw RuntimeFailure("watchdog: kinetic energy " + std::to_string(en.kinetic()) + " J exceeds " +
                         std::to_string(limits.max_kinetic_ratio) + " x the elastic energy " + std::to_string(en.elastic()) +
                         " J" + at + ": the test is no longer quasi-static (loading too fast: lower test.inertial_number or strain_rate)");
}

std::string sphere_outside(const dem::Spheres& s, const Box& b, const std::vector<int>& walls_on) {
  for (const int a : walls_on)
    for (Eigen::Index i = 0; i < s.position.cols(); ++i)
      if (s.position(a, i) < b.lo[a] - s.radius[i] || s.position(a, i) > b.hi[a] + s.radius[i])
        return "sphere " + std::to_string(s.id[static_cast<std::size_t>(i)]) + " is behind the wall normal to axis " + std::to_string(a);
  return {};
}

}  // namespace gh::scenario
