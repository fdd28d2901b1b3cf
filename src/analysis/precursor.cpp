#include "analysis/precursor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace gh::analysis {

using Eigen::Vector2d;

Vector2d map_between(const Rect2d& from, const Rect2d& to, const Vector2d& p) {
  const Vector2d xi = (p - from.lo).cwiseQuotient(from.hi - from.lo);
  return to.lo + xi.cwiseProduct(to.hi - to.lo);
}

BandComparison compare_to_final(const ShearZone& zone, const Rect2d& section, const ShearZone& final_zone,
                                const Rect2d& final_section, const MatchCriteria& criteria) {
  BandComparison c;
  if (!zone.found || !final_zone.found) return c;
  // Carry two points of the detected centre line into the final section; the map is affine, so the
  // line stays a line.
  const double reach = (section.hi - section.lo).norm();
  const Vector2d a = map_between(section, final_section, zone.centre - reach * zone.direction());
  const Vector2d b = map_between(section, final_section, zone.centre + reach * zone.direction());
  const Vector2d d = (b - a).normalized();
  const double cosine = std::min(1.0, std::abs(d.dot(final_zone.direction())));
  c.angle_difference = std::acos(cosine);
  const Vector2d n(-d.y(), d.x());
  c.offset = std::abs(n.dot(final_zone.centre - a));
  c.matches = zone.contrast >= criteria.min_contrast && c.angle_difference <= criteria.max_angle_difference &&
              c.offset <= 0.5 * final_zone.thickness;
  return c;
}

double binomial_upper_tail(int n, int k, double p) {
  if (k <= 0) return 1.0;
  if (k > n) return 0.0;
  if (p <= 0) return 0.0;
  if (p >= 1) return 1.0;
  double sum = 0;
  for (int i = k; i <= n; ++i)
    sum += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) + i * std::log(p) +
                    (n - i) * std::log1p(-p));
  return std::min(sum, 1.0);
}

VortexShare vortex_share(const std::vector<Vector2d>& points, const Rect2d& section, const ShearZone& final_zone,
                         const Rect2d& final_section) {
  VortexShare s;
  s.area_share = zone_area_in(final_zone, final_section) / final_section.area();
  s.total = static_cast<int>(points.size());
  for (const auto& p : points)
    if (final_zone.found && final_zone.contains(map_between(section, final_section, p))) ++s.inside;
  if (s.total > 0) s.fraction = static_cast<double>(s.inside) / s.total;
  if (s.area_share > 0) s.enrichment = s.fraction / s.area_share;
  s.p_value = binomial_upper_tail(s.total, s.inside, s.area_share);
  return s;
}

Eigen::ArrayXXd point_density(const Grid2D& g, const std::vector<Vector2d>& points, double sigma) {
  Eigen::ArrayXXd density = Eigen::ArrayXXd::Zero(g.nx, g.ny);
  const double norm = 1.0 / (2.0 * std::numbers::pi * sigma * sigma);
  for (int i = 0; i < g.nx; ++i)
    for (int j = 0; j < g.ny; ++j)
      for (const auto& p : points)
        density(i, j) += norm * std::exp(-(Vector2d(g.x(i), g.y(j)) - p).squaredNorm() / (2 * sigma * sigma));
  return density;
}

std::optional<std::size_t> earliest_persistent(const std::vector<std::optional<bool>>& identified) {
  std::optional<std::size_t> earliest;
  for (std::size_t k = 0; k < identified.size(); ++k) {
    if (!identified[k].has_value()) continue;
    if (*identified[k]) {
      if (!earliest) earliest = k;
    } else {
      earliest.reset();
    }
  }
  return earliest;
}

}  // namespace gh::analysis
