#pragma once
// The precursor (issue 6): does an indicator at strain ε1 already point at the final shear zone?
//
// Configurations are related by the affine map between the specimen's x–y sections (normalised
// coordinates ξ = (x - x0)/(x1 - x0), η = (y - y0)/(y1 - y0)): the final zone, found in the last
// snapshot, is carried back to the section of every earlier snapshot this way. Area ratios are
// invariant under that map, so the zone's share of the section area is the same at every strain.
#include <Eigen/Core>
#include <numbers>
#include <optional>
#include <vector>

#include "analysis/shear_zone.hpp"

namespace gh::analysis {

// Maps a point of section `from` to the same normalised position in section `to`.
Eigen::Vector2d map_between(const Rect2d& from, const Rect2d& to, const Eigen::Vector2d& p);

struct MatchCriteria {
  double max_angle_difference = 10.0 * std::numbers::pi / 180.0;  // rad
  double min_contrast = 2.0;  // (peak - background) / noise of the detection
  // The offset criterion is fixed: the final zone's centre point must lie within half the final
  // thickness of the (mapped) detected centre line.
};

struct BandComparison {
  bool matches = false;
  double angle_difference = 0.0;  // acute angle between the mapped detected line and the final line, rad
  double offset = 0.0;            // distance from the final zone's centre point to the mapped line, m
};

// Compares a zone detected in `section` with the final zone in `final_section`. An unfound zone never matches.
BandComparison compare_to_final(const ShearZone& zone, const Rect2d& section, const ShearZone& final_zone,
                                const Rect2d& final_section, const MatchCriteria& criteria);

struct VortexShare {
  int total = 0;               // vortex centres considered
  int inside = 0;              // of them, inside the final zone (after mapping to the final section)
  double fraction = 0.0;       // inside / total (0 when there are none)
  double area_share = 0.0;     // area of the final zone ∩ section / section area
  double enrichment = 0.0;     // fraction / area_share
  double p_value = 1.0;        // P(X >= inside), X ~ Binomial(total, area_share): chance of this many by luck
};

VortexShare vortex_share(const std::vector<Eigen::Vector2d>& points, const Rect2d& section, const ShearZone& final_zone,
                         const Rect2d& final_section);

// P(X >= k) for X ~ Binomial(n, p).
double binomial_upper_tail(int n, int k, double p);

// Density of points (m⁻²) on the grid, Gaussian kernel of standard deviation sigma: a map the zone
// detector can read, so that vortices are located by the same criterion as rotations and void ratio.
Eigen::ArrayXXd point_density(const Grid2D& grid, const std::vector<Eigen::Vector2d>& points, double sigma);

// "Identified from ε_k on": the first index k whose entry is true and after which every available
// entry is true too (entries without data, nullopt, are skipped). nullopt if there is none.
std::optional<std::size_t> earliest_persistent(const std::vector<std::optional<bool>>& identified);

}  // namespace gh::analysis
