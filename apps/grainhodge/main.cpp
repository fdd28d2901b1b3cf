// grainhodge: DEM of sand with contact moments + Helmholtz–Hodge decomposition of grain motion.
// Exit codes: 0 success, 1 run-time failure, 2 bad input.
#include <omp.h>

#include <algorithm>
#include <csignal>
#include <cstdio>

#include "command.hpp"
#include "core/config.hpp"
#include "core/error.hpp"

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
    if (a == "--threads") {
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

}  // namespace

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
    if (const auto [word, nearest] = mistyped_subcommand(app, argc, argv); !word.empty()) {
      std::fprintf(stderr, "grainhodge: error: '%s' is not a command%s (grainhodge --help lists them)\n", word.c_str(),
                   nearest.empty() ? "" : ("; did you mean '" + nearest + "'?").c_str());
      return 2;
    }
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
