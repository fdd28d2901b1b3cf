// grainhodge: DEM of sand with contact moments + Helmholtz–Hodge decomposition of grain motion.
// Exit codes: core/error.hpp (0 success, 1 failure while working, 2 bad input, 3 output folder
// unusable, 4 stopped with a checkpoint).
#include <omp.h>

#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <new>

#include "command.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "dem/mpi_domain.hpp"

namespace gh::cli {
std::vector<Entry>& registry() {
  static std::vector<Entry> r;
  return r;
}
}  // namespace gh::cli

namespace {

// For a mistyped subcommand (`grainhodge hdd …`): the first word that is not a global option, if it
// names no subcommand, and the nearest subcommand name within two edits ("" if none).
std::pair<std::string, std::string> mistyped_subcommand(CLI::App& app, int argc, char** argv) {
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--threads" || a == "--memory-limit") {
      ++k;
      continue;
    }
    if (a.rfind("-", 0) == 0) continue;
    std::string best;
    std::size_t best_distance = 3;
    for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
      if (sub->get_name() == a) return {};
      const std::size_t d = gh::edit_distance(a, sub->get_name());
      if (d < best_distance) best = sub->get_name(), best_distance = d;
    }
    return {a, best};
  }
  return {};
}

// OpenMP's threads wait for each other at the end of every parallel loop. libgomp's default is to
// spin; while another process holds a core, the spinning takes turns from the thread that still
// works, and two threads ran 1.7× slower than one on the 10k benchmark. Waiting passively (in the
// kernel) keeps two threads within a few % of one there and costs little on an idle machine
// (docs/performance.md, "Threads beside a busy process"). libgomp reads OMP_WAIT_POLICY when it
// is loaded, before main, so the program sets it and starts itself once more; a policy the user
// set (OMP_WAIT_POLICY or GOMP_SPINCOUNT) is kept.
void wait_passively_unless_told(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT")) return;
  ::setenv("OMP_WAIT_POLICY", "passive", 1);
  ::execv("/proc/self/exe", argv);  // returns only if it failed: then go on with the default policy
  ::unsetenv("OMP_WAIT_POLICY");
}

}  // namespace

namespace gh::cli {

ErrorReport describe_error(const std::exception_ptr& error, const std::string& who) {
  try {
    std::rethrow_exception(error);
  } catch (const gh::InputError& e) {
    return {gh::exit_code::input, who + ": error: " + e.what()};
  } catch (const gh::OutputError& e) {
    return {gh::exit_code::output, who + ": error: " + e.what()};
  } catch (const gh::Stopped& e) {
    return {gh::exit_code::stopped, who + ": " + e.what()};
  } catch (const gh::RuntimeFailure& e) {
    return {gh::exit_code::failure, who + ": failed: " + e.what()};
  } catch (const std::bad_alloc&) {
    return {gh::exit_code::failure, who + ": failed: out of memory (an estimate below --memory-limit missed; please report the input)"};
  } catch (const std::exception& e) {
    return {gh::exit_code::failure, who + ": failed: " + e.what()};
  }
}

int report_error(const std::exception_ptr& error, const std::string& who) {
  const ErrorReport r = describe_error(error, who);
  std::fprintf(stderr, "%s\n", r.text.c_str());
  return r.code;
}

}  // namespace gh::cli

int main(int argc, char** argv) {
  wait_passively_unless_told(argv);
  CLI::App app{"grainhodge: discrete element simulation of sand and Helmholtz-Hodge analysis of its motion", "grainhodge"};
  app.set_version_flag("--version", std::string("grainhodge ") + GH_VERSION);
  app.require_subcommand(1);
  // Past a file-size limit (ulimit -f) a write would kill us with SIGXFSZ; ignored, it fails with
  // EFBIG instead, which the writers report like a full disk: a clear error, earlier files intact.
  std::signal(SIGXFSZ, SIG_IGN);
  gh::cli::Global global;
  app.add_option("--threads", global.threads, "number of OpenMP threads (0: OpenMP default)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_flag("--quiet", global.quiet, "print no progress lines");
  app.add_option("--memory-limit", global.memory_limit_gib,
                 "refuse inputs whose memory estimate exceeds this many GiB (default: 80 % of this machine's memory)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--allow-implausible", global.allow_implausible,
               "accept values far outside a sand test's range (likely unit slips, refused by default) with a warning");
  app.parse_complete_callback([&] {
    if (global.threads > 0) omp_set_num_threads(global.threads);
  });
  // Global options are accepted after the subcommand too (`grainhodge run --out demo --threads 1`):
  // subcommands inherit fallthrough, so an option they do not know goes to the main app.
  app.fallthrough();
  auto& entries = gh::cli::registry();
  std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.order < b.order; });
  for (auto& e : entries) e.add(app, global);
  // Under mpiexec with several ranks only `run`, `specimen` and `bench` split their work between the ranks;
  // every other command would run once per rank into the same files, so it is refused (by rank 0;
  // the others end quietly).
  if (const int ranks = gh::dem::mpiexec_ranks(); ranks > 1)
    for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
      const std::string name = sub->get_name();
      if (name == "run" || name == "specimen" || name == "bench") continue;
      sub->preparse_callback([name, ranks](std::size_t) {
        if (gh::dem::mpiexec_rank() != 0) throw gh::cli::QuietExit{gh::exit_code::input};
        throw gh::InputError("'grainhodge " + name + "' runs in one process, not on " + std::to_string(ranks) +
                             " MPI ranks: start it without mpiexec (run, specimen and bench split across ranks)");
      });
    }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (const auto [word, nearest] = mistyped_subcommand(app, argc, argv); !word.empty()) {
      std::fprintf(stderr, "grainhodge: error: '%s' is not a command%s (grainhodge --help lists them)\n", word.c_str(),
                   nearest.empty() ? "" : ("; did you mean '" + nearest + "'?").c_str());
      return gh::exit_code::input;
    }
    const int code = app.exit(e);
    return code == 0 ? gh::exit_code::success : gh::exit_code::input;
  } catch (const gh::cli::QuietExit& e) {
    return e.code;
  } catch (...) {
    return gh::cli::report_error(std::current_exception(), "grainhodge");
  }
  return gh::exit_code::success;
}
