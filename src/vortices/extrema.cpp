#include "vortices/extrema.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "core/csv.hpp"
#include "core/error.hpp"

namespace gh::vortices {

namespace {

// The 8 grid neighbours (di, dj).
constexpr int kNeighbours[8][2] = {{-1, -1}, {0, -1}, {1, -1}, {-1, 0}, {1, 0}, {-1, 1}, {0, 1}, {1, 1}};

// Union–find forest over grid points (linear index i + nx·j); parent −1 = not yet swept.
struct Forest {
  std::vector<Eigen::Index> parent;
  Eigen::Index find(Eigen::Index p) {
    while (parent[static_cast<std::size_t>(p)] != p) {
      auto& pp = parent[static_cast<std::size_t>(p)];
      pp = parent[static_cast<std::size_t>(pp)];  // path halving
      p = pp;
    }
    return p;
  }
};

bool interior(const GridMap& map, Eigen::Index i, Eigen::Index j) {
  for (const auto& d : kNeighbours) {
    const Eigen::Index a = i + d[0], b = j + d[1];
    if (a < 0 || b < 0 || a >= map.grid.nx || b >= map.grid.ny) return false;
    if (!std::isfinite(map.values(a, b))) return false;
  }
  return true;
}

// 0-dimensional persistence of the sublevel sets of g = sign·f over the valid points, relative to the
// border of the valid region: returns, per grid point, the persistence of the minimum of g born there,
// or NaN where none is born. The border points form one "ground" component that is older than every
// other, so a minimum dies either when its component meets an older minimum's (elder rule) or when
// it reaches the border; every valid region has a border point, so no persistence is infinite.
// Each component's root is its lowest point (the ground's is a virtual index n).
std::vector<double> sublevel_persistence(const GridMap& map, double sign) {
  const Eigen::Index nx = map.grid.nx, ny = map.grid.ny, n = nx * ny, ground = n;
  const Eigen::MatrixXd& f = map.values;
  auto g = [&](Eigen::Index p) { return sign * f(p % nx, p / nx); };
  std::vector<Eigen::Index> order;
  order.reserve(static_cast<std::size_t>(n));
  for (Eigen::Index p = 0; p < n; ++p)
    if (std::isfinite(f(p % nx, p / nx))) order.push_back(p);
  std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    const double ga = g(a), gb = g(b);
    return ga < gb || (ga == gb && a < b);
  });
  // rank[p]: position in the sweep; "elder" means smaller rank, which also settles ties.
  std::vector<Eigen::Index> rank(static_cast<std::size_t>(n + 1), -1);
  for (std::size_t k = 0; k < order.size(); ++k) rank[static_cast<std::size_t>(order[k])] = static_cast<Eigen::Index>(k);

  std::vector<double> persistence(static_cast<std::size_t>(n), std::numeric_limits<double>::quiet_NaN());
  Forest forest{std::vector<Eigen::Index>(static_cast<std::size_t>(n + 1), -1)};
  forest.parent[static_cast<std::size_t>(ground)] = ground;
  for (const Eigen::Index p : order) {
    const Eigen::Index i = p % nx, j = p / nx;
    // A border point belongs to the ground; an interior point with no swept neighbour is a new minimum.
    const bool border = !interior(map, i, j);
    forest.parent[static_cast<std::size_t>(p)] = border ? ground : p;
    bool joined = border;
    for (const auto& d : kNeighbours) {
      const Eigen::Index a = i + d[0], b = j + d[1];
      if (a < 0 || b < 0 || a >= nx || b >= ny) continue;
      const Eigen::Index q = a + nx * b;
      if (forest.parent[static_cast<std::size_t>(q)] < 0) continue;  // not swept yet (or masked)
      const Eigen::Index rq = forest.find(q), rp = forest.find(p);
      if (rq == rp) continue;
      if (!joined) {
        // p itself is no extremum: it just extends the neighbour's component.
        forest.parent[static_cast<std::size_t>(p)] = rq;
        joined = true;
        continue;
      }
      // Two components meet at p: the younger one (higher root) dies here.
      const bool q_elder = rank[static_cast<std::size_t>(rq)] < rank[static_cast<std::size_t>(rp)];
      const Eigen::Index elder = q_elder ? rq : rp, younger = q_elder ? rp : rq;
      persistence[static_cast<std::size_t>(younger)] = g(p) - g(younger);
      forest.parent[static_cast<std::size_t>(younger)] = elder;
    }
  }
  return persistence;
}

}  // namespace

double value_range(const GridMap& map) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (Eigen::Index p = 0; p < map.values.size(); ++p)
    if (std::isfinite(map.values(p))) {
      lo = std::min(lo, map.values(p));
      hi = std::max(hi, map.values(p));
    }
  return hi >= lo ? hi - lo : 0.0;
}

std::vector<Extremum> persistent_extrema(const GridMap& map, double relative_threshold) {
  if (!(relative_threshold >= 0)) throw InputError("vortex persistence threshold must be ≥ 0");
  return persistent_extrema_above(map, relative_threshold * value_range(map));
}

std::vector<Extremum> persistent_extrema_above(const GridMap& map, double threshold) {
  if (!(threshold >= 0)) throw InputError("vortex persistence threshold must be ≥ 0");
  if (map.values.rows() != map.grid.nx || map.values.cols() != map.grid.ny)
    throw std::logic_error("persistent_extrema: map values do not match the grid");
  std::vector<Extremum> found;
  if (map.valid_count() == 0) return found;
  // Minima of f are right-handed, maxima (minima of −f) left-handed; see the header.
  for (const auto& [sign, kind] : {std::pair{1.0, Handedness::right}, std::pair{-1.0, Handedness::left}}) {
    const std::vector<double> persistence = sublevel_persistence(map, sign);
    for (Eigen::Index p = 0; p < map.values.size(); ++p) {
      const double pers = persistence[static_cast<std::size_t>(p)];
      if (!(pers > threshold)) continue;
      const Eigen::Index i = p % map.grid.nx, j = p / map.grid.nx;
      Extremum e;
      e.i = i;
      e.j = j;
      e.x = map.x(i);
      e.y = map.y(j);
      e.value = map.values(i, j);
      e.kind = kind;
      e.persistence = pers;
      found.push_back(e);
    }
  }
  std::stable_sort(found.begin(), found.end(),
                   [](const Extremum& a, const Extremum& b) { return a.persistence > b.persistence; });
  return found;
}

}  // namespace gh::vortices
