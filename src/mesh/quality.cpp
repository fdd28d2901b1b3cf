#include "mesh/quality.hpp"

#include <algorithm>
#include <vector>

namespace gh::mesh {

QualityStats quality_stats(const SimplexMesh& mesh) {
  QualityStats s;
  s.cells = mesh.cell_count();
  s.nodes = mesh.node_count();
  for (Eigen::Index i = 0; i < mesh.is_boundary.size(); ++i) s.boundary_nodes += mesh.is_boundary(i) != 0;
  if (s.cells == 0) return s;
  std::vector<double> q(static_cast<std::size_t>(s.cells));
  double min_volume = cell_volume(mesh, 0), max_volume = min_volume;
  Eigen::Index below1 = 0, below01 = 0;
#pragma omp parallel for schedule(static) reduction(+ : below1, below01) reduction(min : min_volume) reduction(max : max_volume)
  for (Eigen::Index t = 0; t < s.cells; ++t) {
    q[static_cast<std::size_t>(t)] = cell_quality(mesh, t);
    below1 += q[static_cast<std::size_t>(t)] < 0.1;
    below01 += q[static_cast<std::size_t>(t)] < 0.01;
    const double v = cell_volume(mesh, t);
    min_volume = std::min(min_volume, v);
    max_volume = std::max(max_volume, v);
  }
  s.min_volume = min_volume;
  s.max_volume = max_volume;
  s.fraction_below_0_1 = static_cast<double>(below1) / static_cast<double>(s.cells);
  s.fraction_below_0_01 = static_cast<double>(below01) / static_cast<double>(s.cells);
  s.min_quality = *std::min_element(q.begin(), q.end());
  auto mid = q.begin() + static_cast<std::ptrdiff_t>(q.size() / 2);
  std::nth_element(q.begin(), mid, q.end());
  s.median_quality = *mid;
  return s;
}

}  // namespace gh::mesh
