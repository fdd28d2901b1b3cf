#pragma once
// The calibrated vortex threshold (issue 17): a persistence threshold per section set by the null
// model's surrogates (hhd/field.hpp) instead of a fraction of the section's range.
//
// A surrogate is the decomposed field with its fluctuations permuted among the grains, decomposed
// on the same mesh with the same solvers and sampled on the same section. All its persistent
// extrema (both kinds, persistence > 0) are noise by construction. The expected number of false
// vortices that a threshold τ lets through on that section is the mean number of surrogate extrema
// per surrogate above it,
//   E[false](τ) = (1/N) Σ_k #{extrema of surrogate k with persistence > τ},
// and the section's threshold is the smallest τ with E[false](τ) ≤ α: the (⌊αN⌋+1)-th largest of
// the surrogates' persistences pooled (0 if there are fewer). α is the false-vortex budget per
// section (default 0.1). A fixed quantile q of the pooled persistences (the issue's "99th
// percentile") lets through (1 − q) times the number of noise extrema of a section, and a section
// of the 10k packing holds ≈75 of them, the tiled test section ≈700: 0.75 and 7 false vortices per
// section were measured with q = 0.99, so the budget is set on E[false] itself.
// Unlike a fraction of the range, this threshold does not depend on how strong the largest
// structure of the field is, and it says how many of the reported vortices noise alone would give.
#include <vector>

#include "vortices/sampling.hpp"

namespace gh::vortices {

inline constexpr double kDefaultFalseVortices = 0.1;

struct NullThreshold {
  double threshold = 0;       // absolute persistence, in the potential's units
  double expected_false = 0;  // E[false] of the header
  double mean_extrema = 0;    // mean number of (persistence > 0) extrema per surrogate
  int surrogates = 0;
};

// `maps[k]` is surrogate k's map of one section; `false_budget` is α. InputError if there is no map
// or α < 0.
NullThreshold null_threshold(const std::vector<GridMap>& maps, double false_budget);

}  // namespace gh::vortices
