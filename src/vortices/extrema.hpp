#pragma once
// Vortex centres: local extrema of a sampled potential, filtered by 0-dimensional topological
// persistence.
//
// Sign convention (docs/vortices.md has the proof). The divergence-free part of the HHD is
// r = ∇×(v_z e_z) = (∂_y v_z, −∂_x v_z, 0), whose vorticity is ω_z = ∂_x r_y − ∂_y r_x = −Δv_z. At a
// minimum of v_z, Δv_z > 0 so ω_z < 0: the grains turn CLOCKWISE when the section is seen from the +z
// side (looking along −z, x to the right and y up), i.e. the rotation vector points along −z. The paper
// calls minima right-handed; maxima (ω_z > 0, counter-clockwise seen from +z) left-handed.
#include <limits>
#include <string_view>
#include <vector>

#include "io/vortex_tables.hpp"
#include "vortices/sampling.hpp"

namespace gh::vortices {

// right | left, with their text in extrema.csv and lines.csv (io/vortex_tables.hpp).
using io::Handedness;
using io::handedness_name;
using io::handedness_sign;
using io::parse_handedness;

struct Extremum {
  Eigen::Index i = 0, j = 0;  // grid node
  double x = 0, y = 0;        // its position
  double value = 0;           // the potential there
  Handedness kind = Handedness::right;  // minimum → right, maximum → left
  // Persistence: for a minimum, the level at which its sublevel-set component first meets a lower
  // minimum's component or the border of the valid region, minus its own value (maxima: the same
  // on −f). The border acts as the oldest component: the potential there is set by the boundary
  // conditions, so an extremum is measured against it (persistence relative to the border).
  double persistence = 0;
  // Size and strength (vortices/size.hpp), NaN until measured or where the profile has no peak:
  // the diameter 2ρ* of the circle of peak ring-averaged swirl [m] and the circulation around it,
  // Γ = ∮ r·dl counter-clockwise seen from +z [units of the potential; m² for v_z of displacements]
  // (negative for right-handed vortices).
  double diameter = std::numeric_limits<double>::quiet_NaN();
  double circulation = std::numeric_limits<double>::quiet_NaN();
};

// Default persistence threshold, as a fraction of the section's value range (max − min over the
// valid grid points): 5 %, which recovered exactly the planted vortices in the prototype study of
// docs/vortices.md at 5 % and 20 % displacement noise.
inline constexpr double kDefaultPersistenceFraction = 0.05;

// Interior local minima and maxima of `map` whose persistence exceeds relative_threshold·range,
// sorted by decreasing persistence; range = max − min over the valid grid points. Neighbourhood: the 8
// surrounding grid points; masked (NaN) points are not part of the domain. The border of the valid
// region (points with a masked or off-grid neighbour) never holds a reported extremum: there the
// potential is set by the boundary condition, not by a vortex.
// Equal values are ordered by grid index (simulation of simplicity): a flat minimum plateau counts
// once, and an equal-valued neighbour merging in adds a pair of zero persistence, which the strict
// comparison (persistence > threshold) rejects. relative_threshold = 0 therefore keeps every strict
// 8-neighbourhood extremum (and each lowest/highest plateau once). InputError if it is < 0.
std::vector<Extremum> persistent_extrema(const GridMap& map, double relative_threshold = kDefaultPersistenceFraction);

// The same with an absolute threshold (in the potential's units): persistence > threshold.
// InputError if it is < 0 or NaN.
std::vector<Extremum> persistent_extrema_above(const GridMap& map, double threshold);

// max − min of the map's valid values (0 for a map without valid points).
double value_range(const GridMap& map);

}  // namespace gh::vortices
