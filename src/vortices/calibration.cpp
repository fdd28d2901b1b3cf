#include "vortices/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "core/error.hpp"
#include "vortices/extrema.hpp"

namespace gh::vortices {

NullThreshold null_threshold(const std::vector<GridMap>& maps, double false_budget) {
  if (maps.empty()) throw InputError("null threshold: no surrogate maps");
  if (!(false_budget >= 0)) throw InputError("null threshold: the false-vortex budget must be ≥ 0");
  std::vector<double> pooled;
  for (const GridMap& m : maps)
    for (const Extremum& e : persistent_extrema_above(m, 0)) pooled.push_back(e.persistence);
  NullThreshold t;
  t.surrogates = static_cast<int>(maps.size());
  t.mean_extrema = static_cast<double>(pooled.size()) / t.surrogates;
  std::sort(pooled.begin(), pooled.end(), std::greater<>());
  const auto allowed = static_cast<std::size_t>(std::floor(false_budget * t.surrogates));
  t.threshold = allowed < pooled.size() ? pooled[allowed] : 0.0;
  double above = 0;
  for (const double p : pooled) above += p > t.threshold ? 1 : 0;
  t.expected_false = above / t.surrogates;
  return t;
}

}  // namespace gh::vortices
