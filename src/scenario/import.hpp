#pragma once
// Other codes' simulations as our snapshots (docs/import.md): two frames of a LAMMPS/LIGGGHTS dump
// matched by id become a snapshot file (scenario/output.hpp's format, written by the same writer)
// that `grainhodge hhd`, `vortices` and `analyze` read like one of our runs'.
#include <filesystem>

#include "specimen/lammps_dump.hpp"

namespace gh::scenario {

// Writes `csv`: the spheres of `frame` (ids, positions, radii, velocities and angular velocities
// when the dump has them), its box as the walls, the increment dx,dy,dz = x(frame) − x(reference)
// of each sphere matched by id (also written as the displacement ux,uy,uz), `step` the frame's
// timestep and the window its timestep difference. What a dump does not hold is written as 0:
// the cumulative rotation (so `analyze`'s rotation maps are empty of meaning) and the contact
// counts. InputError when a sphere of either frame is missing from the other, or its radius differs.
void write_imported_snapshot(const std::filesystem::path& csv, const specimen::DumpFrame& frame,
                             const specimen::DumpFrame& reference);

// The frame as it was `dt` seconds earlier if every sphere had moved at its velocity: positions
// x − v·dt, the same timestep (so the increment x(frame) − x(this) is v·dt, for a file with one
// frame and velocities). InputError if the frame has no velocities or dt is not positive and finite.
specimen::DumpFrame frame_before_by_velocity(const specimen::DumpFrame& frame, double dt);

}  // namespace gh::scenario
