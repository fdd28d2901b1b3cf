#include "vortices/size.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.hpp"

namespace gh::vortices {

VortexSize measure_vortex(const GridMap& map, const Extremum& e, double max_radius) {
  const double h = map.grid.spacing;
  if (!(max_radius > 0) || !(h > 0)) throw InputError("vortex size: the radius and the grid spacing must be > 0");
  const int rings = std::max(3, static_cast<int>(std::ceil(max_radius / h)));
  std::vector<double> sum(static_cast<std::size_t>(rings + 1), 0.0), radius(static_cast<std::size_t>(rings + 1), 0.0);
  std::vector<int> valid(static_cast<std::size_t>(rings + 1), 0), total(static_cast<std::size_t>(rings + 1), 0);
  for (Eigen::Index dj = -rings; dj <= rings; ++dj)
    for (Eigen::Index di = -rings; di <= rings; ++di) {
      const double rho = std::sqrt(static_cast<double>(di * di + dj * dj));
      const long k = std::lround(rho);
      if (k > rings) continue;
      const auto uk = static_cast<std::size_t>(k);
      ++total[uk];
      const Eigen::Index i = e.i + di, j = e.j + dj;
      if (i < 0 || j < 0 || i >= map.grid.nx || j >= map.grid.ny) continue;
      const double v = map.values(i, j);
      if (!std::isfinite(v)) continue;
      sum[uk] += v;
      radius[uk] += rho * h;
      ++valid[uk];
    }
  // Ring means of ψ at the rings' mean radii (a pixel ring's points do not lie at k·h).
  std::vector<double> mean, at;
  for (int k = 0; k <= rings; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    if (2 * valid[uk] < total[uk]) break;  // the edge of the specimen
    mean.push_back(sum[uk] / valid[uk]);
    at.push_back(radius[uk] / valid[uk]);
  }
  // Swirl in the vortex's own sense: a minimum (right) has Ψ rising outwards.
  const double sense = e.kind == Handedness::right ? 1.0 : -1.0;
  std::vector<double> swirl, mid;
  for (std::size_t k = 0; k + 1 < mean.size(); ++k) {
    swirl.push_back(sense * (mean[k + 1] - mean[k]) / (at[k + 1] - at[k]));
    mid.push_back(0.5 * (at[k] + at[k + 1]));
  }
  VortexSize out;
  if (swirl.size() < 3) return out;
  const auto peak = static_cast<std::size_t>(std::max_element(swirl.begin(), swirl.end()) - swirl.begin());
  if (!(swirl[peak] > 0) || peak + 1 >= swirl.size()) return out;  // no peak inside the profile
  double rho = mid[peak], value = swirl[peak];
  if (peak > 0) {
    // The parabola through the three points around the peak (unevenly spaced), at its vertex.
    const double x0 = mid[peak - 1], x1 = mid[peak], x2 = mid[peak + 1];
    const double y0 = swirl[peak - 1], y1 = swirl[peak], y2 = swirl[peak + 1];
    const double d01 = (y1 - y0) / (x1 - x0), d12 = (y2 - y1) / (x2 - x1), curvature = (d12 - d01) / (x2 - x0);
    if (curvature < 0) {
      const double slope = d01 - curvature * (x0 + x1);  // y' = slope + 2·curvature·x
      rho = std::clamp(-slope / (2 * curvature), x0, x2);
      value = y1 + d01 * (rho - x1) + curvature * (rho - x0) * (rho - x1);
    }
  }
  out.diameter = 2 * rho;
  out.peak_swirl = value;
  out.circulation = -sense * 2 * M_PI * rho * value;
  return out;
}

void measure_vortices(const GridMap& map, std::vector<Extremum>& extrema, double max_radius) {
  for (Extremum& e : extrema) {
    const VortexSize s = measure_vortex(map, e, max_radius);
    e.diameter = s.diameter;
    e.circulation = s.circulation;
  }
}

}  // namespace gh::vortices
