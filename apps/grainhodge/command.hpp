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

// A command split across the ranks of an mpiexec job (run, specimen; MPI initialised here):
// rank 0 claims the output folder (`claim`; a refusal there ends every rank, rank 0 saying it),
// then `work(rank)` runs on every rank. A failure during the work may strike one rank while the
// others wait for it in a collective, so the failing rank reports and aborts them all; ranks
// other than 0 wait a second first, so that where every rank fails alike (a decision all take
// from the same state) rank 0's words are the ones shown. A stop (gh::Stopped), which every rank
// agrees on at one step, ends all normally, rank 0 with the message.
void on_ranks(const std::function<void()>& claim, const std::function<void(int rank)>& work);

// Runs a command's callback. Under mpiexec every rank reads and checks the same inputs, so a
// refusal before the work is the same on each: rank 0 alone says it, the others end quietly.
void said_by_rank_0(const std::function<void()>& callback);

struct Register {
  Register(int order, AddCommand add) { registry().push_back({order, std::move(add)}); }
};

}  // namespace gh::cli
