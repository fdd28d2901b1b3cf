#pragma once
// Packing files: the `x,y,z,r` CSV (metres) every scenario loads and other DEM codes exchange.
// An optional comment line `# box x0 y0 z0 x1 y1 z1` gives the walls' positions.
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry.hpp"

namespace gh::specimen {

struct Packing {
  Vec3Array centres;         // [m]
  Eigen::VectorXd radii;     // [m]
  std::optional<Box> box;    // the walls, if the file names them
  // 2: a layer of spheres in plane motion (docs/physics.md, "2D"): every centre at one z inside
  // the box, whose z range is the layer's thickness t, the depth over which forces make stresses.
  int dimension = 3;

  std::size_t size() const { return static_cast<std::size_t>(radii.size()); }
  // The box if given, else the spheres' bounding box.
  Box walls() const;
  // Solid volume Σ 4/3·π·R³; in 2D the discs' Σ π·R²·t, so that with the box's volume A·t the
  // void ratio is the 2D one, (A − Σ π·R²)/Σ π·R².
  double solid_volume() const;
};

// Reads a packing CSV. Throws InputError naming file and line for missing columns, non-numeric or
// non-finite fields, non-positive radii, duplicate centres, an invalid box or dimension line, no
// spheres, or in 2D no box or centres off one plane inside it.
// The smallest box holding every sphere (centres ± radii): the walls of a file that gives none.
Box bounding_box(const Vec3Array& centres, const Eigen::VectorXd& radii);

Packing read_packing(const std::filesystem::path& path);
Packing parse_packing(const std::string& text, const std::string& source);

// Writes it atomically, with the box line when present; `comments` follow as further '#' lines.
void write_packing(const std::filesystem::path& path, const Packing& p, const std::vector<std::string>& comments = {});

}  // namespace gh::specimen
