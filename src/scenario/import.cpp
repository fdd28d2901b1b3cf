#include "scenario/import.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include "core/error.hpp"
#include "dem/material.hpp"
#include "scenario/output.hpp"

namespace gh::scenario {

void write_imported_snapshot(const std::filesystem::path& csv, const specimen::DumpFrame& frame,
                             const specimen::DumpFrame& reference) {
  const auto n = static_cast<Eigen::Index>(frame.size());
  std::unordered_map<std::int64_t, Eigen::Index> in_reference;
  for (std::size_t i = 0; i < reference.size(); ++i) in_reference.emplace(reference.id[i], static_cast<Eigen::Index>(i));
  if (reference.size() != frame.size())
    throw InputError("the frame of timestep " + std::to_string(frame.timestep) + " has " + std::to_string(frame.size()) +
                     " spheres, the reference frame (timestep " + std::to_string(reference.timestep) + ") " +
                     std::to_string(reference.size()) + ": both must hold the same spheres");
  Vec3Array start(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto it = in_reference.find(frame.id[static_cast<std::size_t>(i)]);
    if (it == in_reference.end())
      throw InputError("sphere id " + std::to_string(frame.id[static_cast<std::size_t>(i)]) + " of timestep " +
                       std::to_string(frame.timestep) + " is not in the reference frame (timestep " +
                       std::to_string(reference.timestep) + ")");
    if (std::abs(reference.radius[it->second] - frame.radius[i]) > 1e-9 * frame.radius[i])
      throw InputError("sphere id " + std::to_string(frame.id[static_cast<std::size_t>(i)]) + " has radius " +
                       std::to_string(frame.radius[i]) + " m at timestep " + std::to_string(frame.timestep) + " and " +
                       std::to_string(reference.radius[it->second]) + " m in the reference frame");
    start.col(i) = reference.position.col(it->second);
  }
  // The writer's sphere arrays: the density only sets masses, which a snapshot does not hold.
  dem::Spheres s = dem::make_spheres(frame.position, frame.radius, dem::Material{}.density);
  s.id = frame.id;
  if (frame.has_velocity) s.velocity = frame.velocity;
  if (frame.has_angular_velocity) s.angular_velocity = frame.angular_velocity;
  s.reference_position = start;
  const std::vector<int> contacts(static_cast<std::size_t>(n), 0);
  std::vector<std::size_t> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return frame.id[a] < frame.id[b]; });
  SnapshotView v;
  v.eps1 = 0.0;
  v.step = frame.timestep;
  v.box = frame.box;
  v.spheres = &s;
  v.contacts = &contacts;
  v.window_start = &start;
  v.id_order = &order;
  v.window_steps = frame.timestep - reference.timestep;
  write_snapshot_csv(csv, v);
}

specimen::DumpFrame frame_before_by_velocity(const specimen::DumpFrame& frame, double dt) {
  if (!frame.has_velocity)
    throw InputError("increments from velocities: the frame of timestep " + std::to_string(frame.timestep) + " has no velocities");
  if (!(dt > 0) || !std::isfinite(dt)) throw InputError("increments from velocities: dt must be a positive time in s");
  specimen::DumpFrame before = frame;
  before.position = frame.position - dt * frame.velocity;
  return before;
}

}  // namespace gh::scenario
