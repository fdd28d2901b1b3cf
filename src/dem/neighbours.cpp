#include "dem/neighbours.hpp"

#include <algorithm>
#include <cmath>

namespace gh::dem {

std::vector<SpherePair> find_sphere_pairs(const Vec3Array& x, const Eigen::VectorXd& r, double margin) {
  const Eigen::Index n = x.cols();
  std::vector<SpherePair> pairs;
  if (n < 2) return pairs;
  // Cells at least as wide as the largest possible centre distance of a candidate pair, so each
  // sphere's candidates lie in its own and the 26 surrounding cells.
  const double cell = 2.0 * r.maxCoeff() + margin;
  const Vec3 lo = x.rowwise().minCoeff();
  const Vec3 hi = x.rowwise().maxCoeff();
  Eigen::Array3i dims;
  for (int k = 0; k < 3; ++k)
    dims[k] = std::max(1, std::min(1 << 10, static_cast<int>(std::floor((hi[k] - lo[k]) / cell)) + 1));
  auto cell_coord = [&](const Vec3& p, int k) {
    return std::clamp(static_cast<int>((p[k] - lo[k]) / cell), 0, dims[k] - 1);
  };
  const std::size_t ncells = static_cast<std::size_t>(dims[0]) * dims[1] * dims[2];
  // Counting sort of spheres by cell (CSR): start[c] .. start[c+1] in `members`.
  std::vector<std::int32_t> cell_of(n), start(ncells + 1, 0), members(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vec3 p = x.col(i);
    const int c = (cell_coord(p, 2) * dims[1] + cell_coord(p, 1)) * dims[0] + cell_coord(p, 0);
    cell_of[i] = c;
    ++start[c + 1];
  }
  for (std::size_t c = 0; c < ncells; ++c) start[c + 1] += start[c];
  {
    std::vector<std::int32_t> fill(start.begin(), start.end() - 1);
    for (Eigen::Index i = 0; i < n; ++i) members[fill[cell_of[i]]++] = static_cast<std::int32_t>(i);
  }
  pairs.reserve(static_cast<std::size_t>(n) * 8);
  std::vector<std::int32_t> found;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vec3 p = x.col(i);
    const int cx = cell_coord(p, 0), cy = cell_coord(p, 1), cz = cell_coord(p, 2);
    found.clear();
    for (int dz = -1; dz <= 1; ++dz) {
      const int z = cz + dz;
      if (z < 0 || z >= dims[2]) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        const int y = cy + dy;
        if (y < 0 || y >= dims[1]) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = cx + dx;
          if (xx < 0 || xx >= dims[0]) continue;
          const int c = (z * dims[1] + y) * dims[0] + xx;
          for (std::int32_t k = start[c]; k < start[c + 1]; ++k) {
            const std::int32_t j = members[k];
            if (j <= i) continue;
            const double reach = r[i] + r[j] + margin;
            if ((x.col(j) - p).squaredNorm() < reach * reach) found.push_back(j);
          }
        }
      }
    }
    std::sort(found.begin(), found.end());
    for (std::int32_t j : found) pairs.push_back({static_cast<std::int32_t>(i), j});
  }
  return pairs;
}

std::vector<SphereWallPair> find_wall_pairs(const Vec3Array& x, const Eigen::VectorXd& r,
                                            const std::vector<Wall>& walls, double margin) {
  std::vector<SphereWallPair> pairs;
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const Wall& wall = walls[w];
    for (Eigen::Index i = 0; i < x.cols(); ++i) {
      const double gap = wall.side * (x(wall.axis, i) - wall.position) - r[i];
      if (gap < margin) pairs.push_back({static_cast<std::int32_t>(i), static_cast<std::int32_t>(w)});
    }
  }
  return pairs;
}

}  // namespace gh::dem
