#include "scenario/lateral_boundary.hpp"

#include <algorithm>
#include <stdexcept>

namespace gh::scenario {

ServoWalls::ServoWalls(std::vector<int> axes, double confining_stress, double gain, double integral_steps, Vec3 max_speed,
                       dem::WallMaterial material)
    : axes_(std::move(axes)), sigma_c_(confining_stress), gain_(gain), integral_steps_(integral_steps), max_speed_(max_speed),
      material_(material) {
  for (int a : axes_)
    if (a < 0 || a > 2 || a == 1) throw std::invalid_argument("ServoWalls: lateral axes are x (0) and z (2)");
}

void ServoWalls::add_walls(const Box& box, std::vector<dem::Wall>& walls) {
  for (int a : axes_)
    for (int high = 0; high < 2; ++high) {
      dem::Wall w;
      w.axis = a;
      w.side = high ? -1 : +1;
      w.position = high ? box.hi[a] : box.lo[a];
      w.material = material_;  // frictionless (the paper)
      w.control = dem::Wall::Control::Velocity;  // speed set by before_step()
      w.target_force = sigma_c_ * face_area(box, a);
      (high ? high_[a] : low_[a]) = static_cast<int>(walls.size());
      walls.push_back(w);
    }
}

void ServoWalls::before_step(dem::Engine& engine, const Box& current) {
  auto& walls = engine.walls();
  const double dt = engine.params().dt;
  for (int a : axes_) {
    const double target = sigma_c_ * face_area(current, a);
    const double max_step = max_speed_[a] * dt;
    for (int high = 0; high < 2; ++high) {
      dem::Wall& w = walls[static_cast<std::size_t>(high ? high_[a] : low_[a])];
      w.target_force = target;
      double& drift = drift_[2 * a + high];
      double out;  // outward displacement this step [m]
      if (w.stiffness > 0.0) {
        const double e = (w.normal_force - target) / w.stiffness;
        drift = std::clamp(drift + gain_ * e / integral_steps_, -max_step, max_step);
        out = gain_ * e + drift;
      } else {
        drift = 0.0;
        out = -max_step;  // not touching: approach the specimen
      }
      out = std::clamp(out, -max_step, max_step);
      w.velocity = -w.side * out / dt;
    }
  }
}

void ServoWalls::extents(const dem::Engine& engine, Box& box) const {
  const auto& walls = engine.walls();
  for (int a : axes_) {
    box.lo[a] = walls[static_cast<std::size_t>(low_[a])].position;
    box.hi[a] = walls[static_cast<std::size_t>(high_[a])].position;
  }
}

double ServoWalls::stress(const dem::Engine& engine, int axis, const Box& current) const {
  if (low_[axis] < 0) throw std::invalid_argument("ServoWalls::stress: axis not controlled by these walls");
  const auto& walls = engine.walls();
  const double f = 0.5 * (walls[static_cast<std::size_t>(low_[axis])].normal_force + walls[static_cast<std::size_t>(high_[axis])].normal_force);
  return f / face_area(current, axis);
}

std::string ServoWalls::containment_problem(const dem::Engine& engine) const {
  const auto& walls = engine.walls();
  const auto& s = engine.spheres();
  for (int a : axes_) {
    const double lo = walls[static_cast<std::size_t>(low_[a])].position, hi = walls[static_cast<std::size_t>(high_[a])].position;
    for (Eigen::Index i = 0; i < s.position.cols(); ++i)
      if (s.position(a, i) < lo - s.radius[i] || s.position(a, i) > hi + s.radius[i])
        return "sphere " + std::to_string(s.id[static_cast<std::size_t>(i)]) + " is behind the servo wall normal to axis " +
               std::to_string(a);
  }
  return {};
}

// The wall indices come from add_walls() on the same scenario; only the integral terms evolve.
void ServoWalls::save(ArchiveWriter& out) const {
  out.put_tag("servo-walls");
  for (double d : drift_) out.put(d);
}

void ServoWalls::load(ArchiveReader& in) {
  in.expect_tag("servo-walls");
  for (double& d : drift_) d = in.get_double();
}

}  // namespace gh::scenario
