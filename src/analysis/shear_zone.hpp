#pragma once
// Shear zone of a 2D map (rotation, void ratio, vortex density): the straight band along which the
// field is highest, its inclination and its thickness across the band.
//
// Criterion (docs/analysis.md): the direction and position come from the least-squares fit of a
// straight top-hat band (two levels, inside and outside a strip) over all directions, offsets and
// widths; a line or ridge criterion is fooled by the long diagonal of a band clipped by the sides of
// a narrow specimen, the strip fit is not. The thickness is the full
// width at half maximum of the profile across that line: cells are binned by signed distance to the
// line, the half level is background + (peak - background)/2 with the background the mean of the map
// outside the fitted strip,
// and the two crossings are interpolated linearly. The centre line is then moved to the middle of them.
#include <Eigen/Core>
#include <cmath>
#include <numbers>

#include "analysis/cell_maps.hpp"

namespace gh::analysis {

// Axis-aligned rectangle in the x–y plane (a section of the specimen).
struct Rect2d {
  Eigen::Vector2d lo = Eigen::Vector2d::Zero(), hi = Eigen::Vector2d::Zero();
  double area() const { return (hi - lo).prod(); }
  Eigen::Vector2d centre() const { return 0.5 * (lo + hi); }
};
// The x–y extents of a box (the section the extrema of the vortex stage lie in).
Rect2d xy_section(const Box& box);
// The rectangle spanned by the cell centres of a grid.
Rect2d grid_extent(const Grid2D& grid);

struct ShearZone {
  bool found = false;  // false for a constant or too small map
  Eigen::Vector2d normal = Eigen::Vector2d::UnitY();  // unit normal of the centre line
  double offset = 0.0;                                 // centre line: normal·p = offset (m)
  double angle = 0.0;              // of the centre line to +x, rad, in (-π/2, π/2]; > 0 rises with x
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();    // point of the centre line nearest the map centre
  Eigen::Vector2d start = Eigen::Vector2d::Zero(), end = Eigen::Vector2d::Zero();  // line inside the map
  double thickness = 0.0;           // full width at half maximum across the band, m
  bool thickness_truncated = false; // the profile did not fall to half level on some side (map edge)
  double peak = 0.0;                // profile maximum
  double background = 0.0;          // mean of the map outside the fitted strip
  double noise = 0.0;               // spread there: 1.4826 × median absolute deviation (std. dev. if 0)
  double contrast = 0.0;            // (peak - background) / noise

  Eigen::Vector2d direction() const { return {normal.y(), -normal.x()}; }
  double signed_distance(const Eigen::Vector2d& p) const { return normal.dot(p) - offset; }
  bool contains(const Eigen::Vector2d& p) const { return std::abs(signed_distance(p)) <= 0.5 * thickness; }
};

struct ShearZoneOptions {
  double angle_step = 0.5 * std::numbers::pi / 180.0;  // direction search step, rad (refined ×10)
  double bin_width_cells = 0.5;  // width of the distance bins (strip fit and profile), in grid steps
};

// `values` is grid.nx × grid.ny; NaN cells are ignored.
ShearZone detect_shear_zone(const Grid2D& grid, const Eigen::ArrayXXd& values, const ShearZoneOptions& options = {});

// Means of the map over the cells inside / outside the zone (NaN where there are none).
struct InsideOutside {
  double inside = 0.0, outside = 0.0;
};
InsideOutside zone_means(const ShearZone& zone, const Grid2D& grid, const Eigen::ArrayXXd& values);

// Exact area of the zone's strip intersected with a rectangle (convex polygon clipping), m².
double zone_area_in(const ShearZone& zone, const Rect2d& rect);

}  // namespace gh::analysis
