#pragma once
// Temporal coherence of vortices (issue 17): are the vortices of one increment window found again
// in another (the window just before it), more often than chance?
//
// A vortex of window A counts as matched when window B has an extremum of the same kind on the
// same section within `radius` (default one d50 ≈ two grid spacings). The null model keeps B's
// extrema and their kinds but puts each at a uniformly random valid point of its section (a
// position shuffle), `shuffles` times with a fixed seed: p = (1 + #{shuffles matching at least as
// many}) / (1 + shuffles), one-sided.
#include <cstdint>
#include <vector>

#include "vortices/io.hpp"
#include "vortices/lines.hpp"

namespace gh::vortices {

struct Coherence {
  int vortices = 0;       // of window A, on the sections compared
  int matched = 0;
  double null_mean = 0;   // mean matches under the position shuffle
  double p_value = 1;
  int shuffles = 0;
};

// `maps[s]` and `sections[s]`: window A's reported sections (the valid points of each map are where
// B's extrema are shuffled to); `other`: window B's extrema.csv records, matched by section depth.
Coherence coherence(const std::vector<GridMap>& maps, const std::vector<SectionExtrema>& sections,
                    const std::vector<io::ExtremumRow>& other, double radius, int shuffles, std::uint64_t seed);

}  // namespace gh::vortices
