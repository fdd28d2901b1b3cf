// The README's walk-through, run exactly as written: the shell block between the markers
// `<!-- walkthrough:begin -->` and `<!-- walkthrough:end -->` of README.md, in a scratch folder
// holding what a clone has at its root (examples/, tests/data/, build/apps/grainhodge/grainhodge).
// Each step uses the previous step's output; the test fails when a command fails or a promised
// file is missing, so the README cannot drift from the program.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/json.hpp"

namespace fs = std::filesystem;

namespace {

// The shell block between `<!-- NAME:begin -->` and `<!-- NAME:end -->`.
std::string walkthrough_block(const std::string& name = "walkthrough") {
  const std::string readme = gh::read_file(fs::path(GH_SOURCE_DIR) / "README.md");
  const std::size_t begin = readme.find("<!-- " + name + ":begin -->"), end = readme.find("<!-- " + name + ":end -->");
  if (begin == std::string::npos || end == std::string::npos || end < begin) return "";
  const std::string part = readme.substr(begin, end - begin);
  const std::size_t open = part.find("```sh\n"), close = part.rfind("```");
  if (open == std::string::npos || close == std::string::npos || close <= open) return "";
  return part.substr(open + 6, close - open - 6);
}

}  // namespace

// A scratch folder holding what a clone has at its root, with `block` as walkthrough.sh, run there.
struct Scratch {
  fs::path root;
  int status = -1;
  explicit Scratch(const std::string& block) : root(fs::temp_directory_path() / ("gh_readme_" + std::to_string(::getpid()))) {
    fs::remove_all(root);
    fs::create_directories(root / "build" / "apps" / "grainhodge");
    fs::create_directories(root / "tests");
    // Copies, not links: the examples' relative paths (../runs/...) must resolve inside the scratch root.
    fs::copy(fs::path(GH_SOURCE_DIR) / "examples", root / "examples", fs::copy_options::recursive);
    fs::copy(fs::path(GH_SOURCE_DIR) / "tests" / "data", root / "tests" / "data", fs::copy_options::recursive);
    fs::create_symlink(GH_CLI_PATH, root / "build" / "apps" / "grainhodge" / "grainhodge");
    gh::write_file_atomic(root / "walkthrough.sh", "set -eu\n" + block);
    const std::string cmd = "cd " + root.string() + " && OMP_NUM_THREADS=1 bash walkthrough.sh > walkthrough.log 2>&1";
    status = std::system(cmd.c_str());
  }
  ~Scratch() { fs::remove_all(root); }
  bool ok() const { return WIFEXITED(status) && WEXITSTATUS(status) == 0; }
  std::string log() const { return gh::read_file(root / "walkthrough.log"); }
};

TEST(Readme, WalkThroughRunsAsWritten) {
  const std::string block = walkthrough_block();
  ASSERT_FALSE(block.empty()) << "README.md has no walk-through block between the markers";
  const Scratch run(block);
  const fs::path& root = run.root;
  ASSERT_TRUE(run.ok()) << block << "\n--- output ---\n" << run.log();
  // What the walk-through promises, each from the step before it.
  for (const char* f : {"runs/specimen_small/specimen.csv", "runs/small/timeseries.csv", "runs/small/run.log",
                        "runs/small/snapshots/eps_0.0300.csv", "runs/small/hhd/eps_0.0300/nodes.csv",
                        "runs/small/vortices/eps_0.0300/extrema.csv", "runs/small/analysis/summary.json",
                        "runs/small/figures/fig2_friction_volumetric.png"})
    EXPECT_TRUE(fs::exists(root / f)) << f << "\n" << run.log();
  // The run used the specimen the first step made, not another packing.
  EXPECT_EQ(gh::read_json(root / "runs" / "small" / "summary.json")["spheres"],
            gh::read_json(root / "runs" / "specimen_small" / "specimen.json")["spheres"]);
}

// The README's 2D block (the paper's test of a layer) the same way.
TEST(Readme, TwoDimensionalWalkThroughRunsAsWritten) {
  const std::string block = walkthrough_block("walkthrough-2d");
  ASSERT_FALSE(block.empty()) << "README.md has no 2D block between the markers";
  const Scratch run(block);
  ASSERT_TRUE(run.ok()) << block << "\n--- output ---\n" << run.log();
  for (const char* f : {"runs/specimen_2d/specimen.csv", "runs/plane_strain_2d/timeseries.csv",
                        "runs/plane_strain_2d/hhd_0.05/nodes.csv", "runs/plane_strain_2d/vortices_0.05/extrema.csv",
                        "runs/plane_strain_2d/analysis/shear_zone.csv", "runs/plane_strain_2d/analysis/maps/eps_0.2000_void_ratio.csv"})
    EXPECT_TRUE(fs::exists(run.root / f)) << f << "\n" << run.log();
  EXPECT_EQ(gh::read_json(run.root / "runs" / "specimen_2d" / "specimen.json")["dimension"], 2);
  EXPECT_EQ(gh::read_json(run.root / "runs" / "plane_strain_2d" / "analysis" / "summary.json")["dimension"], 2);
  // The example writes contact lists, so analyze gives the layer's micromechanics: at ε1 = 0, after
  // consolidation at rest, the Love–Weber stress over the box is the membrane's σc across the layer
  // (1–3 % above it in the runs measured: the box is the membrane's mean edge, as in 3D), nothing
  // out of the plane, and the fabric nearly isotropic.
  const fs::path analysis = run.root / "runs" / "plane_strain_2d" / "analysis";
  EXPECT_TRUE(fs::exists(analysis / "maps" / "eps_0.0500_mean_stress.csv")) << run.log();
  const gh::CsvTable micro = gh::read_csv(analysis / "micromechanics.csv", {"eps1", "sigma_xx", "sigma_zz", "fabric_zz", "anisotropy"});
  ASSERT_GT(micro.rows.rows(), 2);
  EXPECT_EQ(micro.column("eps1")(0), 0.0);
  EXPECT_NEAR(micro.column("sigma_xx")(0), 200e3, 0.03 * 200e3);
  EXPECT_LT(micro.column("anisotropy")(0), 0.1);
  for (Eigen::Index k = 0; k < micro.rows.rows(); ++k) {
    EXPECT_EQ(micro.column("sigma_zz")(k), 0.0);
    EXPECT_EQ(micro.column("fabric_zz")(k), 0.0);
  }
}
