#include "vortices/coherence.hpp"

#include <cmath>
#include <random>

#include "core/error.hpp"

namespace gh::vortices {

namespace {

struct Point {
  double x, y;
  Handedness kind;
};

int count_matches(const std::vector<Extremum>& a, const std::vector<Point>& b, double radius) {
  int matched = 0;
  for (const Extremum& e : a)
    for (const Point& p : b)
      if (p.kind == e.kind && std::hypot(p.x - e.x, p.y - e.y) <= radius) {
        ++matched;
        break;
      }
  return matched;
}

}  // namespace

Coherence coherence(const std::vector<GridMap>& maps, const std::vector<SectionExtrema>& sections,
                    const std::vector<io::ExtremumRow>& other, double radius, int shuffles, std::uint64_t seed) {
  if (maps.size() != sections.size()) throw std::logic_error("coherence: one map per section");
  if (!(radius > 0) || shuffles < 0) throw InputError("coherence: the radius must be > 0 and the shuffles ≥ 0");
  Coherence c;
  c.shuffles = shuffles;
  std::vector<std::vector<Point>> b(sections.size());
  std::vector<std::vector<Eigen::Index>> valid(sections.size());
  for (std::size_t s = 0; s < sections.size(); ++s) {
    const double tol = 1e-9 + 1e-6 * maps[s].grid.spacing;
    for (const io::ExtremumRow& r : other)
      if (std::abs(r.section_z - sections[s].z) <= tol) b[s].push_back({r.x, r.y, r.kind});
    for (Eigen::Index p = 0; p < maps[s].values.size(); ++p)
      if (std::isfinite(maps[s].values(p))) valid[s].push_back(p);
    c.vortices += static_cast<int>(sections[s].extrema.size());
    c.matched += count_matches(sections[s].extrema, b[s], radius);
  }
  std::mt19937_64 rng(seed);
  long at_least = 0;
  double total = 0;
  for (int k = 0; k < shuffles; ++k) {
    int matched = 0;
    for (std::size_t s = 0; s < sections.size(); ++s) {
      if (valid[s].empty()) continue;
      std::vector<Point> moved = b[s];
      for (Point& p : moved) {
        const Eigen::Index q = valid[s][static_cast<std::size_t>(rng() % valid[s].size())];
        p.x = maps[s].x(q % maps[s].grid.nx);
        p.y = maps[s].y(q / maps[s].grid.nx);
      }
      matched += count_matches(sections[s].extrema, moved, radius);
    }
    total += matched;
    at_least += matched >= c.matched;
  }
  if (shuffles > 0) {
    c.null_mean = total / shuffles;
    c.p_value = static_cast<double>(1 + at_least) / static_cast<double>(1 + shuffles);
  }
  return c;
}

}  // namespace gh::vortices
