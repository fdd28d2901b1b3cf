#pragma once
// The snapshot file's format in one place: its columns and the comment lines before the header,
// each with one writer and one reader used by every stage (the run writes snapshots, the specimen
// stage writes and reads packings with the same `# box` line, the HHD stage reads the increments
// line, the analysis the box and the state).
//
//   # box x0 y0 z0 x1 y1 z1                        walls (or the packing's box) [m]
//   # dimension 2                                  2D only: a layer of spheres in plane motion,
//                                                  the box's z range is the layer's thickness
//   # eps1 <value> step <n> time <t>               the run's state
//   # increments window <n> [steps <k>:<n_k> ...]  steps of each increment window
//   id,x,y,z,r,vx,vy,vz,wx,wy,wz,rotx,roty,rotz,ux,uy,uz,dx,dy,dz,contacts[,dx_<k>,dy_<k>,dz_<k> ...]
//
// Comment lines are written without the '#' (core/csv.hpp CsvWriter adds it) and read from a
// CsvTable's comments. Malformed lines are InputErrors naming the file and line.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/csv.hpp"
#include "core/geometry.hpp"

namespace gh::io {

// The fixed columns of a snapshot, in order.
inline constexpr const char* kSnapshotHeader = "id,x,y,z,r,vx,vy,vz,wx,wy,wz,rotx,roty,rotz,ux,uy,uz,dx,dy,dz,contacts";
std::vector<std::string> snapshot_columns();

// The increment columns of a window of k steps (dx_k, dy_k, dz_k); k = 0: the strain window's
// dx, dy, dz.
std::array<std::string, 3> increment_columns(long k);

// `box x0 y0 z0 x1 y1 z1`, numbers exact.
std::string box_comment(const Box& box);
// The `# box` line of a table: none if it has none; InputError if malformed or empty.
std::optional<Box> find_box(const CsvTable& table);

// `dimension 2` (written for 2D only: absent means 3).
std::string dimension_comment(int dimension);
// The `# dimension` line's value, 3 without one; InputError if it is not 2 or 3.
int find_dimension(const CsvTable& table);

struct RunState {
  double eps1 = 0;
  long step = 0;
  double time = 0;
};
std::string state_comment(const RunState& state);
// The `# eps1 … step … time …` line; InputError if missing or malformed.
RunState read_state(const CsvTable& table);

struct StepWindow {
  long nominal = 0;         // k of output.increment_steps
  std::int64_t steps = 0;   // the steps it actually spans
};
std::string increments_comment(std::int64_t window_steps, const std::vector<StepWindow>& windows);
// The actual steps of window k (0: the strain window) from the increments line; 0 if not given.
std::int64_t increment_steps(const CsvTable& table, long k);

}  // namespace gh::io
