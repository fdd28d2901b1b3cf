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

// Bilinear interpolation between cell centres; NaN if a neighbour is undefined or p is outside.
double interpolate(const Grid2D& g, const Eigen::ArrayXXd& v, const Vector2d& p) {
  const double fx = (p.x() - g.x0) / g.dx, fy = (p.y() - g.y0) / g.dy;
  const double tol = 1e-9;
  if (fx < -tol || fy < -tol || fx > g.nx - 1 + tol || fy > g.ny - 1 + tol) return kNaN;
  const int i = std::clamp(static_cast<int>(std::floor(fx)), 0, g.nx - 2);
  const int j = std::clamp(static_cast<int>(std::floor(fy)), 0, g.ny - 2);
  const double u = std::clamp(fx - i, 0.0, 1.0), w = std::clamp(fy - j, 0.0, 1.0);
  return (1 - u) * (1 - w) * v(i, j) + u * (1 - w) * v(i + 1, j) + (1 - u) * w * v(i, j + 1) + u * w * v(i + 1, j + 1);
}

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

struct Line {
  double angle;  // direction (cos, sin)
  double u;      // signed distance of the line from the map centre along the normal
  Vector2d direction() const { return {std::cos(angle), std::sin(angle)}; }
  Vector2d normal() const { return {-std::sin(angle), std::cos(angle)}; }
};

class LineScorer {
 public:
  LineScorer(const Grid2D& g, const Eigen::ArrayXXd& v, const ShearZoneOptions& o)
      : g_(g), v_(v), rect_(grid_extent(g)), centre_(rect_.centre()),
        step_(o.sample_step_cells * std::min(g.dx, g.dy)),
        min_length_(o.min_length > 0 ? o.min_length : (rect_.hi - rect_.lo).minCoeff()) {}

  // Mean of the map along the line's part inside the map; NaN when that part is too short or mostly undefined.
  double mean_along(const Line& line) const {
    const Vector2d d = line.direction();
    const Vector2d p = centre_ + line.u * line.normal();
    double t0, t1;
    if (!clip_line(p, d, rect_, t0, t1) || t1 - t0 < min_length_ - 1e-12) return kNaN;
    const int n = static_cast<int>(std::ceil((t1 - t0) / step_)) + 1;
    double sum = 0;
    int used = 0;
    for (int k = 0; k < n; ++k) {
      const double value = interpolate(g_, v_, p + (t0 + (t1 - t0) * k / (n - 1)) * d);
      if (std::isfinite(value)) {
        sum += value;
        ++used;
      }
    }
    return 2 * used >= n ? sum / used : kNaN;
  }

  // Best line over angle ∈ [a0, a1) and offset ∈ [u0, u1] with the given steps.
  Line search(double a0, double a1, double da, double u0, double u1, double du, double& best) const {
    Line winner{0, 0};
    best = -std::numeric_limits<double>::infinity();
    for (double a = a0; a < a1 - 1e-12; a += da) {
      for (double u = u0; u <= u1 + 1e-12; u += du) {
        const double m = mean_along({a, u});
        if (std::isfinite(m) && m > best) {
          best = m;
          winner = {a, u};
        }
      }
    }
    return winner;
  }

  const Rect2d& rect() const { return rect_; }
  const Vector2d& centre() const { return centre_; }

 private:
  const Grid2D& g_;
  const Eigen::ArrayXXd& v_;
  Rect2d rect_;
  Vector2d centre_;
  double step_, min_length_;
};

double median(std::vector<double> x) {
  const std::size_t h = x.size() / 2;
  std::nth_element(x.begin(), x.begin() + h, x.end());
  const double upper = x[h];
  if (x.size() % 2) return upper;
  return 0.5 * (upper + *std::max_element(x.begin(), x.begin() + h));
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
  std::vector<double> valid;
  for (Eigen::Index k = 0; k < v.size(); ++k)
    if (std::isfinite(v.data()[k])) valid.push_back(v.data()[k]);
  if (valid.size() < 9) return zone;
  zone.background = median(valid);
  std::vector<double> deviation;
  for (double x : valid) deviation.push_back(std::abs(x - zone.background));
  zone.noise = 1.4826 * median(deviation);
  if (zone.noise == 0) {
    double ss = 0;
    for (double x : valid) ss += (x - zone.background) * (x - zone.background);
    zone.noise = std::sqrt(ss / valid.size());
  }
  if (zone.noise == 0) return zone;  // a constant map has no band

  const LineScorer scorer(g, v, o);
  const double pi = std::numbers::pi;
  const double du = o.offset_step_cells * std::min(g.dx, g.dy);
  const double reach = 0.5 * (scorer.rect().hi - scorer.rect().lo).norm();
  double best = 0;
  Line line = scorer.search(-0.5 * pi, 0.5 * pi, o.angle_step, -reach, reach, du, best);
  line = scorer.search(line.angle - o.angle_step, line.angle + o.angle_step + 1e-12, o.angle_step / 10, line.u - du,
                       line.u + du, du / 10, best);
  if (!std::isfinite(best)) return zone;
  // Keep the angle in (-π/2, π/2]; flipping the direction flips the normal and the offset's sign.
  if (line.angle <= -0.5 * pi) line = {line.angle + pi, -line.u};
  if (line.angle > 0.5 * pi) line = {line.angle - pi, -line.u};

  const Vector2d n = line.normal();
  double offset = n.dot(scorer.centre()) + line.u;
  const auto profile = cross_profile(g, v, n, offset, o.bin_width_cells * std::min(g.dx, g.dy));
  // The peak is sought within one grid step of the line: the Radon maximum sits on the ridge.
  std::size_t k_peak = 0;
  double peak = -std::numeric_limits<double>::infinity();
  const double near = std::max(g.dx, g.dy);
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
  zone.angle = line.angle;
  zone.thickness = d_high - d_low;
  zone.thickness_truncated = truncated;
  zone.peak = peak;
  zone.contrast = (peak - zone.background) / zone.noise;
  const Vector2d c = scorer.centre();
  zone.centre = c - zone.signed_distance(c) * n;
  double t0 = 0, t1 = 0;
  if (clip_line(zone.centre, zone.direction(), scorer.rect(), t0, t1)) {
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
