#pragma once
// The input of `grainhodge hhd`: a node CSV (x,y(,z),dx,dy(,dz)) or a DEM snapshot, whose other
// columns are ignored. Kept apart from the command so that it can be tested and fuzzed alone.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "hhd/decompose.hpp"

namespace gh::hhd {

// Parses the node table; `source` names it in errors. dim is 2 or 3; with `need_radii` (regular
// mesh) a positive column `r` is required. InputError naming the file (and line) for anything the
// CSV reader refuses, a missing column, no rows, a non-positive radius (the column r is read whenever
// it is present), or two rows at the same
// point (the mesh would merge them and the field would lose a node).
// Which increment of a DEM snapshot is decomposed: `steps` = 0 the strain window's dx,dy(,dz);
// steps = k > 0 the columns dx_<k>,dy_<k>(,dz_<k>) (output.increment_steps: the last k steps); with
// `until` = j > 0 as well, dx_<k> − dx_<j>: the k − j steps that end j steps before the snapshot
// (so 2 and 1 give the iteration before the last one: two consecutive one-step windows).
struct IncrementChoice {
  long steps = 0;
  long until = 0;
};
// `increment_steps` receives the actual number of DEM steps of the chosen increment from the
// snapshot's `# increments window <n> steps <k>:<n_k> ...` line (0 when the file has none).
Input parse_input(std::string_view text, const std::string& source, int dim, bool need_radii, IncrementChoice increment = {},
                  std::int64_t* increment_steps = nullptr);
Input read_input(const std::filesystem::path& path, int dim, bool need_radii, IncrementChoice increment = {},
                 std::int64_t* increment_steps = nullptr);

}  // namespace gh::hhd
