#pragma once
// Which field the HHD decomposes, and the surrogates of its null model (issue 17).
//
//   raw     the grains' displacement increments as they are (the paper's field; the default);
//   affine  minus the best-fit affine field G x + c (hhd/affine.hpp);
//   local   minus a Gaussian mean over the true grains, taken of the field less its best-fit affine
//           part T: f = (d − T) − M_σ[d − T], with M_σ[g](x_i) = Σ_j w_ij g_j / Σ_j w_ij,
//           w_ij = exp(−|x_i − x_j|²/(2σ²)) for |x_i − x_j| < 3σ (cell list, O(N) for a packing).
//           Why T first: a plain Gaussian mean of an affine field G x near the specimen's faces is
//           G x̄_w, the field at the weights' centroid, which lies inside; d − M_σ[d] would then be
//           G (x − x̄_w) ≠ 0 along every face, a spurious σ-wide structure. With T removed first an
//           affine field gives f = 0 everywhere, and inside the specimen M_σ[T] = T anyway, so the
//           result differs from d − M_σ[d] only within about 3σ of the faces.
//
// The padding (virtual nodes) is built from the field that is decomposed, so an affine or local
// field is padded after the subtraction: a Gaussian average of an affine field is not affine near
// the specimen's edges, which puts a specimen-scale saddle into v_z when the raw field is padded.
//
// Null model. A surrogate keeps the field's large-scale trend and destroys the spatial arrangement
// of what is left: with T(x) = G x + c the best-fit affine field of the decomposed field f,
//   s_k(x_i) = T(x_i) + (f − T)(x_π_k(i)),
// π_k a random permutation of the true grains (Fisher–Yates on a 64-bit Mersenne twister seeded
// with seed + k: the same surrogates on every platform and thread count). Vortices of the field are
// coherent arrangements of its fluctuations; in a surrogate the same fluctuations sit at random, so
// the extrema a surrogate shows are what noise of that distribution produces after the padding,
// the mesh and the Poisson solve.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>

namespace gh::hhd {

enum class FieldKind { raw, affine, local };
std::string_view field_name(FieldKind kind);  // "raw", "affine", "local"
FieldKind parse_field(std::string_view text);  // InputError for anything else

struct FieldOptions {
  FieldKind kind = FieldKind::raw;
  // σ of the local mean [m]; 0: 5·d50 of the radii (the paper's averaging cell, 5 mean diameters),
  // which needs radii (InputError otherwise).
  double local_sigma = 0;
};

// The mass-median diameter of spheres of these radii (the d50 of a grading curve by mass).
// InputError if empty or a radius is not positive.
double mass_median_diameter(const Eigen::VectorXd& radii);

// m(x_i) of the header for every point (dim × N); InputError if sigma ≤ 0 or not finite.
Eigen::MatrixXd local_gaussian_mean(const Eigen::MatrixXd& points, const Eigen::MatrixXd& displacement, double sigma);

// The field to decompose. `sigma_used` (local only) receives the σ actually used.
Eigen::MatrixXd prepare_field(const Eigen::MatrixXd& points, const Eigen::MatrixXd& displacement,
                              const Eigen::VectorXd& radii, const FieldOptions& options, double* sigma_used = nullptr);

// Surrogate k of the field f at the points (header; the trend fitted once by the caller).
struct SurrogateModel {
  Eigen::MatrixXd trend;        // T(x_i), dim × N
  Eigen::MatrixXd fluctuation;  // f − T, dim × N
  std::uint64_t seed = 0;
};
SurrogateModel surrogate_model(const Eigen::MatrixXd& points, const Eigen::MatrixXd& field, std::uint64_t seed);
Eigen::MatrixXd surrogate(const SurrogateModel& model, int k);

}  // namespace gh::hhd
