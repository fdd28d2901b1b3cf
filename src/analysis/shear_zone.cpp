#include "analysis/shear_zone.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace gh::analysis {

namespace {

using Eigen::Vector2d;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Parameter range [t0, t1] of p + t·d inside the rectangle (slab method); false if it misses.
bool clip_line(const Vector2d& p, const Vector2d& d, const Rect2d& r, double& t0, double& t1) {
  t0 = -std::numeric_limits<double>::infinity();
  t1 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 2; ++k) {
    if (std::abs(d(k)) < 1e-15) {
      if (p(k) < r.lo(k) || p(k) > r.hi(k)) return false;
      continue;
    }
    double a = (r.lo(k) - p(k)) / d(k), b = (r.hi(k) - p(k)) / d(k);
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  return t1 > t0;
}

// Best top-hat band for one direction of the normal: cells are binned by their signed distance
// d = n·(p - c) and every contiguous run of bins is tried as the inside of the band. The score is the
// between-class sum of squares n_in·n_out/N·(mean_in - mean_out)², i.e. the least-squares fit of a
// two-level step model; only runs whose mean exceeds the rest count (a band is a maximum).
struct StripFit {
  double score = -1.0;
  double angle = 0.0;     // direction of the band, rad
  double d_low = 0.0, d_high = 0.0;  // edges of the fitted strip, signed distance from the map centre
};

StripFit fit_strip(const std::vector<Vector2d>& points, const std::vector<double>& values, const Vector2d& centre,
                   double angle, double bin) {
  const Vector2d n(-std::sin(angle), std::cos(angle));
  double d_min = std::numeric_limits<double>::infinity();
  std::vector<double> d(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    d[k] = n.dot(points[k] - centre);
    d_min = std::min(d_min, d[k]);
  }
  std::vector<double> count, sum;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const auto b = static_cast<std::size_t>((d[k] - d_min) / bin);
    if (b >= count.size()) {
      count.resize(b + 1, 0.0);
      sum.resize(b + 1, 0.0);
    }
    count[b] += 1;
    sum[b] += values[k];
  }
  const std::size_t nb = count.size();
  std::vector<double> c_prefix(nb + 1, 0.0), s_prefix(nb + 1, 0.0);
  for (std::size_t b = 0; b < nb; ++b) {
    c_prefix[b + 1] = c_prefix[b] + count[b];
    s_prefix[b + 1] = s_prefix[b] + sum[b];
  }
  const double n_all = c_prefix[nb], s_all = s_prefix[nb];
  StripFit best;
  best.angle = angle;
  for (std::size_t b0 = 0; b0 < nb; ++b0) {
    if (count[b0] == 0) continue;
    for (std::size_t b1 = b0; b1 < nb; ++b1) {
      if (count[b1] == 0) continue;
      const double n_in = c_prefix[b1 + 1] - c_prefix[b0], n_out = n_all - n_in;
      if (n_out <= 0) break;
      const double s_in = s_prefix[b1 + 1] - s_prefix[b0];
      const double contrast = s_in / n_in - (s_all - s_in) / n_out;
      if (contrast <= 0) continue;
      const double score = n_in * n_out / n_all * contrast * contrast;
      if (score > best.score) {
        best.score = score;
        best.d_low = d_min + b0 * bin;
        best.d_high = d_min + (b1 + 1) * bin;
      }
    }
  }
  return best;
}

double mean(const std::vector<double>& x) {
  double s = 0;
  for (double v : x) s += v;
  return s / x.size();
}

double median(std::vector<double> x) {
  const std::size_t h = x.size() / 2;
  std::nth_element(x.begin(), x.begin() + h, x.end());
  const double upper = x[h];
  if (x.size() % 2) return upper;
  return 0.5 * (upper + *std::max_element(x.begin(), x.begin() + h));
}

// 1.4826 × median absolute deviation (the standard deviation for normal noise), or the standard
// deviation where more than half the values are equal.
double robust_spread(const std::vector<double>& x) {
  const double m = median(x);
  std::vector<double> deviation;
  for (double v : x) deviation.push_back(std::abs(v - m));
  const double mad = 1.4826 * median(deviation);
  if (mad > 0) return mad;
  double ss = 0;
  for (double v : x) ss += (v - m) * (v - m);
  return std::sqrt(ss / x.size());
}

// Profile across the line: (distance, mean value) of the non-empty distance bins, ordered by distance.
std::vector<std::pair<double, double>> cross_profile(const Grid2D& g, const Eigen::ArrayXXd& v, const Vector2d& n,
                                                     double offset, double bin) {
  std::vector<double> sum, count;
  long lo = 0, hi = -1;
  std::vector<std::pair<long, double>> samples;
  for (int i = 0; i < g.nx; ++i)
    for (int j = 0; j < g.ny; ++j) {
      if (!std::isfinite(v(i, j))) continue;
      const long b = std::lround((n.dot(Vector2d(g.x(i), g.y(j))) - offset) / bin);
      samples.emplace_back(b, v(i, j));
      if (hi < lo) lo = hi = b;
      lo = std::min(lo, b);
      hi = std::max(hi, b);
    }
  sum.assign(hi - lo + 1, 0.0);
  count.assign(hi - lo + 1, 0.0);
  for (const auto& [b, value] : samples) {
    sum[b - lo] += value;
    count[b - lo] += 1;
  }
  std::vector<std::pair<double, double>> profile;
  for (long b = lo; b <= hi; ++b)
    if (count[b - lo] > 0) profile.emplace_back(b * bin, sum[b - lo] / count[b - lo]);
  return profile;
}

// Distance where the profile first falls below `level`, walking from index `k` in direction `dir`
// (linear interpolation between bins); the last bin's distance and truncated = true if it never does.
double half_level_crossing(const std::vector<std::pair<double, double>>& prof, std::size_t k, int dir, double level,
                           bool& truncated) {
  long i = static_cast<long>(k);
  while (true) {
    const long next = i + dir;
    if (next < 0 || next >= static_cast<long>(prof.size())) {
      truncated = true;
      return prof[i].first;
    }
    if (prof[next].second < level) {
      const auto [d0, v0] = prof[i];
      const auto [d1, v1] = prof[next];
      return d0 + (v0 - level) / (v0 - v1) * (d1 - d0);
    }
    i = next;
  }
}

}  // namespace

Rect2d xy_section(const Box& box) { return {box.lo.head<2>(), box.hi.head<2>()}; }

Rect2d grid_extent(const Grid2D& g) {
  return {Vector2d(g.x0, g.y0), Vector2d(g.x(g.nx - 1), g.y(g.ny - 1))};
}

ShearZone detect_shear_zone(const Grid2D& g, const Eigen::ArrayXXd& v, const ShearZoneOptions& o) {
  ShearZone zone;
  if (g.nx < 3 || g.ny < 3) return zone;
  std::vector<Vector2d> points;
  std::vector<double> values;
  for (int i = 0; i < g.nx; ++i)
    for (int j = 0; j < g.ny; ++j)
      if (std::isfinite(v(i, j))) {
        points.emplace_back(g.x(i), g.y(j));
        values.push_back(v(i, j));
      }
  if (points.size() < 9) return zone;
  const auto [lowest, highest] = std::minmax_element(values.begin(), values.end());
  if (*highest - *lowest <= 1e-12 * (std::abs(*highest) + std::abs(*lowest))) return zone;  // constant map
  const Rect2d rect = grid_extent(g);
  const Vector2d c = rect.centre();
  const double pi = std::numbers::pi;
  const double bin = o.bin_width_cells * std::min(g.dx, g.dy);
  StripFit best;
  auto scan = [&](double a0, double a1, double da) {
    for (double a = a0; a < a1 - 1e-12; a += da) {
      const StripFit f = fit_strip(points, values, c, a, bin);
      if (f.score > best.score) best = f;
    }
  };
  scan(-0.5 * pi, 0.5 * pi, o.angle_step);
  if (best.score <= 0) return zone;
  scan(best.angle - o.angle_step, best.angle + o.angle_step, o.angle_step / 10);
  double angle = best.angle;
  double u = 0.5 * (best.d_low + best.d_high);
  // Keep the angle in (-π/2, π/2]; flipping the direction flips the normal and the offset's sign.
  if (angle <= -0.5 * pi) {
    angle += pi;
    u = -u;
  } else if (angle > 0.5 * pi) {
    angle -= pi;
    u = -u;
  }

  const Vector2d n(-std::sin(angle), std::cos(angle));
  double offset = n.dot(c) + u;
  // Background and noise from the cells outside the fitted strip (the median of the whole map would
  // be pulled up by a band that covers a large share of it).
  std::vector<double> outside;
  for (std::size_t k = 0; k < points.size(); ++k)
    if (std::abs(n.dot(points[k]) - offset) > 0.5 * (best.d_high - best.d_low)) outside.push_back(values[k]);
  if (outside.size() < 3) return zone;
  zone.background = mean(outside);
  zone.noise = robust_spread(outside);
  if (zone.noise == 0) zone.noise = std::numeric_limits<double>::min();  // noise-free synthetic map
  const auto profile = cross_profile(g, v, n, offset, o.bin_width_cells * std::min(g.dx, g.dy));
  // The peak is sought inside the fitted strip (widened by a grid step).
  std::size_t k_peak = 0;
  double peak = -std::numeric_limits<double>::infinity();
  const double near = 0.5 * (best.d_high - best.d_low) + std::max(g.dx, g.dy);
  for (std::size_t k = 0; k < profile.size(); ++k)
    if (std::abs(profile[k].first) <= near && profile[k].second > peak) {
      peak = profile[k].second;
      k_peak = k;
    }
  if (!std::isfinite(peak) || peak <= zone.background) return zone;
  const double level = zone.background + 0.5 * (peak - zone.background);
  bool truncated = false;
  const double d_low = half_level_crossing(profile, k_peak, -1, level, truncated);
  const double d_high = half_level_crossing(profile, k_peak, +1, level, truncated);
  offset += 0.5 * (d_low + d_high);

  zone.found = true;
  zone.normal = n;
  zone.offset = offset;
  zone.angle = angle;
  zone.thickness = d_high - d_low;
  zone.thickness_truncated = truncated;
  zone.peak = peak;
  zone.contrast = (peak - zone.background) / zone.noise;
  zone.centre = c - zone.signed_distance(c) * n;
  double t0 = 0, t1 = 0;
  if (clip_line(zone.centre, zone.direction(), rect, t0, t1)) {
    zone.start = zone.centre + t0 * zone.direction();
    zone.end = zone.centre + t1 * zone.direction();
  } else {
    zone.start = zone.end = zone.centre;
  }
  return zone;
}

InsideOutside zone_means(const ShearZone& zone, const Grid2D& g, const Eigen::ArrayXXd& v) {
  double s_in = 0, s_out = 0;
  long n_in = 0, n_out = 0;
  for (int i = 0; i < g.nx; ++i)
    for (int j = 0; j < g.ny; ++j) {
      if (!std::isfinite(v(i, j))) continue;
      if (zone.found && zone.contains(Vector2d(g.x(i), g.y(j)))) {
        s_in += v(i, j);
        ++n_in;
      } else {
        s_out += v(i, j);
        ++n_out;
      }
    }
  return {n_in ? s_in / n_in : kNaN, n_out ? s_out / n_out : kNaN};
}

double zone_area_in(const ShearZone& zone, const Rect2d& r) {
  if (!zone.found) return 0.0;
  std::vector<Vector2d> poly = {r.lo, {r.hi.x(), r.lo.y()}, r.hi, {r.lo.x(), r.hi.y()}};
  // Sutherland–Hodgman against the two half-planes ±(n·p - offset) <= thickness/2.
  auto clip = [&](double sign) {
    auto f = [&](const Vector2d& p) { return sign * zone.signed_distance(p) - 0.5 * zone.thickness; };
    std::vector<Vector2d> out;
    for (std::size_t k = 0; k < poly.size(); ++k) {
      const Vector2d& a = poly[k];
      const Vector2d& b = poly[(k + 1) % poly.size()];
      const double fa = f(a), fb = f(b);
      if (fa <= 0) out.push_back(a);
      if ((fa < 0 && fb > 0) || (fa > 0 && fb < 0)) out.push_back(a + fa / (fa - fb) * (b - a));
    }
    poly = std::move(out);
  };
  clip(+1);
  clip(-1);
  double twice_area = 0;
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const Vector2d& a = poly[k];
    const Vector2d& b = poly[(k + 1) % poly.size()];
    twice_area += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * std::abs(twice_area);
}

}  // namespace gh::analysis
