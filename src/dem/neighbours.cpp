#include "dem/neighbours.hpp"

#include <algorithm>
#include <cmath>

namespace gh::dem {

namespace {

// Sphere centres binned into cubic cells at least as wide as the largest possible centre
// distance of a candidate pair, so each sphere's candidates lie in its own and the 26
// surrounding cells. Counting sort (CSR): cell c holds members[start[c] .. start[c+1]).
// Centres outside the bounds (none when built from the same x) go to the nearest cell.
struct CellGrid {
  Vec3 lo;
  double cell = 0.0;
  Eigen::Array3i dims;
  std::vector<std::int32_t> start, members;

  CellGrid(const Vec3Array& x, double cell_size) : cell(cell_size) {
    const Eigen::Index n = x.cols();
    lo = x.rowwise().minCoeff();
    const Vec3 hi = x.rowwise().maxCoeff();
    for (int k = 0; k < 3; ++k)
      dims[k] = std::max(1, std::min(1 << 10, static_cast<int>(std::floor((hi[k] - lo[k]) / cell)) + 1));
    const std::size_t ncells = static_cast<std::size_t>(dims[0]) * dims[1] * dims[2];
    std::vector<std::int32_t> cell_of(static_cast<std::size_t>(n));
    start.assign(ncells + 1, 0);
    members.resize(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Array3i c = coord(x.col(i));
      cell_of[static_cast<std::size_t>(i)] = (c[2] * dims[1] + c[1]) * dims[0] + c[0];
      ++start[static_cast<std::size_t>(cell_of[static_cast<std::size_t>(i)]) + 1];
    }
    for (std::size_t c = 0; c < ncells; ++c) start[c + 1] += start[c];
    std::vector<std::int32_t> fill(start.begin(), start.end() - 1);
    for (Eigen::Index i = 0; i < n; ++i)
      members[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of[static_cast<std::size_t>(i)])]++)] =
          static_cast<std::int32_t>(i);
  }

  Eigen::Array3i coord(const Vec3& p) const {
    Eigen::Array3i c;
    for (int k = 0; k < 3; ++k) c[k] = std::clamp(static_cast<int>((p[k] - lo[k]) / cell), 0, dims[k] - 1);
    return c;
  }

  // Calls fn(j) for every sphere in the cell of p and the cells around it.
  template <class Fn>
  void for_each_around(const Vec3& p, Fn&& fn) const {
    const Eigen::Array3i c = coord(p);
    for (int z = std::max(0, c[2] - 1); z <= std::min(dims[2] - 1, c[2] + 1); ++z)
      for (int y = std::max(0, c[1] - 1); y <= std::min(dims[1] - 1, c[1] + 1); ++y)
        for (int xx = std::max(0, c[0] - 1); xx <= std::min(dims[0] - 1, c[0] + 1); ++xx) {
          const std::size_t cc = static_cast<std::size_t>((z * dims[1] + y) * dims[0] + xx);
          for (std::int32_t k = start[cc]; k < start[cc + 1]; ++k) fn(members[static_cast<std::size_t>(k)]);
        }
  }
};

double grid_cell(const Eigen::VectorXd& r, double margin) { return 2.0 * r.maxCoeff() + margin; }

// The candidate criterion: surfaces of i (centre p) and j closer than the margin.
inline bool candidates(const Vec3Array& x, const Eigen::VectorXd& r, double margin, const Vec3& p, Eigen::Index i,
                       std::int32_t j) {
  const double reach = r[i] + r[j] + margin;
  return (x.col(j) - p).squaredNorm() < reach * reach;
}

}  // namespace

std::vector<SpherePair> find_sphere_pairs(const Vec3Array& x, const Eigen::VectorXd& r, double margin) {
  const Eigen::Index n = x.cols();
  std::vector<SpherePair> pairs;
  if (n < 2) return pairs;
  const CellGrid grid(x, grid_cell(r, margin));
  pairs.reserve(static_cast<std::size_t>(n) * 8);
  std::vector<std::int32_t> found;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vec3 p = x.col(i);
    found.clear();
    grid.for_each_around(p, [&](std::int32_t j) {
      if (j > i && candidates(x, r, margin, p, i, j)) found.push_back(j);
    });
    std::sort(found.begin(), found.end());
    for (std::int32_t j : found) pairs.push_back({static_cast<std::int32_t>(i), j});
  }
  return pairs;
}

std::vector<SpherePair> find_sphere_pairs_of(const Vec3Array& x, const Eigen::VectorXd& r, double margin,
                                             const std::vector<std::int32_t>& which) {
  std::vector<SpherePair> pairs;
  if (x.cols() < 2 || which.empty()) return pairs;
  const CellGrid grid(x, grid_cell(r, margin));
  for (const std::int32_t i : which) {
    const Vec3 p = x.col(i);
    grid.for_each_around(p, [&](std::int32_t j) {
      if (j != i && candidates(x, r, margin, p, i, j)) pairs.push_back({std::min(i, j), std::max(i, j)});
    });
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

std::vector<SphereWallPair> find_wall_pairs(const Vec3Array& x, const Eigen::VectorXd& r,
                                            const std::vector<Wall>& walls, double margin) {
  std::vector<SphereWallPair> pairs;
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const Wall& wall = walls[w];
    for (Eigen::Index i = 0; i < x.cols(); ++i) {
      if (wall_gap(wall, wall.position, x.col(i), r[i]) < margin) pairs.push_back({static_cast<std::int32_t>(i), static_cast<std::int32_t>(w)});
    }
  }
  return pairs;
}

}  // namespace gh::dem
