#pragma once
// Exact volume of the intersection of a sphere with an axis-aligned box (closed form, no sampling).
#include "core/geometry.hpp"

namespace gh::analysis {

// Volume of {p : |p - centre| <= radius} ∩ box, in m³. Exact up to rounding: the box is written by
// inclusion–exclusion over its 8 corners as a signed sum of "corner regions" {x>=a, y>=b, z>=c} of the
// ball, each of which has a closed form (docs/analysis.md derives it). radius <= 0 or an empty box gives 0.
double sphere_box_volume(const Vec3& centre, double radius, const Box& box);

// Volume of the unit ball ∩ {x >= a, y >= b, z >= c} for any a, b, c (values <= -1 impose no bound).
// Exposed for tests of the building block; sphere_box_volume is the function to use.
double unit_ball_corner_region(double a, double b, double c);

}  // namespace gh::analysis
