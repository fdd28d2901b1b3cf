#pragma once
// Best-fit affine displacement d(x) ≈ G x + c (least squares over the nodes), for the optional
// subtraction of the homogeneous deformation before the decomposition.
#include <Eigen/Core>

namespace gh::hhd {

struct AffineFit {
  Eigen::MatrixXd gradient;     // dim × dim: G, the mean displacement gradient
  Eigen::VectorXd translation;  // dim: c
};

// Throws InputError if the points do not span dim dimensions.
AffineFit fit_affine(const Eigen::MatrixXd& points, const Eigen::MatrixXd& displacement);

// displacement − (G x + c) at every point.
Eigen::MatrixXd subtract_affine(const Eigen::MatrixXd& points, const Eigen::MatrixXd& displacement, const AffineFit& fit);

}  // namespace gh::hhd
