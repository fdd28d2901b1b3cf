#pragma once
// Snapshot files of a compression test.
//
// CSV (consumed by the HHD and analysis stages; the format: src/io/snapshot_format.hpp), rows in id
// order. dx,dy,dz: the increment over the strain window (n steps); dx_<k>,dy_<k>,dz_<k>:
// over the k steps before the snapshot (output.increment_steps; n_k = k but for a snapshot that
// came a step earlier or later than predicted, and n_k < k right after ε1 = 0).
//
// ParaView (XDMF + HDF5, src/io/xdmf.hpp), series over ε1 (ParaView's time) in snapshots/:
//   particles.xdmf  spheres as points: id, radius, contacts, velocity, angular_velocity, rotation
//                   (cumulative), displacement (from the start of shearing), increment (over the
//                   snapshot's window Δε1)
//   walls.xdmf      the rigid walls as quadrilaterals of the current box, cell array `face`
//                   (0 x−, 1 x+, 2 y−, 3 y+, 4 z−, 5 z+)
//   membrane.xdmf   the membrane's surface, when the view carries one
// each step's arrays in <stem>.h5 (groups /particles, /walls, /membrane).
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry.hpp"
#include "core/archive.hpp"
#include "io/snapshot_format.hpp"
#include "io/xdmf.hpp"
#include "scenario/snapshot_schedule.hpp"
#include "dem/engine.hpp"
#include "dem/spheres.hpp"

namespace gh::scenario {

using io::kSnapshotHeader;

// A surface drawn next to the walls (a membrane): faces are triangles (3 × F) or quadrilaterals
// (4 × F) of node indices into `nodes` (3 × N) [m].
struct SurfaceMesh {
  Eigen::Matrix3Xd nodes;
  Eigen::MatrixXi faces;
};

struct SnapshotView {
  int dimension = 3;  // 2: a layer in plane motion (the box's z range is the layer; no z walls)
  double eps1 = 0.0;
  std::int64_t step = 0;
  double time = 0.0;
  Box box;
  const dem::Spheres* spheres = nullptr;
  const std::vector<int>* contacts = nullptr;  // sphere–sphere contacts per sphere (engine order)
  const Vec3Array* window_start = nullptr;     // positions at ε1 − Δε (engine order)
  const std::vector<std::size_t>* id_order = nullptr;  // engine indices sorted by id
  std::int64_t window_steps = 0;                // steps of the strain window
  // Further increments: nominal step count k, actual steps, positions at their start (engine order).
  struct StepWindow {
    long nominal = 0;
    std::int64_t steps = 0;
    const Vec3Array* start = nullptr;
  };
  std::vector<StepWindow> step_windows;
  // Faces of `box` that are rigid walls, drawn in walls.xdmf (x−, x+, y−, y+, z−, z+); a face kept
  // by a membrane is not a wall.
  std::array<bool, 6> wall_faces = {true, true, true, true, true, true};
  const SurfaceMesh* membrane = nullptr;  // drawn in membrane.xdmf if set
};

void write_snapshot_csv(const std::filesystem::path& path, const SnapshotView& v);

class ParaviewSeries;

// One snapshot's files in `dir` (snapshots/): <stem>.csv, with `contacts` its contact list
// contacts_<stem>.csv (io/contacts_csv.hpp: the engine's contacts and external loads by sphere
// id), and with a `paraview` series (created on the
// first snapshot) its ParaView step. Both tests write their snapshots through it.
void write_snapshot_files(const std::filesystem::path& dir, const std::string& stem, const SnapshotView& v, const dem::Engine& engine,
                          bool contacts, std::optional<ParaviewSeries>* paraview);

// The view's increments from a reached snapshot target: its strain window (start positions and
// steps) and the step windows it captured, with v.step already set.
void set_windows(SnapshotView& v, const SnapshotTarget& t);

// The grids of one snapshot, as written to the ParaView series.
xdmf::Grid particles_grid(const SnapshotView& v);
std::optional<xdmf::Grid> walls_grid(const SnapshotView& v);  // none if no face is a wall

// The ParaView series of a run in `dir` (snapshots/): `add` writes <stem>.h5 and rewrites
// particles.xdmf, walls.xdmf and membrane.xdmf (those that have steps) atomically.
class ParaviewSeries {
 public:
  explicit ParaviewSeries(const std::filesystem::path& dir);
  void add(const std::string& stem, const SnapshotView& v);
  // The series' steps, for checkpoints (the .h5 files are on disk already).
  void save(ArchiveWriter& out) const;
  void load(ArchiveReader& in);

 private:
  std::filesystem::path dir_;
  xdmf::Series particles_, walls_, membrane_;
};

}  // namespace gh::scenario
