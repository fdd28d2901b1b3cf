// grainhodge specimen: files written, refusal to overwrite, input errors exit 2 writing nothing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/json.hpp"
#include "../io/xdmf_check.hpp"
#include "specimen/packing.hpp"

namespace fs = std::filesystem;

namespace {

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("gh_specimen_cli_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

int run(const std::string& args) {
  const std::string cmd = std::string(GH_CLI_PATH) + " --threads 1 --quiet specimen " + args + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WEXITSTATUS(status);
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

const char* tiny = R"(e0 = 0.79
seed = 3
[box]
width_x = 0.008
height_y = 0.008
depth_z = 0.008
[grading]
d_min = 0.8e-3
d_max = 1.6e-3
[compaction]
e0_tolerance = 0.01
)";

}  // namespace

TEST(SpecimenCli, WritesPackingSummaryAndParaviewFiles) {
  const fs::path d = temp_dir();
  write(d / "tiny.toml", tiny);
  ASSERT_EQ(run((d / "tiny.toml").string() + " --out " + (d / "out").string()), 0);
  const auto p = gh::specimen::read_packing(d / "out" / "specimen.csv");
  ASSERT_TRUE(p.box.has_value());
  const auto j = gh::read_json(d / "out" / "specimen.json");
  EXPECT_EQ(j["spheres"].get<std::size_t>(), p.size());
  EXPECT_NEAR(j["e0"].get<double>(), (p.box->volume() - p.solid_volume()) / p.solid_volume(), 1e-9);
  EXPECT_NEAR(j["e0"].get<double>(), 0.79, 0.01);
  for (const char* w : {"x-", "x+", "y-", "y+", "z-", "z+"}) EXPECT_NEAR(j["wall_stress_pa"][w].get<double>(), 200e3, 4e3) << w;
  const auto grids = gh::testing::check_xdmf(d / "out" / "specimen.xdmf");
  ASSERT_EQ(grids.size(), 1u);
  EXPECT_EQ(grids[0].points, p.size());
  EXPECT_EQ(grids[0].node_arrays.count("radius"), 1u);
  const auto r = gh::testing::read_h5(d / "out" / "specimen.h5", "/spheres/radius");
  ASSERT_EQ(r.values.size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_EQ(r.values[i], p.radii[static_cast<Eigen::Index>(i)]);
  // An existing specimen is kept unless --force.
  EXPECT_EQ(run((d / "tiny.toml").string() + " --out " + (d / "out").string()), 3);  // exit code 3: the output folder is not empty
  EXPECT_EQ(run((d / "tiny.toml").string() + " --out " + (d / "out").string() + " --force"), 0);
  fs::remove_all(d);
}

TEST(SpecimenCli, InputErrorsExitTwoWritingNothing) {
  const fs::path d = temp_dir();
  const std::string base = tiny;
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = base;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  const std::vector<std::string> bad = {
      replaced("d_min = 0.8e-3", "d_min = 1.6e-3"),              // d_min ≥ d_max
      replaced("width_x = 0.008", "width_x = 0.001"),            // box below the largest grain
      replaced("e0 = 0.79", "e0 = 0.40"),                        // below what the method reaches
      replaced("seed = 3", "seed = 3\nconfining_stress = -1e5"), // non-positive stress
      base + "[material]\ndensity = 0\n",                        // non-positive density
      replaced("seed = 3", "sead = 3"),                          // unknown key
      replaced("d_min = 0.8e-3\nd_max = 1.6e-3", "curve_d = [1e-3, 2e-3]\ncurve_passing = [0.0, 0.7]"),  // curve not ending at 1
  };
  for (std::size_t k = 0; k < bad.size(); ++k) {
    const fs::path cfg = d / ("bad" + std::to_string(k) + ".toml");
    write(cfg, bad[k]);
    const fs::path out = d / ("out" + std::to_string(k));
    EXPECT_EQ(run(cfg.string() + " --out " + out.string()), 2) << bad[k];
    EXPECT_FALSE(fs::exists(out)) << bad[k];
  }
  fs::remove_all(d);
}
