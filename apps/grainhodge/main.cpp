// grainhodge: DEM of sand with contact moments + Helmholtz–Hodge decomposition of grain motion.
// Exit codes: 0 success, 1 run-time failure, 2 bad input.
#include <omp.h>

#include <algorithm>
#include <csignal>
#include <cstdio>

#include "command.hpp"
#include "core/error.hpp"

namespace gh::cli {
std::vector<Entry>& registry() {
  static std::vector<Entry> r;
  return r;
}
}  // namespace gh::cli

int main(int argc, char** argv) {
  CLI::App app{"grainhodge: discrete element simulation of sand and Helmholtz-Hodge analysis of its motion"};
  app.set_version_flag("--version", std::string("grainhodge ") + GH_VERSION);
  app.require_subcommand(1);
  // Past a file-size limit (ulimit -f) a write would kill us with SIGXFSZ; ignored, it fails with
  // EFBIG instead, which the writers report like a full disk: a clear error, earlier files intact.
  std::signal(SIGXFSZ, SIG_IGN);
  gh::cli::Global global;
  app.add_option("--threads", global.threads, "number of OpenMP threads (0: OpenMP default)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--quiet", global.quiet, "print no progress lines");
  app.parse_complete_callback([&] {
    if (global.threads > 0) omp_set_num_threads(global.threads);
  });
  // Global options are accepted after the subcommand too (`grainhodge run --out demo --threads 1`):
  // subcommands inherit fallthrough, so an option they do not know goes to the main app.
  app.fallthrough();
  auto& entries = gh::cli::registry();
  std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.order < b.order; });
  for (auto& e : entries) e.add(app, global);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const gh::InputError& e) {
    std::fprintf(stderr, "grainhodge: error: %s\n", e.what());
    return 2;
  } catch (const gh::RuntimeFailure& e) {
    std::fprintf(stderr, "grainhodge: failed: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "grainhodge: failed: %s\n", e.what());
    return 1;
  }
  return 0;
}
