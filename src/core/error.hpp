#pragma once
// The two kinds of failure a user can meet, mapped to the command line's exit codes.
#include <stdexcept>
#include <string>

namespace gh {

// Bad input (config, data file, impossible geometry): the command exits with code 2 before any work.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A failure while working (solver did not converge, watchdog fired, disk full): exit code 1.
struct RuntimeFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace gh
