#pragma once
// The built-in small plane strain example (`grainhodge run --out DIR` without a scenario): every
// stage of the pipeline run as the user would run it, one subcommand after the other.
#include <filesystem>

#include "command.hpp"

namespace gh::cli {

// Writes DIR/specimen.toml and DIR/scenario.toml, then runs specimen → run → hhd and vortices at
// each snapshot → analyze → report into DIR. Refuses a non-empty DIR unless `force`.
void run_builtin_example(const std::filesystem::path& dir, bool force, const Global& global);

}  // namespace gh::cli
