#pragma once
// Exact volume of the intersection of a sphere with an axis-aligned box (closed form, no sampling),
// and its 2D analogue, the area of a disc and a rectangle.
#include "core/geometry.hpp"

namespace gh::analysis {

// Volume of {p : |p - centre| <= radius} ∩ box, in m³. Exact up to rounding: the box is written by
// inclusion–exclusion over its 8 corners as a signed sum of "corner regions" {x>=a, y>=b, z>=c} of the
// ball, each of which has a closed form (docs/analysis.md derives it). radius <= 0 or an empty box gives 0.
double sphere_box_volume(const Vec3& centre, double radius, const Box& box);

// Volume of the unit ball ∩ {x >= a, y >= b, z >= c} for any a, b, c (values <= -1 impose no bound).
// Exposed for tests of the building block; sphere_box_volume is the function to use.
double unit_ball_corner_region(double a, double b, double c);

// 2D: area of the disc {(x, y) : |(x, y) − (cx, cy)| <= radius} ∩ [x0, x1] × [y0, y1], in m², exact
// up to rounding (inclusion–exclusion over the rectangle's 4 corners of the quadrant regions
// {x >= a, y >= b} of the disc, each in closed form). radius <= 0 or an empty rectangle gives 0.
double disc_rectangle_area(double cx, double cy, double radius, double x0, double x1, double y0, double y1);

// Area of the unit disc ∩ {x >= a, y >= b} for any a, b (values <= -1 impose no bound); for tests.
double unit_disc_corner_region(double a, double b);

}  // namespace gh::analysis
