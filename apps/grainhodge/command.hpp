#pragma once
// Subcommand registry: a cmd_<name>.cpp file defines a function that adds its CLI11 subcommand and
// registers it with a static `gh::cli::Register`; main() builds the app from the registry.
#include <CLI/CLI.hpp>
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

struct Register {
  Register(int order, AddCommand add) { registry().push_back({order, std::move(add)}); }
};

}  // namespace gh::cli
