#include "dem/spheres.hpp"

#include <cmath>

namespace gh::dem {

void Spheres::reset_reference() {
  reference_position = position;
  rotation.setZero();
}

Spheres make_spheres(const Vec3Array& centres, const Eigen::VectorXd& radii, double density) {
  Spheres s;
  const Eigen::Index n = centres.cols();
  s.id.resize(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) s.id[static_cast<std::size_t>(i)] = i;
  s.radius = radii;
  s.mass = (4.0 / 3.0 * M_PI * density) * radii.array().cube();
  s.inertia = 0.4 * s.mass.array() * radii.array().square();
  s.position = centres;
  s.velocity = Vec3Array::Zero(3, n);
  s.angular_velocity = Vec3Array::Zero(3, n);
  s.orientation = Eigen::Matrix4Xd::Zero(4, n);
  s.orientation.row(0).setOnes();
  s.rotation = Vec3Array::Zero(3, n);
  s.reference_position = centres;
  s.force = Vec3Array::Zero(3, n);
  s.torque = Vec3Array::Zero(3, n);
  s.external_force = Vec3Array::Zero(3, n);
  s.external_torque = Vec3Array::Zero(3, n);
  s.driven.assign(static_cast<std::size_t>(n), 0);
  return s;
}

}  // namespace gh::dem
