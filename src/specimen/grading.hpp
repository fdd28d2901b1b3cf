#pragma once
// Grain sizes from a sieve (mass-based) grading curve.
//
// A grading curve F(d) gives the MASS fraction of grains with diameter ≤ d, as a sieve analysis
// does. It is piecewise linear between the points (d_k, F_k), F rising from 0 at d_min to 1 at
// d_max. The paper's "linear grain distribution curve" 1.25–3.75 mm is the two-point curve
// {(1.25 mm, 0), (3.75 mm, 1)}: F is linear in d, so d50 (by mass) = 2.5 mm.
//
// Number versus mass. With constant grain density the mass density of diameters is
// f_m(d) = dF/dd (constant on each segment) and a grain of diameter d weighs ∝ d³, so the NUMBER
// density is f_n(d) ∝ f_m(d)/d³. On a segment [a, b] with slope c = (F_b − F_a)/(b − a) the number
// weight is c·∫_a^b d⁻³ dd = c·(a⁻² − b⁻²)/2, and the number CDF inside it is
// G(d) = (a⁻² − d⁻²)/(a⁻² − b⁻²), inverted as d = (a⁻² − u·(a⁻² − b⁻²))^(−1/2).
// Drawing by number from f_n therefore yields a set whose MASS distribution follows F. (Drawing
// diameters uniformly in [d_min, d_max] instead would make F linear by number: many more large
// grains by mass, about half as many spheres in the same volume.)
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace gh::specimen {

struct GradingPoint {
  double diameter;  // d [m]
  double passing;   // F(d): mass fraction finer than d [-], 0..1
};

class GradingCurve {
 public:
  // Validates: ≥ 2 points, diameters positive and strictly increasing, passing within [0, 1],
  // non-decreasing, 0 at the first point and 1 at the last. Throws InputError listing the problem.
  explicit GradingCurve(std::vector<GradingPoint> points);
  // The two-point curve linear in mass between d_min and d_max (InputError if d_min ≥ d_max or ≤ 0).
  static GradingCurve linear(double d_min, double d_max);

  const std::vector<GradingPoint>& points() const { return pts_; }
  double d_min() const { return pts_.front().diameter; }
  double d_max() const { return pts_.back().diameter; }
  // Mass passing F(d), clamped to 0 below d_min and 1 above d_max.
  double mass_passing(double d) const;
  // Diameter at mass fraction f (e.g. 0.5: d50), inverse of F.
  double diameter_at_mass(double f) const;
  // Number fraction finer than d, G(d) (see above).
  double number_passing(double d) const;
  // Inverse of G: the diameter at number fraction u ∈ [0, 1].
  double diameter_at_number(double u) const;
  // Mean grain volume E[π d³/6] under the number distribution [m³].
  double mean_grain_volume() const;
  // Mean area of the grains' central sections E[π d²/4] (a layer of spheres in 2D) [m²].
  double mean_grain_area() const;

 private:
  std::vector<GradingPoint> pts_;
  std::vector<double> number_cdf_;  // G at each point
};

struct GradingSample {
  Eigen::VectorXd diameters;  // [m], in random order
  double solid = 0.0;         // Σ π d³/6 [m³] (dimension 3) or Σ π d²/4 [m²] (dimension 2)
};

// Draws diameters until their solid volume (dimension 3), or in 2D the area of their central
// sections, reaches `target`, reproducibly for a seed. The grading stays a mass grading of spheres
// in 2D (a layer of spheres: d50 by mass as in 3D); only the count follows the area.
// Stratified inverse-transform sampling: the expected count n = target/E[v] is computed first, the
// number-CDF is cut into n equal strata and one uniform draw (std::mt19937_64 seeded with `seed`)
// is taken in each, then the diameters are shuffled (Fisher–Yates with the same generator). Spheres
// are added or dropped at the end so that the total volume is the closest to the target. Compared
// with independent draws this keeps the random character but makes the mass-passing curve follow
// the target to O(1/n) instead of O(1/√n).
GradingSample draw_grading(const GradingCurve& curve, double target, std::uint64_t seed, int dimension = 3);

// Largest |F_generated(d) − F_target(d)| over all diameters, as a fraction of mass (×100 for %).
// F_generated jumps at each drawn diameter; both sides of every jump and every curve point are
// checked, which is where the maximum of the difference of a step function and a piecewise-linear
// one lies.
double grading_deviation(const GradingCurve& curve, const Eigen::VectorXd& diameters);

// Mass-passing curve of a set of diameters at the given sieve sizes.
std::vector<double> mass_passing(const Eigen::VectorXd& diameters, const std::vector<double>& sieves);

}  // namespace gh::specimen
