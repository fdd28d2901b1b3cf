#pragma once
// Size and strength of a vortex from its potential map (issue 17).
//
// The divergence-free part is r = ∇×(ψ e_z) with ψ the sampled potential (v_z; 2D ψ), so its swirl
// around a centre is u_θ = r·e_θ = −∂ψ/∂ρ. Averaged over rings of radius ρ about the extremum,
// u_θ(ρ) = −dΨ/dρ with Ψ(ρ) the ring mean of ψ: the ring-averaged swirl follows from the ring means
// of the map alone. Its peak ρ* is the vortex's core radius in the sense of the radius of maximum
// swirl velocity (for a Lamb–Oseen vortex ρ* = 1.1209 r_c), so
//   diameter    = 2ρ*,
//   circulation = 2πρ* u_θ(ρ*) = ∮ r·dl around that circle, counter-clockwise seen from +z
//                 (negative for a right-handed vortex, a minimum of ψ).
// Why not the basin of the extremum at its death level: a vortex with net circulation has a
// potential that keeps growing like log ρ away from its core, so its basin reaches out to the next
// extremum or to the border, and its area measures the spacing of the vortices, not their size.
//
// Discretisation: rings of width h (the grid spacing) about the extremum's grid node, ring k holding
// the valid points with round(ρ/h) = k; u_θ at (k + ½)h from consecutive ring means, the peak refined
// by a parabola through three. The profile stops at the first ring that is less than half valid (the
// specimen's edge) or at max_radius. No peak inside (u_θ still rising at the last ring, or never of
// the vortex's sense): NaN.
#include "vortices/extrema.hpp"

namespace gh::vortices {

struct VortexSize {
  double diameter = std::numeric_limits<double>::quiet_NaN();
  double circulation = std::numeric_limits<double>::quiet_NaN();
  double peak_swirl = std::numeric_limits<double>::quiet_NaN();  // u_θ(ρ*) in the vortex's sense, ≥ 0
};

VortexSize measure_vortex(const GridMap& map, const Extremum& e, double max_radius);

// Fills diameter and circulation of each extremum.
void measure_vortices(const GridMap& map, std::vector<Extremum>& extrema, double max_radius);

}  // namespace gh::vortices
