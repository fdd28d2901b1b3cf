#include "hhd/affine.hpp"

#include <Eigen/Dense>

#include "core/error.hpp"

namespace gh::hhd {

AffineFit fit_affine(const Eigen::MatrixXd& points, const Eigen::MatrixXd& displacement) {
  const Eigen::Index d = points.rows();
  // Centre the coordinates first: the normal equations are then well conditioned whatever the origin.
  const Eigen::VectorXd mean_x = points.rowwise().mean();
  const Eigen::VectorXd mean_d = displacement.rowwise().mean();
  const Eigen::MatrixXd x = points.colwise() - mean_x;
  const Eigen::MatrixXd u = displacement.colwise() - mean_d;
  const Eigen::MatrixXd xxt = x * x.transpose();
  Eigen::LDLT<Eigen::MatrixXd> ldlt(xxt);
  if (ldlt.info() != Eigen::Success || ldlt.rcond() < 1e-12)
    throw InputError("affine fit: the points do not span " + std::to_string(d) + " dimensions");
  AffineFit fit;
  fit.gradient = ldlt.solve(x * u.transpose()).transpose();  // G = U Xᵀ (X Xᵀ)⁻¹
  fit.translation = mean_d - fit.gradient * mean_x;
  return fit;
}

Eigen::MatrixXd subtract_affine(const Eigen::MatrixXd& points, const Eigen::MatrixXd& displacement, const AffineFit& fit) {
  return (displacement - fit.gradient * points).colwise() - fit.translation;
}

}  // namespace gh::hhd
