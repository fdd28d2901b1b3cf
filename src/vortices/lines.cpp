#include "vortices/lines.hpp"

#include <algorithm>
#include <numeric>
#include <tuple>

#include "core/error.hpp"

namespace gh::vortices {

std::vector<VortexLine> link_vortex_lines(const std::vector<SectionExtrema>& sections, double max_distance,
                                          std::size_t min_points) {
  if (!(max_distance >= 0)) throw InputError("vortex lines: the link distance must be ≥ 0");
  std::vector<std::size_t> order(sections.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return sections[a].z < sections[b].z; });
  for (std::size_t k = 1; k < order.size(); ++k)
    if (sections[order[k]].z == sections[order[k - 1]].z)
      throw InputError("vortex lines: two sections at the same depth");

  std::vector<VortexLine> lines;
  std::vector<std::size_t> open;  // indices into `lines` of the lines that end on the previous section
  for (const std::size_t s : order) {
    const SectionExtrema& section = sections[s];
    const std::vector<Extremum>& ex = section.extrema;
    // Candidate pairs (distance, position in `open`, extremum index).
    std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
    for (std::size_t a = 0; a < open.size(); ++a) {
      const VortexLine& line = lines[open[a]];
      const Eigen::Vector2d end = line.points.back().head<2>();
      for (std::size_t e = 0; e < ex.size(); ++e) {
        if (ex[e].kind != line.kind) continue;
        const double d = (Eigen::Vector2d(ex[e].x, ex[e].y) - end).norm();
        if (d <= max_distance) pairs.emplace_back(d, a, e);
      }
    }
    std::sort(pairs.begin(), pairs.end(), [&](const auto& p, const auto& q) {
      if (std::get<0>(p) != std::get<0>(q)) return std::get<0>(p) < std::get<0>(q);
      if (std::get<1>(p) != std::get<1>(q)) return open[std::get<1>(p)] < open[std::get<1>(q)];
      return ex[std::get<2>(p)].persistence > ex[std::get<2>(q)].persistence;
    });
    std::vector<bool> line_used(open.size(), false), extremum_used(ex.size(), false);
    std::vector<std::size_t> still_open;
    for (const auto& [d, a, e] : pairs) {
      if (line_used[a] || extremum_used[e]) continue;
      line_used[a] = extremum_used[e] = true;
      lines[open[a]].points.emplace_back(ex[e].x, ex[e].y, section.z);
      still_open.push_back(open[a]);
    }
    for (std::size_t e = 0; e < ex.size(); ++e) {
      if (extremum_used[e]) continue;
      lines.push_back(VortexLine{ex[e].kind, {Eigen::Vector3d(ex[e].x, ex[e].y, section.z)}});
      still_open.push_back(lines.size() - 1);
    }
    open = std::move(still_open);
  }
  std::erase_if(lines, [&](const VortexLine& l) { return l.points.size() < min_points; });
  return lines;
}

}  // namespace gh::vortices
