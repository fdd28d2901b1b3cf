#include "specimen/grading.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>
#include <sstream>

#include "core/error.hpp"

namespace gh::specimen {

GradingCurve::GradingCurve(std::vector<GradingPoint> points) : pts_(std::move(points)) {
  std::ostringstream err;
  if (pts_.size() < 2) err << "a grading curve needs at least 2 points (got " << pts_.size() << "); ";
  for (std::size_t k = 0; k < pts_.size(); ++k) {
    const auto& p = pts_[k];
    if (!(p.diameter > 0.0) || !std::isfinite(p.diameter)) err << "diameter " << p.diameter << " m of point " << k + 1 << " must be positive; ";
    if (!(p.passing >= 0.0 && p.passing <= 1.0)) err << "passing fraction " << p.passing << " of point " << k + 1 << " must lie in [0, 1]; ";
    if (k > 0 && !(p.diameter > pts_[k - 1].diameter))
      err << "diameters must increase strictly (point " << k + 1 << ": " << p.diameter << " m after " << pts_[k - 1].diameter << " m); ";
    if (k > 0 && p.passing < pts_[k - 1].passing)
      err << "passing fractions must not decrease (point " << k + 1 << ": " << p.passing << " after " << pts_[k - 1].passing << "); ";
  }
  if (pts_.size() >= 2) {
    if (pts_.front().passing != 0.0) err << "the first point must pass 0 (d_min), got " << pts_.front().passing << "; ";
    if (pts_.back().passing != 1.0) err << "the last point must pass 1 (d_max), got " << pts_.back().passing << "; ";
  }
  const std::string msg = err.str();
  if (!msg.empty()) throw InputError("grading curve: " + msg.substr(0, msg.size() - 2));

  // Number weight of each segment: slope·(a⁻² − b⁻²)/2 (see the header), accumulated into G.
  number_cdf_.assign(pts_.size(), 0.0);
  for (std::size_t k = 1; k < pts_.size(); ++k) {
    const double a = pts_[k - 1].diameter, b = pts_[k].diameter;
    const double slope = (pts_[k].passing - pts_[k - 1].passing) / (b - a);
    number_cdf_[k] = number_cdf_[k - 1] + slope * (1.0 / (a * a) - 1.0 / (b * b)) / 2.0;
  }
  const double total = number_cdf_.back();
  for (double& g : number_cdf_) g /= total;
  number_cdf_.back() = 1.0;
}

GradingCurve GradingCurve::linear(double d_min, double d_max) {
  if (!(d_min > 0.0)) throw InputError("grading: d_min = " + std::to_string(d_min) + " m must be positive");
  if (!(d_min < d_max))
    throw InputError("grading: d_min = " + std::to_string(d_min) + " m must be smaller than d_max = " + std::to_string(d_max) + " m");
  return GradingCurve({{d_min, 0.0}, {d_max, 1.0}});
}

double GradingCurve::mass_passing(double d) const {
  if (d <= d_min()) return 0.0;
  if (d >= d_max()) return 1.0;
  const auto it = std::upper_bound(pts_.begin(), pts_.end(), d, [](double v, const GradingPoint& p) { return v < p.diameter; });
  const auto& hi = *it;
  const auto& lo = *(it - 1);
  return lo.passing + (hi.passing - lo.passing) * (d - lo.diameter) / (hi.diameter - lo.diameter);
}

double GradingCurve::diameter_at_mass(double f) const {
  f = std::clamp(f, 0.0, 1.0);
  for (std::size_t k = 1; k < pts_.size(); ++k)
    if (f <= pts_[k].passing && pts_[k].passing > pts_[k - 1].passing) {
      const auto& lo = pts_[k - 1];
      const auto& hi = pts_[k];
      if (f < lo.passing) continue;
      return lo.diameter + (hi.diameter - lo.diameter) * (f - lo.passing) / (hi.passing - lo.passing);
    }
  return d_max();
}

double GradingCurve::number_passing(double d) const {
  if (d <= d_min()) return 0.0;
  if (d >= d_max()) return 1.0;
  std::size_t k = 1;
  while (pts_[k].diameter < d) ++k;
  const double a = pts_[k - 1].diameter, b = pts_[k].diameter;
  const double within = (1.0 / (a * a) - 1.0 / (d * d)) / (1.0 / (a * a) - 1.0 / (b * b));
  return number_cdf_[k - 1] + (number_cdf_[k] - number_cdf_[k - 1]) * within;
}

double GradingCurve::diameter_at_number(double u) const {
  u = std::clamp(u, 0.0, 1.0);
  std::size_t k = 1;
  // Skip segments without grains (flat parts of F have zero number weight).
  while (k + 1 < pts_.size() && (u > number_cdf_[k] || number_cdf_[k] == number_cdf_[k - 1])) ++k;
  const double a = pts_[k - 1].diameter, b = pts_[k].diameter;
  const double width = number_cdf_[k] - number_cdf_[k - 1];
  const double within = width > 0.0 ? std::clamp((u - number_cdf_[k - 1]) / width, 0.0, 1.0) : 0.0;
  const double inv2 = 1.0 / (a * a) - within * (1.0 / (a * a) - 1.0 / (b * b));
  return 1.0 / std::sqrt(inv2);
}

double GradingCurve::mean_grain_volume() const {
  // E[v] = ∫ v f_n dd with f_n = (dF/dd)/d³ / Z:  ∫ π/6·slope dd / Z = π/6 / Z, where
  // Z = Σ slope·(a⁻² − b⁻²)/2 is the un-normalised number total.
  double z = 0.0;
  for (std::size_t k = 1; k < pts_.size(); ++k) {
    const double a = pts_[k - 1].diameter, b = pts_[k].diameter;
    const double slope = (pts_[k].passing - pts_[k - 1].passing) / (b - a);
    z += slope * (1.0 / (a * a) - 1.0 / (b * b)) / 2.0;
  }
  return std::numbers::pi / 6.0 / z;
}

double GradingCurve::mean_grain_area() const {
  // E[a] = ∫ π/4·d²·slope/d³ dd / Z = π/4 · Σ slope·ln(b/a) / Z, Z as above.
  double z = 0.0, area = 0.0;
  for (std::size_t k = 1; k < pts_.size(); ++k) {
    const double a = pts_[k - 1].diameter, b = pts_[k].diameter;
    const double slope = (pts_[k].passing - pts_[k - 1].passing) / (b - a);
    z += slope * (1.0 / (a * a) - 1.0 / (b * b)) / 2.0;
    area += slope * std::log(b / a);
  }
  return std::numbers::pi / 4.0 * area / z;
}

GradingSample draw_grading(const GradingCurve& curve, double target, std::uint64_t seed, int dimension) {
  if (dimension != 2 && dimension != 3) throw InputError("grading: dimension must be 2 or 3");
  if (!(target > 0.0)) throw InputError("grading: target solid volume must be positive");
  // The measure summed: a grain's volume, or in 2D the area of its central section.
  auto grain_measure = [dimension](double d) { return dimension == 3 ? std::numbers::pi / 6.0 * d * d * d : std::numbers::pi / 4.0 * d * d; };
  std::mt19937_64 rng(seed);
  // Uniform in [0, 1) from the raw 64-bit output: std::uniform_real_distribution's algorithm is
  // left to the library, this keeps packings identical across standard libraries.
  auto uniform = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };

  const double expected = target / (dimension == 3 ? curve.mean_grain_volume() : curve.mean_grain_area());
  const auto n = static_cast<std::size_t>(std::max(1.0, std::round(expected)));
  std::vector<double> d(n);
  for (std::size_t k = 0; k < n; ++k) d[k] = curve.diameter_at_number((static_cast<double>(k) + uniform()) / static_cast<double>(n));
  for (std::size_t k = n - 1; k > 0; --k) {  // Fisher–Yates
    const auto j = static_cast<std::size_t>(uniform() * static_cast<double>(k + 1));
    std::swap(d[k], d[std::min(j, k)]);
  }
  double volume = 0.0;
  for (double di : d) volume += grain_measure(di);
  // Fine adjustment of the total volume: independent draws appended while that brings the total
  // closer to the target, or trailing spheres dropped while that does.
  while (volume < target) {
    const double next = curve.diameter_at_number(uniform());
    if (volume + grain_measure(next) - target > target - volume) break;
    d.push_back(next);
    volume += grain_measure(next);
  }
  while (d.size() > 1 && volume - target > 0.5 * grain_measure(d.back())) {
    volume -= grain_measure(d.back());
    d.pop_back();
  }
  GradingSample out;
  out.diameters = Eigen::Map<const Eigen::VectorXd>(d.data(), static_cast<Eigen::Index>(d.size()));
  out.solid = volume;
  return out;
}

double grading_deviation(const GradingCurve& curve, const Eigen::VectorXd& diameters) {
  std::vector<double> d(diameters.data(), diameters.data() + diameters.size());
  std::sort(d.begin(), d.end());
  double total = 0.0;
  for (double di : d) total += di * di * di;
  double dev = 0.0, cum = 0.0;
  for (double di : d) {
    const double target = curve.mass_passing(di);
    dev = std::max(dev, std::abs(cum / total - target));  // just below the jump
    cum += di * di * di;
    dev = std::max(dev, std::abs(cum / total - target));  // at and just above it
  }
  for (const auto& p : curve.points()) {
    const auto upto = std::upper_bound(d.begin(), d.end(), p.diameter);
    double c = 0.0;
    for (auto it = d.begin(); it != upto; ++it) c += *it * *it * *it;
    dev = std::max(dev, std::abs(c / total - p.passing));
  }
  return dev;
}

std::vector<double> mass_passing(const Eigen::VectorXd& diameters, const std::vector<double>& sieves) {
  double total = 0.0;
  for (double di : diameters) total += di * di * di;
  std::vector<double> f;
  for (double s : sieves) {
    double c = 0.0;
    for (double di : diameters)
      if (di <= s) c += di * di * di;
    f.push_back(c / total);
  }
  return f;
}

}  // namespace gh::specimen
