#pragma once
// The kinds of failure a user can meet, each with its own exit code of the grainhodge program
// (README "Exit codes"; main() maps them):
//   0  success
//   1  RuntimeFailure: a failure while working (solver, watchdog, consolidation, disk full)
//   2  InputError: bad input (options, config, data files, implausible values, a resource
//      estimate above the limit), found before any heavy work
//   3  OutputError: the output folder cannot be used (not writable, not a folder, not empty
//      without --force, in use by another grainhodge command)
//   4  Stopped: SIGINT/SIGTERM stopped a run after writing a checkpoint (`--resume` continues)
#include <stdexcept>
#include <string>

namespace gh {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct RuntimeFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A run stopped on request with its checkpoint written; a RuntimeFailure to library callers that
// only ask whether the run finished.
struct Stopped : RuntimeFailure {
  using RuntimeFailure::RuntimeFailure;
};

namespace exit_code {
inline constexpr int success = 0, failure = 1, input = 2, output = 3, stopped = 4;
}

}  // namespace gh
