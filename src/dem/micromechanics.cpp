#include "dem/micromechanics.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace gh::dem {

namespace {

// −(x_c − x_p) ⊗ f_c of the contact for sphere p (the force on p: +f on b, −f on a).
Eigen::Matrix3d term(const Vec3Array& x, const ContactForce& c, std::int32_t p) {
  const Eigen::Vector3d f = c.wall() || p == c.b ? c.force : Eigen::Vector3d(-c.force);
  const Eigen::Vector3d arm = c.point - x.col(p);
  return -arm * f.transpose();
}

Eigen::Matrix3d sym(const Eigen::Matrix3d& m) { return 0.5 * (m + m.transpose()); }

}  // namespace

Eigen::Matrix3d love_weber_stress(const Vec3Array& s, const std::vector<ContactForce>& contacts, double volume) {
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (const ContactForce& c : contacts) {
    sum += term(s, c, c.a);
    if (!c.wall()) sum += term(s, c, c.b);
  }
  return sym(sum) / volume;
}

Eigen::Matrix<double, 9, Eigen::Dynamic> sphere_stresses(const Vec3Array& s, const Eigen::VectorXd& radii,
                                                         const std::vector<ContactForce>& contacts) {
  const Eigen::Index n = s.cols();
  Eigen::Matrix<double, 9, Eigen::Dynamic> out = Eigen::Matrix<double, 9, Eigen::Dynamic>::Zero(9, n);
  auto add = [&](std::int32_t p, const Eigen::Matrix3d& m) {
    const double v = 4.0 / 3.0 * M_PI * std::pow(radii[p], 3);
    const Eigen::Matrix3d t = sym(m) / v;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) out(3 * i + j, p) += t(i, j);
  };
  for (const ContactForce& c : contacts) {
    add(c.a, term(s, c, c.a));
    if (!c.wall()) add(c.b, term(s, c, c.b));
  }
  return out;
}

Eigen::Matrix3d fabric_tensor(const std::vector<ContactForce>& contacts) {
  Eigen::Matrix3d f = Eigen::Matrix3d::Zero();
  long n = 0;
  for (const ContactForce& c : contacts) {
    if (c.wall()) continue;
    f += c.normal * c.normal.transpose();
    ++n;
  }
  return n ? Eigen::Matrix3d(f / static_cast<double>(n)) : f;
}

double fabric_anisotropy(const Eigen::Matrix3d& fabric, int dimension) {
  if (dimension == 2) {
    const Eigen::Vector2d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(fabric.topLeftCorner<2, 2>()).eigenvalues();
    return 4.0 * (ev(1) - ev(0));
  }
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(fabric).eigenvalues();  // ascending
  return 7.5 * (ev(2) - ev(0));
}

}  // namespace gh::dem
