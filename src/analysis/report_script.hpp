#pragma once
// Locating and running scripts/report.py for `grainhodge report`.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace gh::analysis {

// Where report.py is looked for, first match wins:
//   1. the environment variable GH_REPORT_SCRIPT;
//   2. next to the executable's tree: <exe>/../share/grainhodge/report.py (an install) and
//      <exe>/../../../scripts/report.py (a build tree build/apps/grainhodge/grainhodge in the source);
//   3. the source tree the program was built from (compile definition GH_REPORT_SCRIPT_SOURCE).
std::vector<std::filesystem::path> report_script_candidates();
std::optional<std::filesystem::path> find_report_script();

// Runs `python script args...` without a shell and returns its exit status (127 if it cannot start).
int run_program(const std::string& python, const std::vector<std::string>& args);

}  // namespace gh::analysis
