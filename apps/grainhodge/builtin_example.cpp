#include "builtin_example.hpp"

#include "builtin_example_files.hpp"

#include <cstdio>
#include <string>
#include <vector>

#include "analysis/report_script.hpp"
#include "core/atomic_file.hpp"
#include "core/output_dir.hpp"
#include "core/error.hpp"

namespace gh::cli {

namespace {

// The README's walk-through files (examples/specimen_small.toml, plane_strain_small.toml), with
// the scenario's packing pointed at the specimen this example makes in its own folder.
std::string example_scenario() {
  std::string text = kExampleScenario;
  const std::size_t at = text.find("\npacking = ");
  if (at == std::string::npos) throw RuntimeFailure("built-in example: the embedded scenario has no packing line");
  const std::size_t end = text.find('\n', at + 1);
  text.replace(at + 1, end - at - 1, "packing = \"specimen/specimen.csv\"");
  return text;
}

// HHD padding for a 2 cm wide specimen: the paper's 50 mm at 1 mm would be millions of nodes.
const std::vector<std::string> kHhdPadding = {"--virtual-distance", "0.01", "--virtual-spacing", "0.002",
                                              "--virtual-radius", "0.04", "--cells", "specimen"};

void step(const std::filesystem::path& self, const Global& global, std::vector<std::string> args) {
  std::vector<std::string> full;
  if (global.threads > 0) full.insert(full.end(), {"--threads", std::to_string(global.threads)});
  if (global.quiet) full.push_back("--quiet");
  full.insert(full.end(), args.begin(), args.end());
  std::string line = "grainhodge";
  for (const auto& a : full) line += " " + a;
  if (!global.quiet) std::fprintf(stderr, "==> %s\n", line.c_str());
  const int status = analysis::run_program(self.string(), full);
  if (status != 0) throw RuntimeFailure("built-in example: step failed with status " + std::to_string(status) + ": " + line);
}

}  // namespace

void run_builtin_example(const std::filesystem::path& dir, bool force, const Global& global) {
  namespace fs = std::filesystem;
  // Checked, not locked: the steps below are child processes that claim their folders themselves.
  OutputDir::check(dir, force ? OutputDir::Existing::reuse : OutputDir::Existing::refuse_nonempty);
  fs::create_directories(dir);
  const fs::path self = fs::read_symlink("/proc/self/exe");
  write_file_atomic(dir / "specimen.toml", kExampleSpecimen);
  write_file_atomic(dir / "scenario.toml", example_scenario());
  step(self, global, {"specimen", (dir / "specimen.toml").string(), "--out", (dir / "specimen").string(), "--force"});
  step(self, global, {"run", (dir / "scenario.toml").string(), "--out", dir.string(), "--force"});
  for (const auto& entry : fs::directory_iterator(dir / "snapshots")) {
    const fs::path snap = entry.path();
    if (snap.extension() != ".csv" || snap.stem() == "eps_0.0000") continue;  // ε1 = 0: no increment yet
    const std::string label = snap.stem().string();
    std::vector<std::string> hhd = {"hhd", "--input", snap.string(), "--out", (dir / "hhd" / label).string()};
    hhd.insert(hhd.end(), kHhdPadding.begin(), kHhdPadding.end());
    step(self, global, hhd);
    step(self, global, {"vortices", "--hhd", (dir / "hhd" / label).string(), "--out", (dir / "vortices" / label).string()});
  }
  step(self, global, {"analyze", dir.string()});
  step(self, global, {"report", dir.string()});
  std::printf("grainhodge: built-in example done; figures in %s\n", (dir / "figures").string().c_str());
}

}  // namespace gh::cli
