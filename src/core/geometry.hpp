#pragma once
// Small geometric value types shared by all stages. Units: metres.
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace gh {

using Vec3 = Eigen::Vector3d;
// One 3-vector per column: column i belongs to sphere (or node) i.
using Vec3Array = Eigen::Matrix3Xd;
// One flag per node, cell or unknown (1: set): virtual nodes, fixed unknowns, cell selections.
using Mask = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1>;

// Axis-aligned box; x = width b, y = height h (loading), z = depth l (out of plane).
struct Box {
  Vec3 lo = Vec3::Zero();
  Vec3 hi = Vec3::Zero();
  Vec3 size() const { return hi - lo; }
  double volume() const { return size().prod(); }
  bool valid() const { return (hi.array() > lo.array()).all(); }
};

}  // namespace gh
