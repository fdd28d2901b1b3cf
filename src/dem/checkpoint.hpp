#pragma once
// Engine checkpoints (issue 8): the complete state of an Engine, written into an archive
// (core/archive.hpp) and read back into an Engine that continues bit for bit as the original would
// have, at the same thread count.
//
//   gh::ArchiveWriter w;
//   gh::dem::save_engine(engine, w);
//   ... the caller's own state (scenario controllers, output schedule) ...
//   gh::write_archive_file(path, "grainhodge-checkpoint", 1, w);
//
//   gh::ArchiveReader r = gh::read_archive_file(path, "grainhodge-checkpoint", 1);
//   gh::dem::Engine engine = gh::dem::load_engine(r);
//   ... the caller's own state, in the order written ...
//   r.expect_end();
//
// Stored: every member of Spheres, Material, EngineParams (with the resolved thread count), every
// field of each Wall (control, servo settings and state, recorded force, moment, stiffness, work),
// time, step and rebuild counters, Energy, the sphere–sphere and sphere–wall candidate lists with
// their contact histories (shear forces, moments, normals, touching flags) in their exact order,
// and the positions at the last neighbour build. The lists are restored, not rebuilt: a rebuild
// would change when the next one happens, and with it the results. Not stored: the per-thread
// force buffers (scratch, re-created empty). docs/checkpoint.md has the layout and the guarantee.
#include <cstdint>

#include "core/archive.hpp"
#include "dem/engine.hpp"

namespace gh::dem {

// Version of the engine section's layout, stored in it; load_engine refuses any other.
inline constexpr std::int64_t kEngineStateVersion = 6;  // 3: rolling_limit_radius, the walls' stiffness rule; 4: kinematics; 5: twisting spring; 6: planar

// Appends the engine's state to `out` as one section (tag "dem-engine" ... "dem-engine-end").
void save_engine(const Engine& engine, ArchiveWriter& out);

// Reads a section written by save_engine. `threads` = 0 keeps the saved thread count (the only
// choice under which the continuation is bitwise identical, docs/physics.md); another count runs
// correctly, but rounds differently. InputError (naming the source, byte offset and section) if
// the section is truncated, of another layout version, or inconsistent (sizes that do not match,
// a contact naming a sphere or wall that does not exist).
Engine load_engine(ArchiveReader& in, int threads = 0);

}  // namespace gh::dem
