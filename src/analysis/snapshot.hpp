#pragma once
// A DEM snapshot as the analysis needs it, read from RUN_DIR/snapshots/eps_<eps1>.csv.
//
// File format (written by the DEM stage): comment `# box x0 y0 z0 x1 y1 z1` (current extents of the
// walls/membrane), comment `# eps1 <value> step <n> time <t>`, header
// `id,x,y,z,r,vx,vy,vz,wx,wy,wz,rotx,roty,rotz,ux,uy,uz,dx,dy,dz,contacts`. SI units; rot is the
// cumulative rotation vector since the start in rad. Only the columns used here are required.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/geometry.hpp"

namespace gh::analysis {

struct Snapshot {
  std::string source;        // file name, for messages
  std::string label;         // file stem, e.g. "eps_0.0150"; names the outputs of this snapshot
  double eps1 = 0.0;         // vertical strain u1/h0
  long step = 0;
  double time = 0.0;         // s
  Box box;                   // current bounding box of walls/membrane, m
  int dimension = 3;         // 2: a layer in plane motion ('# dimension 2'; the box's z range is the layer)
  Eigen::VectorXi id;        // sphere ids
  Vec3Array centre;          // m
  Eigen::VectorXd radius;    // m
  Vec3Array rotation;        // cumulative rotation vector, rad
  Eigen::VectorXi contacts;  // sphere–sphere contacts of each sphere
  Vec3Array displacement;    // x − x_ref since the run's reference state, m (columns ux,uy,uz; empty without them)
  Eigen::Index size() const { return radius.size(); }
};

// Parses snapshot text; InputError naming `source` (and the line) on anything malformed: missing or
// malformed box/eps1 comments, missing columns, negative radius or contact count, empty box.
Snapshot parse_snapshot(std::string_view text, const std::string& source);
Snapshot read_snapshot(const std::filesystem::path& path);

// The snapshot files of a run, sorted by the strain in their names (eps_<value>.csv). InputError if
// the folder is missing, holds none, or holds an eps_* file whose name is not a number.
std::vector<std::filesystem::path> list_snapshots(const std::filesystem::path& run_dir);

// Mass-median diameter d50: the diameter below which half of the solid volume lies (m).
double mass_median_diameter(const Eigen::VectorXd& radius);

}  // namespace gh::analysis
