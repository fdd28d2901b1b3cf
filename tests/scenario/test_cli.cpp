// `grainhodge run` end to end: a tiny run writes its files; a bad scenario or a non-empty --out
// folder is refused (exit codes 2 and 3) and nothing run.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/csv.hpp"
#include "core/json.hpp"
#include "../io/xdmf_check.hpp"

namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("gh_scen_cli_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

int run(const std::string& args) {
  const std::string cmd = std::string(GH_CLI_PATH) + " --quiet --threads 1 " + args + " 2>/dev/null";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A scenario on a small cut of the 10k packing, to ε1 = 0.3 %.
std::string tiny_scenario() {
  const fs::path packing = fs::path(GH_SOURCE_DIR) / "tests" / "data" / "packing_10k.csv";
  return "[specimen]\npacking = \"" + packing.string() +
         "\"\nsub_box = [0.0, 0.0, 0.0, 0.0135, 0.027, 0.009]\n"
         "[test]\nstrain_rate = 20.0\nfinal_strain = 0.003\n"
         "[output]\ninterval_strain = 0.001\nsnapshot_strains = [0.0, 0.003]\nsnapshot_interval = 0.0\n"
         "increment_window = 0.002\n";
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

}  // namespace

TEST(RunCli, TinyRunWritesTheOutputs) {
  const fs::path dir = scratch("tiny");
  write(dir / "s.toml", tiny_scenario());
  ASSERT_EQ(run("run " + (dir / "s.toml").string() + " --out " + (dir / "out").string()), 0);
  EXPECT_TRUE(fs::exists(dir / "out" / "timeseries.csv"));
  EXPECT_TRUE(fs::exists(dir / "out" / "summary.json"));
  EXPECT_TRUE(fs::exists(dir / "out" / "snapshots" / "eps_0.0000.csv"));
  EXPECT_TRUE(fs::exists(dir / "out" / "snapshots" / "eps_0.0030.csv"));
  EXPECT_EQ(gh::testing::check_xdmf(dir / "out" / "snapshots" / "particles.xdmf").size(), 2u);
  EXPECT_EQ(gh::testing::check_xdmf(dir / "out" / "snapshots" / "walls.xdmf").size(), 2u);
  const gh::CsvTable t = gh::read_csv(dir / "out" / "timeseries.csv", {"eps1", "sigma1", "sigma3", "phi_deg"});
  EXPECT_GE(t.rows.rows(), 4);
  // A second run into the same (now non-empty) folder is refused, and allowed with --force.
  EXPECT_EQ(run("run " + (dir / "s.toml").string() + " --out " + (dir / "out").string()), 3);  // output folder not empty
  EXPECT_EQ(run("run " + (dir / "s.toml").string() + " --out " + (dir / "out").string() + " --force"), 0);
  fs::remove_all(dir);
}

TEST(RunCli, BadScenarioIsRefusedBeforeAnythingRuns) {
  const fs::path dir = scratch("bad");
  write(dir / "s.toml", tiny_scenario() + "bogus_key = 1\n");
  EXPECT_EQ(run("run " + (dir / "s.toml").string() + " --out " + (dir / "out").string()), 2);
  EXPECT_FALSE(fs::exists(dir / "out"));
  write(dir / "m.toml", "[specimen]\npacking = \"nowhere.csv\"\n[test]\nlateral_boundary = \"membrane\"\n");
  EXPECT_EQ(run("run " + (dir / "m.toml").string() + " --out " + (dir / "out").string()), 2);
  EXPECT_FALSE(fs::exists(dir / "out"));
  EXPECT_EQ(run("run " + (dir / "missing.toml").string() + " --out " + (dir / "out").string()), 2);
  fs::remove_all(dir);
}
