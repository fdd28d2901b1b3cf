#pragma once
// Manufactured fields with known Helmholtz–Hodge parts on the unit box, sampled at cell centroids.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <functional>

#include "mesh/simplex_mesh.hpp"

namespace gh::test {

using Field = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

inline Eigen::MatrixXd sample_at_centroids(const mesh::SimplexMesh& m, const Field& f) {
  Eigen::MatrixXd out(m.dim, m.cell_count());
  for (Eigen::Index t = 0; t < m.cell_count(); ++t) {
    Eigen::VectorXd c = Eigen::VectorXd::Zero(m.dim);
    for (int k = 0; k <= m.dim; ++k) c += m.points.col(m.cells(k, t));
    out.col(t) = f(c / (m.dim + 1));
  }
  return out;
}

// ‖a − b‖_M / ‖b‖_M with the cell volumes as weights.
inline double relative_error(const Eigen::VectorXd& vol, const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  double num = 0, den = 0;
  for (Eigen::Index t = 0; t < vol.size(); ++t) {
    num += vol(t) * (a.col(t) - b.col(t)).squaredNorm();
    den += vol(t) * b.col(t).squaredNorm();
  }
  return std::sqrt(num / den);
}
// ‖a‖_M / ‖ref‖_M.
inline double relative_norm(const Eigen::VectorXd& vol, const Eigen::MatrixXd& a, const Eigen::MatrixXd& ref) {
  const double na = vol.dot(a.colwise().squaredNorm().transpose());
  const double nr = vol.dot(ref.colwise().squaredNorm().transpose());
  return std::sqrt(na / nr);
}

constexpr double pi = 3.14159265358979323846;

// 3D: ∇φ with φ = sin πx sin πy sin πz (φ = 0 on ∂Ω).
inline Eigen::VectorXd grad_phi3(const Eigen::VectorXd& x) {
  const double sx = std::sin(pi * x(0)), sy = std::sin(pi * x(1)), sz = std::sin(pi * x(2));
  const double cx = std::cos(pi * x(0)), cy = std::cos(pi * x(1)), cz = std::cos(pi * x(2));
  return pi * Eigen::Vector3d(cx * sy * sz, sx * cy * sz, sx * sy * cz);
}
// 3D: ∇×(0,0,ψ), ψ = sin πx sin πy: tangential on every face, but its potential is normal and
// non-zero on the z-faces — the boundary-condition trap of docs/hhd.md.
inline Eigen::VectorXd wall_curl3(const Eigen::VectorXd& x) {
  const double sx = std::sin(pi * x(0)), sy = std::sin(pi * x(1));
  const double cx = std::cos(pi * x(0)), cy = std::cos(pi * x(1));
  return Eigen::Vector3d(pi * sx * cy, -pi * cx * sy, 0.0);
}
// 3D: ∇×A with A = b(|x−c|) e, b(r) = (1 − r²/ρ²)⁴ for r < ρ: divergence-free and compactly supported
// in the ball of radius ρ = 0.35 around the centre, with e = (1,2,3)/√14.
inline Eigen::VectorXd bump_curl3(const Eigen::VectorXd& x) {
  const Eigen::Vector3d c(0.5, 0.5, 0.5), e = Eigen::Vector3d(1, 2, 3).normalized();
  const double rho = 0.35;
  const Eigen::Vector3d y = Eigen::Vector3d(x) - c;
  const double q = 1 - y.squaredNorm() / (rho * rho);
  if (q <= 0) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d grad_b = 4 * q * q * q * (-2.0 / (rho * rho)) * y;
  return grad_b.cross(e);  // ∇×(b e) = ∇b × e
}
// 3D harmonic: a constant plus ∇(x² − y²).
inline Eigen::VectorXd harmonic3(const Eigen::VectorXd& x) {
  return Eigen::Vector3d(1.0 + 2 * x(0), 0.5 - 2 * x(1), -0.3);
}

// 2D: ∇φ, φ = sin πx sin πy (φ = 0 on ∂Ω).
inline Eigen::VectorXd grad_phi2(const Eigen::VectorXd& x) {
  return pi * Eigen::Vector2d(std::cos(pi * x(0)) * std::sin(pi * x(1)), std::sin(pi * x(0)) * std::cos(pi * x(1)));
}
// 2D: J∇ψ = (∂_yψ, −∂_xψ) with ψ = b(|x − c|), b as above (ρ = 0.35): compactly supported vortex.
inline Eigen::VectorXd bump_curl2(const Eigen::VectorXd& x) {
  const Eigen::Vector2d y = Eigen::Vector2d(x) - Eigen::Vector2d(0.5, 0.5);
  const double rho = 0.35, q = 1 - y.squaredNorm() / (rho * rho);
  if (q <= 0) return Eigen::Vector2d::Zero();
  const Eigen::Vector2d g = 4 * q * q * q * (-2.0 / (rho * rho)) * y;
  return Eigen::Vector2d(g.y(), -g.x());
}
// 2D: J∇ψ for ψ = sin πx sin πy (ψ = 0 on ∂Ω, flow tangential to the walls).
inline Eigen::VectorXd wall_curl2(const Eigen::VectorXd& x) {
  const Eigen::Vector2d g = grad_phi2(x);
  return Eigen::Vector2d(g.y(), -g.x());
}
inline Eigen::VectorXd harmonic2(const Eigen::VectorXd& x) { return Eigen::Vector2d(0.7 + 2 * x(0), -0.4 - 2 * x(1)); }

}  // namespace gh::test
