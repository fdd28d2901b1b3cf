#pragma once
// Unit conversions. SI in the code (radians); degrees only where a user reads or writes them.
#include <numbers>

namespace gh {

inline constexpr double kRadiansPerDegree = std::numbers::pi / 180.0;  // degrees → radians: × this
inline constexpr double kDegreesPerRadian = 180.0 / std::numbers::pi;  // radians → degrees: × this

}  // namespace gh
