#pragma once
// Snapshot files of a compression test.
//
// CSV (consumed by the HHD and analysis stages; the format is fixed, see src/analysis/snapshot.hpp):
//   # box x0 y0 z0 x1 y1 z1          current wall positions [m]
//   # eps1 <value> step <n> time <t>
//   id,x,y,z,r,vx,vy,vz,wx,wy,wz,rotx,roty,rotz,ux,uy,uz,dx,dy,dz,contacts
// rows in id order. ParaView: one legacy ASCII VTK polydata file per snapshot (points with the
// same per-sphere fields) and a .pvd collection indexed by ε1.
#include <filesystem>
#include <string>
#include <vector>

#include "core/geometry.hpp"
#include "dem/spheres.hpp"

namespace gh::scenario {

inline const char* kSnapshotHeader = "id,x,y,z,r,vx,vy,vz,wx,wy,wz,rotx,roty,rotz,ux,uy,uz,dx,dy,dz,contacts";

struct SnapshotView {
  double eps1 = 0.0;
  std::int64_t step = 0;
  double time = 0.0;
  Box box;
  const dem::Spheres* spheres = nullptr;
  const std::vector<int>* contacts = nullptr;  // sphere–sphere contacts per sphere (engine order)
  const Vec3Array* window_start = nullptr;     // positions at ε1 − Δε (engine order)
  const std::vector<std::size_t>* id_order = nullptr;  // engine indices sorted by id
};

void write_snapshot_csv(const std::filesystem::path& path, const SnapshotView& v);
void write_snapshot_vtk(const std::filesystem::path& path, const SnapshotView& v);

struct PvdEntry {
  double eps1;
  std::string file;  // relative to the .pvd
};
void write_pvd(const std::filesystem::path& path, const std::vector<PvdEntry>& entries);

}  // namespace gh::scenario
