#pragma once
// LAMMPS / LIGGGHTS text dump files (`dump custom`), the way other codes' simulations come in
// (docs/import.md): frames of `ITEM: TIMESTEP`, `ITEM: NUMBER OF ATOMS`, `ITEM: BOX BOUNDS` (orthogonal
// or triclinic header, any boundary flags) and `ITEM: ATOMS` with named columns: id, x y z (or xu yu
// zu, unwrapped), radius (or diameter), optionally vx vy vz and omegax omegay omegaz.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/geometry.hpp"

namespace gh::specimen {

struct DumpFrame {
  std::int64_t timestep = 0;
  Box box;                         // the box bounds [m] (a triclinic box: its bounding box)
  std::string boundary;            // the flags after BOX BOUNDS, e.g. "ff ff ff" or "xy xz yz pp pp ff"
  std::vector<std::int64_t> id;    // in file order
  Vec3Array position;              // [m]
  Eigen::VectorXd radius;          // [m]
  bool has_velocity = false, has_angular_velocity = false;
  Vec3Array velocity;              // [m/s], when has_velocity
  Vec3Array angular_velocity;      // [rad/s], when has_angular_velocity
  std::size_t size() const { return id.size(); }
};

// Every frame of the file, in file order. InputError naming the source and line for: an unknown
// ITEM, a truncated frame (fewer atom lines than NUMBER OF ATOMS), missing columns (id, positions,
// radius or diameter), non-numeric or non-finite values, non-positive radii, duplicate ids in a
// frame, a triclinic box with tilt (not supported), scaled coordinates (xs ys zs: not supported),
// or no frame at all.
std::vector<DumpFrame> parse_lammps_dump(std::string_view text, const std::string& source);
std::vector<DumpFrame> read_lammps_dump(const std::filesystem::path& path);

}  // namespace gh::specimen
