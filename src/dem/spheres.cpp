#include "dem/spheres.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace gh::dem {

void Spheres::reset_reference() {
  reference_position = position;
  rotation.setZero();
}

namespace {

// Interleaves the low 21 bits of x, y, z into a 63-bit Morton code.
std::uint64_t morton(std::uint64_t x, std::uint64_t y, std::uint64_t z) {
  auto spread = [](std::uint64_t v) {
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffULL;
    v = (v | v << 16) & 0x1f0000ff0000ffULL;
    v = (v | v << 8) & 0x100f00f00f00f00fULL;
    v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
    v = (v | v << 2) & 0x1249249249249249ULL;
    return v;
  };
  return spread(x) | spread(y) << 1 | spread(z) << 2;
}

template <class M>
M permute_columns(const M& m, const std::vector<Eigen::Index>& order) {
  M out(m.rows(), m.cols());
  for (std::size_t k = 0; k < order.size(); ++k) out.col(static_cast<Eigen::Index>(k)) = m.col(order[k]);
  return out;
}

}  // namespace

Spheres sort_spatially(const Spheres& s) {
  const Eigen::Index n = static_cast<Eigen::Index>(s.size());
  if (n == 0) return s;
  const double cell = 2.0 * s.radius.maxCoeff();
  const Vec3 lo = s.position.rowwise().minCoeff();
  std::vector<std::uint64_t> key(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vec3 c = ((s.position.col(i) - lo) / cell).array().floor();
    key[static_cast<std::size_t>(i)] = morton(static_cast<std::uint64_t>(c[0]), static_cast<std::uint64_t>(c[1]),
                                              static_cast<std::uint64_t>(c[2]));
  }
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](Eigen::Index a, Eigen::Index b) { return key[static_cast<std::size_t>(a)] < key[static_cast<std::size_t>(b)]; });
  Spheres out;
  for (auto i : order) {
    out.id.push_back(s.id[static_cast<std::size_t>(i)]);
    out.driven.push_back(s.driven[static_cast<std::size_t>(i)]);
  }
  Eigen::Matrix<double, 3, Eigen::Dynamic> scalars(3, n);
  scalars << s.radius.transpose(), s.mass.transpose(), s.inertia.transpose();
  scalars = permute_columns(scalars, order);
  out.radius = scalars.row(0).transpose();
  out.mass = scalars.row(1).transpose();
  out.inertia = scalars.row(2).transpose();
  out.position = permute_columns(s.position, order);
  out.velocity = permute_columns(s.velocity, order);
  out.angular_velocity = permute_columns(s.angular_velocity, order);
  out.orientation = permute_columns(s.orientation, order);
  out.rotation = permute_columns(s.rotation, order);
  out.reference_position = permute_columns(s.reference_position, order);
  out.force = permute_columns(s.force, order);
  out.torque = permute_columns(s.torque, order);
  out.external_force = permute_columns(s.external_force, order);
  out.external_torque = permute_columns(s.external_torque, order);
  return out;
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
