#include "hhd/field.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "hhd/affine.hpp"

namespace gh::hhd {

std::string_view field_name(FieldKind kind) {
  switch (kind) {
    case FieldKind::raw: return "raw";
    case FieldKind::affine: return "affine";
    case FieldKind::local: return "local";
  }
  return "raw";
}

FieldKind parse_field(std::string_view text) {
  if (text == "raw") return FieldKind::raw;
  if (text == "affine") return FieldKind::affine;
  if (text == "local") return FieldKind::local;
  throw InputError("field must be raw, affine or local, not '" + std::string(text) + "'");
}

double mass_median_diameter(const Eigen::VectorXd& radii) {
  if (radii.size() == 0) throw InputError("d50: no radii");
  std::vector<double> r(radii.data(), radii.data() + radii.size());
  for (const double x : r)
    if (!(x > 0) || !std::isfinite(x)) throw InputError("d50: radii must be positive and finite");
  std::sort(r.begin(), r.end());
  double total = 0;
  for (const double x : r) total += x * x * x;
  // The diameter below which half of the mass lies (linear between the two spheres that straddle it).
  double below = 0;
  for (std::size_t k = 0; k < r.size(); ++k) {
    const double m = r[k] * r[k] * r[k];
    if (below + m >= 0.5 * total) {
      if (k == 0) return 2 * r[0];
      const double t = (0.5 * total - below) / m;
      return 2 * (r[k - 1] + t * (r[k] - r[k - 1]));
    }
    below += m;
  }
  return 2 * r.back();
}

Eigen::MatrixXd local_gaussian_mean(const Eigen::MatrixXd& points, const Eigen::MatrixXd& displacement, double sigma) {
  if (!(sigma > 0) || !std::isfinite(sigma)) throw InputError("local mean: sigma must be a positive length in metres");
  const Eigen::Index d = points.rows(), n = points.cols();
  if (displacement.rows() != d || displacement.cols() != n) throw InputError("local mean: displacement must match the points");
  const double cut = 3 * sigma, cut2 = cut * cut, inv2s2 = 1.0 / (2 * sigma * sigma);
  // Cell list of edge `cut`: the neighbours of a point lie in its own and the adjacent cells.
  const Eigen::VectorXd lo = points.rowwise().minCoeff();
  Eigen::Vector3i dims = Eigen::Vector3i::Ones();
  for (Eigen::Index a = 0; a < d; ++a)
    dims(a) = std::max(1, static_cast<int>(std::floor((points.row(a).maxCoeff() - lo(a)) / cut)) + 1);
  // A σ far below the spacing would make the cell grid larger than the point set: cap it (the
  // result is the same, only the cell list is coarser than needed).
  while (static_cast<double>(dims.prod()) > 8.0 * static_cast<double>(n) + 64) dims = (dims.array() + 1) / 2;
  Eigen::Vector3d edge = Eigen::Vector3d::Constant(cut);
  for (Eigen::Index a = 0; a < d; ++a)
    edge(a) = std::max(cut, (points.row(a).maxCoeff() - lo(a)) / dims(a) * (1 + 1e-12));
  auto cell_of = [&](Eigen::Index i) {
    Eigen::Vector3i c = Eigen::Vector3i::Zero();
    for (Eigen::Index a = 0; a < d; ++a) c(a) = std::min(dims(a) - 1, static_cast<int>((points(a, i) - lo(a)) / edge(a)));
    return c;
  };
  auto index = [&](const Eigen::Vector3i& c) { return (static_cast<std::size_t>(c.z()) * dims.y() + c.y()) * dims.x() + c.x(); };
  std::vector<std::size_t> start(static_cast<std::size_t>(dims.prod()) + 1, 0);
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
  std::vector<std::size_t> cell(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) ++start[(cell[static_cast<std::size_t>(i)] = index(cell_of(i))) + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (Eigen::Index i = 0; i < n; ++i) order[fill[cell[static_cast<std::size_t>(i)]]++] = i;  // ascending i per cell
  }
  const int reach_x = static_cast<int>(std::ceil(cut / edge.x())), reach_y = d > 1 ? static_cast<int>(std::ceil(cut / edge.y())) : 0,
            reach_z = d > 2 ? static_cast<int>(std::ceil(cut / edge.z())) : 0;
  Eigen::MatrixXd mean(d, n);
#pragma omp parallel for schedule(dynamic, 256)
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3i c = cell_of(i);
    Eigen::VectorXd num = Eigen::VectorXd::Zero(d);
    double den = 0;
    for (int cz = std::max(0, c.z() - reach_z); cz <= std::min(dims.z() - 1, c.z() + reach_z); ++cz)
      for (int cy = std::max(0, c.y() - reach_y); cy <= std::min(dims.y() - 1, c.y() + reach_y); ++cy)
        for (int cx = std::max(0, c.x() - reach_x); cx <= std::min(dims.x() - 1, c.x() + reach_x); ++cx) {
          const std::size_t k = index(Eigen::Vector3i(cx, cy, cz));
          for (std::size_t q = start[k]; q < start[k + 1]; ++q) {
            const Eigen::Index j = order[q];
            const double r2 = (points.col(j) - points.col(i)).squaredNorm();
            if (r2 >= cut2) continue;
            const double w = std::exp(-r2 * inv2s2);
            num += w * displacement.col(j);
            den += w;
          }
        }
    mean.col(i) = num / den;  // den ≥ 1: the point itself
  }
  return mean;
}

Eigen::MatrixXd prepare_field(const Eigen::MatrixXd& points, const Eigen::MatrixXd& displacement, const Eigen::VectorXd& radii,
                              const FieldOptions& options, double* sigma_used) {
  switch (options.kind) {
    case FieldKind::raw: return displacement;
    case FieldKind::affine: return subtract_affine(points, displacement, fit_affine(points, displacement));
    case FieldKind::local: {
      double sigma = options.local_sigma;
      if (sigma == 0) {
        if (radii.size() != points.cols())
          throw InputError("--field local needs --local-sigma, or radii (column r) for its default 5·d50");
        sigma = 5 * mass_median_diameter(radii);
      }
      if (sigma_used) *sigma_used = sigma;
      const Eigen::MatrixXd g = subtract_affine(points, displacement, fit_affine(points, displacement));
      return g - local_gaussian_mean(points, g, sigma);
    }
  }
  return displacement;
}

SurrogateModel surrogate_model(const Eigen::MatrixXd& points, const Eigen::MatrixXd& field, std::uint64_t seed) {
  const AffineFit fit = fit_affine(points, field);
  SurrogateModel m;
  m.fluctuation = subtract_affine(points, field, fit);
  m.trend = field - m.fluctuation;
  m.seed = seed;
  return m;
}

Eigen::MatrixXd surrogate(const SurrogateModel& model, int k) {
  const Eigen::Index n = model.trend.cols();
  std::vector<Eigen::Index> perm(static_cast<std::size_t>(n));
  std::iota(perm.begin(), perm.end(), Eigen::Index{0});
  // Fisher–Yates with the generator's raw output (std::shuffle and the distributions are
  // implementation-defined; this is the same everywhere). The modulo bias is below 2⁻⁴⁰ for N < 2²⁴.
  std::mt19937_64 rng(model.seed + static_cast<std::uint64_t>(k));
  for (Eigen::Index i = n - 1; i > 0; --i)
    std::swap(perm[static_cast<std::size_t>(i)], perm[static_cast<std::size_t>(rng() % static_cast<std::uint64_t>(i + 1))]);
  Eigen::MatrixXd s = model.trend;
  for (Eigen::Index i = 0; i < n; ++i) s.col(i) += model.fluctuation.col(perm[static_cast<std::size_t>(i)]);
  return s;
}

}  // namespace gh::hhd
