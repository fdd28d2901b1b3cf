// The 2D plane strain test (issue 24): a layer of discs made by the generator, a flexible membrane
// on its two lateral edges, frictionless plates. The run stays in its plane, writes 2D void ratios
// and snapshots, holds σ3 at σc, and resumes bit for bit from a checkpoint.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "io/snapshot_format.hpp"
#include "scenario/compression_test.hpp"
#include "specimen/generator.hpp"
#include "specimen/packing.hpp"

namespace fs = std::filesystem;
using namespace gh;
using namespace gh::scenario;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("gh_planar_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// A 1.6 × 4 cm layer of about 500 discs (0.8–1.6 mm), 1 mm thick, dense under 200 kPa.
specimen::SpecimenParams layer_params(int threads) {
  specimen::SpecimenParams sp;
  sp.dimension = 2;
  sp.box_size = Vec3(0.016, 0.04, 0.001);
  sp.grading = specimen::GradingCurve::linear(0.8e-3, 1.6e-3);
  sp.e0 = 0.22;
  sp.compaction.e0_tolerance = 0.01;
  sp.quiet = true;
  sp.threads = threads;
  return sp;
}

const specimen::Packing& layer() {
  static const specimen::Packing p = specimen::generate(layer_params(1)).packing;
  return p;
}

Scenario layer_scenario(const fs::path& dir, long checkpoint_steps, const std::string& type = "plane_strain") {
  specimen::write_packing(dir / "layer.csv", layer());
  std::ofstream(dir / "s.toml") << "[specimen]\npacking = \"layer.csv\"\n"
                                   "[test]\ntype = \"" + type + "\"\nstrain_rate = 20.0\nfinal_strain = 0.01\n"
                                   "[consolidation]\nfrictionless = false\nstress_tolerance = 0.02\nunbalanced = 0.05\n"
                                   "[output]\ninterval_strain = 0.001\nsnapshot_strains = [0.0, 0.01]\nsnapshot_interval = 0.0\n"
                                   "increment_window = 0.005\ncheckpoint_steps = " + std::to_string(checkpoint_steps) + "\n";
  return load_scenario(dir / "s.toml");
}

}  // namespace

TEST(PlaneStrain2D, StaysInItsPlaneWithTheDiscsVoidRatioAndSigma3AtSigmaC) {
  const fs::path dir = scratch("run");
  const Scenario s = layer_scenario(dir, 0);
  run_compression(s, dir / "out", {.quiet = true, .threads = 1});
  const CsvTable t = read_csv(dir / "out" / "timeseries.csv");
  ASSERT_GT(t.rows.rows(), 5);
  const double discs = std::numbers::pi * layer().radii.array().square().sum();
  for (Eigen::Index k = 0; k < t.rows.rows(); ++k) {
    EXPECT_EQ(t.column("sigma2")[k], 0.0);  // nothing confines the layer out of its plane
    EXPECT_NEAR(t.column("sigma3")[k], 200e3, 1e-6 * 200e3);  // the membrane's σc, by construction
    EXPECT_EQ(t.column("depth")[k], 0.001);                   // the layer's thickness
    // The 2D void ratio of the discs between the plates and the membrane's mean edges.
    const double area = t.column("width")[k] * t.column("height")[k];
    EXPECT_NEAR(t.column("void_ratio")[k], (area - discs) / discs, 1e-9);
  }
  EXPECT_GT(t.column("sigma1")[t.rows.rows() - 1], 1.5 * 200e3);  // it was loaded
  for (const char* snap : {"eps_0.0000.csv", "eps_0.0100.csv"}) {
    const CsvTable sn = read_csv(dir / "out" / "snapshots" / snap);
    EXPECT_EQ(io::find_dimension(sn), 2) << snap;
    const double z = 0.0005;
    for (Eigen::Index i = 0; i < sn.rows.rows(); ++i) {
      ASSERT_EQ(sn.column("z")[i], z) << snap;
      ASSERT_EQ(sn.column("vz")[i], 0.0);
      ASSERT_EQ(sn.column("wx")[i], 0.0);
      ASSERT_EQ(sn.column("wy")[i], 0.0);
    }
  }
  fs::remove_all(dir);
}

TEST(PlaneStrain2D, RunStoppedAndResumedEqualsTheWholeRun) {
  const fs::path dir = scratch("resume");
  const long n = 200;
  const Scenario s = layer_scenario(dir, n);
  run_compression(s, dir / "whole", {.quiet = true, .threads = 1});
  run_compression(s, dir / "split", {.quiet = true, .threads = 1, .max_steps = n});
  run_compression(s, dir / "split", {.quiet = true, .threads = 1, .resume = true});
  EXPECT_EQ(read_file(dir / "whole" / "timeseries.csv"), read_file(dir / "split" / "timeseries.csv"));
  EXPECT_EQ(read_file(dir / "whole" / "snapshots" / "eps_0.0100.csv"), read_file(dir / "split" / "snapshots" / "eps_0.0100.csv"));
  fs::remove_all(dir);
}

// The thread count changes no output (docs/physics.md, "Threads and reproducibility"): the
// generator's packing, and the run (consolidation behind the membrane, servo plates, loading)
// with its time series and snapshots, are the same bytes on 1 and 3 threads.
TEST(PlaneStrain2D, ThreadCountChangesNoBitOfTheSpecimenOrTheRun) {
  const specimen::Packing three = specimen::generate(layer_params(3)).packing;
  EXPECT_TRUE(three.centres == layer().centres);
  EXPECT_TRUE(three.radii == layer().radii);

  const fs::path dir = scratch("threads");
  const Scenario s = layer_scenario(dir, 0);
  run_compression(s, dir / "one", {.quiet = true, .threads = 1});
  run_compression(s, dir / "three", {.quiet = true, .threads = 3});
  EXPECT_EQ(read_file(dir / "one" / "timeseries.csv"), read_file(dir / "three" / "timeseries.csv"));
  for (const char* snap : {"eps_0.0000.csv", "eps_0.0100.csv"})
    EXPECT_EQ(read_file(dir / "one" / "snapshots" / snap), read_file(dir / "three" / "snapshots" / snap)) << snap;
  fs::remove_all(dir);
}

TEST(PlaneStrain2D, TriaxialOfALayerIsRefused) {
  const fs::path dir = scratch("triaxial");
  const Scenario s = layer_scenario(dir, 0, "triaxial");
  try {
    run_compression(s, dir / "out", {.quiet = true, .threads = 1});
    FAIL() << "a 2D triaxial test ran";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("2D packing"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "out" / "timeseries.csv"));
  fs::remove_all(dir);
}
