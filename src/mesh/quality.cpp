#include "mesh/quality.hpp"

#include <algorithm>
#include <limits>
#include <utility>
#include <vector>

namespace gh::mesh {

QualityStats quality_stats(const SimplexMesh& mesh) {
  QualityStats s;
  s.cells = mesh.cell_count();
  s.nodes = mesh.node_count();
  for (Eigen::Index i = 0; i < mesh.is_boundary.size(); ++i) s.boundary_nodes += mesh.is_boundary(i) != 0;
  if (s.cells == 0) return s;
  // Patterned cells (translates of a few reference cells: SimplexMesh::cell_pattern) have their
  // reference's quality and volume: each pattern is measured once and weighted by its count.
  const CellPatterns patterns = cell_patterns(mesh);
  const Eigen::Index own = patterns.count.empty() ? s.cells : mesh.first_patterned_cell;
  std::vector<double> q(static_cast<std::size_t>(own));
  double min_volume = std::numeric_limits<double>::infinity(), max_volume = -min_volume;
  Eigen::Index below1 = 0, below01 = 0;
#pragma omp parallel for schedule(static) reduction(+ : below1, below01) reduction(min : min_volume) reduction(max : max_volume)
  for (Eigen::Index t = 0; t < own; ++t) {
    q[static_cast<std::size_t>(t)] = cell_quality(mesh, t);
    below1 += q[static_cast<std::size_t>(t)] < 0.1;
    below01 += q[static_cast<std::size_t>(t)] < 0.01;
    const double v = cell_volume(mesh, t);
    min_volume = std::min(min_volume, v);
    max_volume = std::max(max_volume, v);
  }
  std::vector<std::pair<double, Eigen::Index>> pattern_quality;  // quality, cells
  for (std::size_t p = 0; p < patterns.count.size(); ++p) {
    const Eigen::Index n = patterns.count[p];
    if (n == 0) continue;
    const double qp = cell_quality(mesh, patterns.first_cell[p]), v = cell_volume(mesh, patterns.first_cell[p]);
    pattern_quality.emplace_back(qp, n);
    below1 += qp < 0.1 ? n : 0;
    below01 += qp < 0.01 ? n : 0;
    min_volume = std::min(min_volume, v);
    max_volume = std::max(max_volume, v);
  }
  s.min_volume = min_volume;
  s.max_volume = max_volume;
  s.fraction_below_0_1 = static_cast<double>(below1) / static_cast<double>(s.cells);
  s.fraction_below_0_01 = static_cast<double>(below01) / static_cast<double>(s.cells);
  // The median is the cell of rank cells/2 in quality order.
  const auto rank = static_cast<std::size_t>(s.cells / 2);
  if (pattern_quality.empty()) {
    s.min_quality = *std::min_element(q.begin(), q.end());
    auto mid = q.begin() + static_cast<std::ptrdiff_t>(rank);
    std::nth_element(q.begin(), mid, q.end());
    s.median_quality = *mid;
    return s;
  }
  for (double v : q) pattern_quality.emplace_back(v, 1);
  std::sort(pattern_quality.begin(), pattern_quality.end());
  s.min_quality = pattern_quality.front().first;
  std::size_t seen = 0;
  for (const auto& [value, cells] : pattern_quality) {
    seen += static_cast<std::size_t>(cells);
    if (seen > rank) {
      s.median_quality = value;
      break;
    }
  }
  return s;
}

}  // namespace gh::mesh
