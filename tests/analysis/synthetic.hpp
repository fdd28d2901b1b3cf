#pragma once
// Synthetic packings and run directories for the analysis tests.
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "analysis/snapshot.hpp"
#include "core/atomic_file.hpp"
#include "core/csv.hpp"

namespace gh::analysis::testing {

enum class Lattice { simple_cubic, body_centred, face_centred };

// Touching spheres on a cubic lattice of constant `a` (lattice points at lo + a·(i + 1/2 + basis)),
// every sphere whose centre lies within the box grown by one radius, so that the box is filled
// periodically right up to its faces.
inline Snapshot lattice_snapshot(Lattice kind, double a, const Box& box) {
  std::vector<Vec3> basis = {Vec3(0, 0, 0)};
  double r = 0.5 * a;
  if (kind == Lattice::body_centred) {
    basis.push_back(Vec3(0.5, 0.5, 0.5));
    r = std::sqrt(3.0) / 4.0 * a;
  } else if (kind == Lattice::face_centred) {
    basis = {Vec3(0, 0, 0), Vec3(0.5, 0.5, 0), Vec3(0.5, 0, 0.5), Vec3(0, 0.5, 0.5)};
    r = a / (2.0 * std::sqrt(2.0));
  }
  std::vector<Vec3> centres;
  const Eigen::Vector3i n = ((box.size() / a).array().ceil().cast<int>() + 2).matrix();
  for (int i = -2; i < n.x(); ++i)
    for (int j = -2; j < n.y(); ++j)
      for (int k = -2; k < n.z(); ++k)
        for (const auto& b : basis) {
          const Vec3 p = box.lo + a * (Vec3(i + 0.5, j + 0.5, k + 0.5) + b);
          if ((p.array() >= box.lo.array() - r).all() && (p.array() <= box.hi.array() + r).all()) centres.push_back(p);
        }
  Snapshot s;
  s.source = "synthetic";
  s.label = "eps_0.0000";
  s.box = box;
  const auto m = static_cast<Eigen::Index>(centres.size());
  s.id.resize(m);
  s.centre.resize(3, m);
  s.radius = Eigen::VectorXd::Constant(m, r);
  s.rotation = Vec3Array::Zero(3, m);
  s.contacts = Eigen::VectorXi::Constant(m, 6);
  for (Eigen::Index p = 0; p < m; ++p) {
    s.id(p) = static_cast<int>(p);
    s.centre.col(p) = centres[p];
  }
  return s;
}

inline Box make_box(const Vec3& lo, const Vec3& hi) {
  Box b;
  b.lo = lo;
  b.hi = hi;
  return b;
}

// Snapshot file text in the DEM stage's format (the columns this stage does not read are zero).
inline std::string snapshot_text(const Snapshot& s) {
  std::vector<std::string> comments = {
      "box " + std::to_string(s.box.lo.x()) + " " + std::to_string(s.box.lo.y()) + " " + std::to_string(s.box.lo.z()) +
          " " + std::to_string(s.box.hi.x()) + " " + std::to_string(s.box.hi.y()) + " " + std::to_string(s.box.hi.z()),
      "eps1 " + std::to_string(s.eps1) + " step " + std::to_string(s.step) + " time " + std::to_string(s.time)};
  CsvWriter w({"id", "x", "y", "z", "r", "vx", "vy", "vz", "wx", "wy", "wz", "rotx", "roty", "rotz", "ux", "uy", "uz",
               "dx", "dy", "dz", "contacts"},
              comments);
  for (Eigen::Index p = 0; p < s.size(); ++p) {
    const Vec3 c = s.centre.col(p), rot = s.rotation.col(p);
    const Vec3 u = s.displacement.cols() == s.size() ? Vec3(s.displacement.col(p)) : Vec3::Zero();
    const double row[21] = {double(s.id(p)), c.x(), c.y(), c.z(), s.radius(p), 0, 0, 0, 0, 0, 0, rot.x(), rot.y(),
                            rot.z(), u.x(), u.y(), u.z(), 0, 0, 0, double(s.contacts(p))};
    w.row(row, 21);
  }
  return w.text();
}

}  // namespace gh::analysis::testing
