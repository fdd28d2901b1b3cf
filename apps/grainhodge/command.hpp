#pragma once
// Subcommand registry: a cmd_<name>.cpp file defines a function that adds its CLI11 subcommand and
// registers it with a static `gh::cli::Register`; main() builds the app from the registry.
#include <CLI/CLI.hpp>
#include <exception>
#include <functional>

#include "core/guards.hpp"
#include <string>
#include <vector>

namespace gh::cli {

// Options every subcommand shares; filled before the subcommand's callback runs.
struct Global {
  int threads = 0;     // 0: OpenMP's default
  bool quiet = false;  // no progress lines
  double memory_limit_gib = 0;     // --memory-limit (0: 80 % of the machine's memory)
  bool allow_implausible = false;  // --allow-implausible

  GuardLimits limits() const { return {memory_limit_gib * 1024 * 1024 * 1024, allow_implausible}; }
};

using AddCommand = std::function<void(CLI::App& app, Global& global)>;

struct Entry {
  int order;  // position in --help
  AddCommand add;
};

std::vector<Entry>& registry();

// Ends the program with this exit code and no message (main() returns it): a rank other than 0
// of a distributed run that stopped with the others, whose message rank 0 prints.
struct QuietExit {
  int code = 0;
};

// The error as every command reports it ("<who>: error: …") and its exit code (core/error.hpp:
// exit_code); report_error prints it and returns the code.
struct ErrorReport {
  int code = 0;
  std::string text;
};
ErrorReport describe_error(const std::exception_ptr& error, const std::string& who);
int report_error(const std::exception_ptr& error, const std::string& who);

struct Register {
  Register(int order, AddCommand add) { registry().push_back({order, std::move(add)}); }
};

}  // namespace gh::cli
