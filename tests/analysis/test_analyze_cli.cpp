// `grainhodge analyze` end to end on a synthetic run with a planted shear band.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/json.hpp"
#include "../io/xdmf_check.hpp"
#include "synthetic_run.hpp"

using namespace gh::analysis::testing;
namespace fs = std::filesystem;

namespace {

// Per process: ctest may run the tests of this file in parallel, each in its own process.
const fs::path kRun = fs::temp_directory_path() / ("gh_analysis_cli_run_" + std::to_string(getpid()));

class AnalyzeCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    contacts_along_ = make_synthetic_run(kRun, PlantedBand{});
    std::string out;
    status_ = run_command(std::string(GH_CLI_PATH) + " --quiet analyze " + kRun.string(), out);
    output_ = out;
  }
  static void TearDownTestSuite() { fs::remove_all(kRun); }
  static inline int status_ = -1;
  static inline std::array<long, 3> contacts_along_{};
  static inline std::string output_;
};

}  // namespace

TEST_F(AnalyzeCli, WritesAllTables) {
  ASSERT_EQ(status_, 0) << output_;
  for (const char* f : {"shear_zone.csv", "precursor.csv", "coordination.csv", "summary.json",
                        "maps/eps_0.0150_rotation.csv", "maps/eps_0.2000_void_ratio.csv",
                        "maps/eps_0.0500_coordination.csv", "maps/eps_0.0500_coordination_no_rattlers.csv"})
    EXPECT_TRUE(fs::is_regular_file(kRun / "analysis" / f)) << f;
}

// The 5 % snapshot has a contact list (forces 1, 3, 2 N along x, y, z on the lattice of spacing
// d50): micromechanics.csv has its row, the cell maps the lattice's stress σ_kk = F_k/d50² where a
// cell holds five layers of centres in z, and the strong network is the vertical contacts.
TEST_F(AnalyzeCli, MicromechanicsOfTheSnapshotWithContacts) {
  ASSERT_EQ(status_, 0) << output_;
  const fs::path a = kRun / "analysis";
  const auto micro = gh::read_csv(a / "micromechanics.csv", {"eps1", "sigma_yy", "sphere_contacts", "anisotropy"});
  ASSERT_EQ(micro.rows.rows(), 1);
  EXPECT_EQ(micro.column("eps1")(0), 0.05);
  EXPECT_EQ(micro.column("sphere_contacts")(0), static_cast<double>(contacts_along_[0] + contacts_along_[1] + contacts_along_[2]));
  // F = diag(N_x, N_y, N_z)/N for contacts along the axes: the anisotropy 7.5·(max − min)/N.
  const auto [lo, hi] = std::minmax({contacts_along_[0], contacts_along_[1], contacts_along_[2]});
  EXPECT_NEAR(micro.column("anisotropy")(0), 7.5 * static_cast<double>(hi - lo) / micro.column("sphere_contacts")(0), 1e-12);
  const double d50 = 2.5e-3, face = d50 * d50;
  for (const char* name : {"mean_stress", "deviator_stress", "stress_direction", "fabric_anisotropy", "fabric_direction"})
    EXPECT_TRUE(fs::is_regular_file(a / "maps" / ("eps_0.0500_" + std::string(name) + ".csv"))) << name;
  EXPECT_FALSE(fs::exists(a / "maps" / "eps_0.2000_mean_stress.csv"));  // no contact list there
  // The slice's faces fall on a layer of centres, so a cell holds 4 to 6 layers: p = 2/d50² · layers/5
  // in the cells whose spheres all have both neighbours along x and y (away from the lattice's edges).
  const auto p = gh::read_csv(a / "maps" / "eps_0.0500_mean_stress.csv", {"x", "y", "value"});
  const auto dir = gh::read_csv(a / "maps" / "eps_0.0500_stress_direction.csv", {"value"}).column("value");
  long interior = 0;
  for (Eigen::Index k = 0; k < p.rows.rows(); ++k) {
    EXPECT_NEAR(dir(k), 90.0, 1e-9);  // σ_yy the major stress; degrees in the file
    const double x = p.column("x")(k), y = p.column("y")(k);
    if (x < 0.01 || x > 0.03 || y < 0.01 || y > 0.13) continue;
    const double layers = p.column("value")(k) * face / 2.0 * 5.0;
    EXPECT_NEAR(layers, std::round(layers), 1e-6) << x << "," << y;
    EXPECT_GE(std::round(layers), 4.0);
    EXPECT_LE(std::round(layers), 6.0);
    ++interior;
  }
  EXPECT_GT(interior, 100);
  // ParaView's strong network: one segment per vertical contact, each 3 N.
  const auto grids = gh::testing::check_xdmf(a / "network" / "eps_0.0500.xdmf");
  ASSERT_EQ(grids.size(), 1u);
  const auto f = gh::testing::read_h5(a / "network" / "eps_0.0500.h5", "/strong_network/normal_force");
  EXPECT_EQ(static_cast<long>(f.values.size()), contacts_along_[1]);
  for (const double v : f.values) EXPECT_EQ(v, 3.0);
}

TEST_F(AnalyzeCli, VoidRatioOfTheSimpleCubicPackingIsExact) {
  ASSERT_EQ(status_, 0) << output_;
  const auto t = gh::read_csv(kRun / "analysis" / "maps" / "eps_0.2000_void_ratio.csv", {"x", "y", "value"});
  ASSERT_EQ(t.rows.rows(), 12 * 52);  // (40 - 12.5)/2.5 + 1 by (140 - 12.5)/2.5 + 1 cells
  const double e = 6.0 / std::numbers::pi - 1.0;
  EXPECT_LT((t.column("value").array() - e).abs().maxCoeff(), 1e-6);
}

TEST_F(AnalyzeCli, FindsThePlantedBandInTheLastSnapshot) {
  ASSERT_EQ(status_, 0) << output_;
  const auto t = gh::read_csv(kRun / "analysis" / "shear_zone.csv");
  ASSERT_EQ(t.rows.rows(), 3);
  const Eigen::Index last = 2;
  EXPECT_EQ(t.column("found")(last), 1.0);
  EXPECT_NEAR(t.column("angle_deg")(last), 60.0, 2.0);
  // The 25 mm band seen through 12.5 mm cells keeps its full width at half maximum.
  EXPECT_NEAR(t.column("thickness")(last), 0.025, 0.004);
  // Its centre line passes through the planted centre (20, 70) mm.
  const double a = t.column("angle_deg")(last) * std::numbers::pi / 180.0;
  const double dist = -std::sin(a) * (t.column("centre_x")(last) - 0.02) + std::cos(a) * (t.column("centre_y")(last) - 0.07);
  EXPECT_LT(std::abs(dist), 1.5e-3);
  EXPECT_GT(t.column("rotation_inside_deg")(last), 25.0);  // the paper's ω > 25° in the zone
  EXPECT_LT(t.column("rotation_outside_deg")(last), 10.0);
  // At 1.5 % the (mirrored) band leans the other way.
  EXPECT_NEAR(t.column("angle_deg")(0), -60.0, 3.0);
}

TEST_F(AnalyzeCli, PrecursorTableAndEarliestIdentification) {
  ASSERT_EQ(status_, 0) << output_;
  const auto p = gh::read_csv(kRun / "analysis" / "precursor.csv");
  ASSERT_EQ(p.rows.rows(), 3);
  EXPECT_EQ(p.column("has_vortices")(0), 1.0);
  EXPECT_EQ(p.column("has_vortices")(2), 0.0);
  EXPECT_EQ(p.column("vortices")(0), 7.0);
  EXPECT_EQ(p.column("vortices_inside")(0), 6.0);
  EXPECT_NEAR(p.column("fraction_inside")(0), 6.0 / 7.0, 1e-12);
  EXPECT_EQ(p.column("rotation_match")(0), 0.0);  // the early band is elsewhere
  EXPECT_EQ(p.column("rotation_match")(1), 1.0);
  EXPECT_EQ(p.column("vortex_match")(0), 1.0);
  const auto s = gh::read_json(kRun / "analysis" / "summary.json");
  const auto& first = s["precursor"]["earliest_identification_eps1"];
  EXPECT_DOUBLE_EQ(first["vortices"].get<double>(), 0.015);
  EXPECT_DOUBLE_EQ(first["rotation"].get<double>(), 0.05);
  EXPECT_TRUE(first["void_ratio"].is_null());  // the packing never dilates
  EXPECT_DOUBLE_EQ(s["d50_m"].get<double>(), 2.5e-3);
  // The last snapshot defines the final zone; it is marked and a 16 × 56-cell map supports it.
  EXPECT_EQ(p.column("reference")(2), 1.0);
  EXPECT_EQ(p.column("reference")(1), 0.0);
  EXPECT_TRUE(s["precursor"]["final_zone_supported"].get<bool>());
  EXPECT_EQ(gh::read_csv(kRun / "analysis" / "shear_zone.csv").column("supported")(2), 1.0);
}

// The reference snapshot matches the final zone by construction and is not counted: with the 5 %
// snapshot removed, nothing before the last identifies the band (it used to report 20 %).
TEST_F(AnalyzeCli, ReferenceSnapshotIsNotItsOwnPrecursor) {
  ASSERT_EQ(status_, 0) << output_;
  const fs::path run = kRun.string() + "_two";
  fs::remove_all(run);
  fs::create_directories(run);
  fs::copy(kRun / "snapshots", run / "snapshots", fs::copy_options::recursive);
  fs::remove(run / "snapshots" / "eps_0.0500.csv");
  std::string log;
  ASSERT_EQ(run_command(std::string(GH_CLI_PATH) + " --quiet analyze " + run.string(), log), 0) << log;
  const auto s = gh::read_json(run / "analysis" / "summary.json");
  EXPECT_TRUE(s["precursor"]["earliest_identification_eps1"]["rotation"].is_null()) << s.dump(1);
  EXPECT_DOUBLE_EQ(s["precursor"]["reference_snapshot_eps1"].get<double>(), 0.20);
  fs::remove_all(run);
}

// A map too few cells across finds "a band" in anything: reported, flagged, with the reason.
TEST_F(AnalyzeCli, BandInATooSmallMapIsFlagged) {
  ASSERT_EQ(status_, 0) << output_;
  const fs::path out = kRun / "coarse";
  std::string log;
  ASSERT_EQ(run_command(std::string(GH_CLI_PATH) + " analyze " + kRun.string() + " --out " + out.string() +
                            " --cell-size 0.03 --cell-step 0.005",
                        log),
            0)
      << log;
  const auto s = gh::read_json(out / "summary.json");
  const auto& last = s["shear_zones"].back();
  ASSERT_TRUE(last["found"].get<bool>()) << s.dump(1);
  EXPECT_FALSE(last["supported"].get<bool>());
  EXPECT_NE(last["caveat"].get<std::string>().find("3 x 23 cells (fewer than 10 across)"), std::string::npos) << last.dump();
  EXPECT_NE(log.find("not supported"), std::string::npos) << log;
  EXPECT_EQ(gh::read_csv(out / "shear_zone.csv").column("supported")(2), 0.0);
}

TEST_F(AnalyzeCli, CoordinationWithAndWithoutRattlers) {
  ASSERT_EQ(status_, 0) << output_;
  const auto c = gh::read_csv(kRun / "analysis" / "coordination.csv");
  const double n = c.column("spheres")(0), rattlers = c.column("rattlers")(0);
  EXPECT_EQ(rattlers, std::ceil(n / 10));  // ids 0, 10, 20, ...
  EXPECT_NEAR(c.column("coordination")(0), (5 * (n - rattlers) + rattlers) / n, 1e-12);
  EXPECT_DOUBLE_EQ(c.column("coordination_no_rattlers")(0), 5.0);
}

TEST_F(AnalyzeCli, CellOptionsAndOutputFolder) {
  ASSERT_EQ(status_, 0) << output_;
  const fs::path out = kRun / "custom";
  std::string log;
  ASSERT_EQ(run_command(std::string(GH_CLI_PATH) + " analyze " + kRun.string() + " --out " + out.string() +
                            " --cell-size 0.01 --cell-step 0.005 --slice-thickness 0.005 --slice-centre 0.0075",
                        log),
            0)
      << log;
  const auto t = gh::read_csv(out / "maps" / "eps_0.0500_void_ratio.csv");
  EXPECT_EQ(t.rows.rows(), 7 * 27);  // (40 - 10)/5 + 1 by (140 - 10)/5 + 1
  // 10 × 10 × 5 mm cells hold whole periods of the 2.5 mm lattice: still exact.
  EXPECT_LT((t.column("value").array() - (6.0 / std::numbers::pi - 1.0)).abs().maxCoeff(), 1e-6);
  const auto s = gh::read_json(out / "summary.json");
  EXPECT_DOUBLE_EQ(s["cells"]["size_m"].get<double>(), 0.01);
  EXPECT_DOUBLE_EQ(s["cells"]["slice_centre_m"].get<double>(), 0.0075);
  EXPECT_NE(log.find("analyze: eps_0.0150"), std::string::npos) << log;  // progress lines without --quiet
}

// The strain of the Delaunay cells: the 20 % snapshot's simple shear u_x = 0.1·y is γ = 0.1 in every
// cell of the maps; --strain-mesh writes the cells for ParaView.
TEST_F(AnalyzeCli, StrainOfTheDelaunayCells) {
  ASSERT_EQ(status_, 0) << output_;
  const auto shear = gh::read_csv(kRun / "analysis" / "maps" / "eps_0.2000_shear_strain.csv", {"value"}).column("value");
  const auto volumetric = gh::read_csv(kRun / "analysis" / "maps" / "eps_0.2000_volumetric_strain.csv", {"value"}).column("value");
  ASSERT_GT(shear.size(), 100);
  EXPECT_LT((shear.array() - 0.1).abs().maxCoeff(), 1e-9);
  EXPECT_LT(volumetric.cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(gh::read_csv(kRun / "analysis" / "maps" / "eps_0.0500_shear_strain.csv", {"value"}).column("value").cwiseAbs().maxCoeff(),
            1e-15);
  EXPECT_FALSE(fs::exists(kRun / "analysis" / "strain"));  // only with --strain-mesh
  const fs::path out = kRun / "strain_mesh";
  std::string log;
  ASSERT_EQ(run_command(std::string(GH_CLI_PATH) + " --quiet analyze " + kRun.string() + " --out " + out.string() + " --strain-mesh", log),
            0)
      << log;
  const auto grids = gh::testing::check_xdmf(out / "strain" / "eps_0.2000.xdmf");
  ASSERT_EQ(grids.size(), 1u);
  EXPECT_EQ(grids[0].topology, "Tetrahedron");
  const auto gamma = gh::testing::read_h5(out / "strain" / "eps_0.2000.h5", "/strain/shear_strain");
  ASSERT_FALSE(gamma.values.empty());
  for (const double g : gamma.values) ASSERT_NEAR(g, 0.1, 1e-9);
}

TEST_F(AnalyzeCli, VortexKindSelectsTheExtrema) {
  ASSERT_EQ(status_, 0) << output_;
  // The synthetic extrema: along the band 4 right- and 2 left-handed, 1 right-handed far away.
  const fs::path out = kRun / "right_only";
  std::string log;
  ASSERT_EQ(run_command(std::string(GH_CLI_PATH) + " --quiet analyze " + kRun.string() + " --out " + out.string() +
                            " --vortex-kind right",
                        log),
            0)
      << log;
  const auto p = gh::read_csv(out / "precursor.csv");
  EXPECT_EQ(p.column("vortices")(0), 5.0);
  EXPECT_EQ(p.column("vortices_inside")(0), 4.0);
  EXPECT_NE(run_command(std::string(GH_CLI_PATH) + " analyze " + kRun.string() + " --vortex-kind clockwise", log), 0);
}

// --vortices reads the extrema from another folder (a field and window of the vortex study): the
// run's own vortices/ moved there gives the same precursor table; an empty folder gives none.
TEST_F(AnalyzeCli, VorticesFromAnotherFolder) {
  ASSERT_EQ(status_, 0) << output_;
  const fs::path moved = kRun / "study_vortices";
  fs::copy(kRun / "vortices", moved, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  std::string log;
  ASSERT_EQ(run_command(std::string(GH_CLI_PATH) + " --quiet analyze " + kRun.string() + " --vortices " + moved.string() +
                            " --out " + (kRun / "from_moved").string(),
                        log),
            0)
      << log;
  EXPECT_EQ(gh::read_file(kRun / "from_moved" / "precursor.csv"), gh::read_file(kRun / "analysis" / "precursor.csv"));
  fs::create_directories(kRun / "no_vortices");
  ASSERT_EQ(run_command(std::string(GH_CLI_PATH) + " --quiet analyze " + kRun.string() + " --vortices " +
                            (kRun / "no_vortices").string() + " --out " + (kRun / "from_empty").string(),
                        log),
            0)
      << log;
  EXPECT_EQ(gh::read_csv(kRun / "from_empty" / "precursor.csv").column("has_vortices").sum(), 0.0);
}

TEST_F(AnalyzeCli, BadInputExitsWithCodeTwoNamingTheFile) {
  const fs::path bad = fs::temp_directory_path() / ("gh_analysis_cli_bad_" + std::to_string(getpid()));
  fs::remove_all(bad);
  fs::create_directories(bad / "snapshots");
  fs::copy_file(kRun / "snapshots" / "eps_0.0150.csv", bad / "snapshots" / "eps_0.0150.csv");
  write_text(bad / "snapshots" / "eps_0.0300.csv", "# box 0 0 0 1 1 1\nid,x\n1,oops\n");
  std::string out;
  EXPECT_EQ(run_command(std::string(GH_CLI_PATH) + " --quiet analyze " + bad.string(), out), 2);
  EXPECT_NE(out.find("eps_0.0300.csv"), std::string::npos) << out;
  write_text(bad / "snapshots" / "eps_0.0300.csv", snapshot_text(lattice_snapshot(Lattice::simple_cubic, 2.5e-3,
                                                                  make_box(gh::Vec3(0, 0, 0), gh::Vec3(0.04, 0.14, 0.02)))));
  write_text(bad / "vortices" / "eps_0.0150" / "extrema.csv", "section_z,x,y,value,kind,persistence\n0,0,0,0,up,0\n");
  EXPECT_EQ(run_command(std::string(GH_CLI_PATH) + " --quiet analyze " + bad.string(), out), 2);
  EXPECT_NE(out.find("extrema.csv:2"), std::string::npos) << out;
  EXPECT_EQ(run_command(std::string(GH_CLI_PATH) + " analyze " + (bad / "missing").string(), out), 2);
  EXPECT_NE(out.find("snapshots"), std::string::npos) << out;
  fs::remove_all(bad);
}
