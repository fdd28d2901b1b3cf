// The 2D passive earth pressure test (issue 24): a layer of discs in a box under gravity, its left
// wall pushed into the fill. At rest the floor carries the fill's weight (statics, with
// frictionless side walls); a stopped run resumes bit for bit; a frictionless wall's peak
// coefficient K_p agrees with Rankine's (1 + sin φ)/(1 − sin φ), φ the peak of a 2D plane strain
// test of the same grains at the same stress level; a rough wall's K_p lies above it (Coulomb).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "core/json.hpp"
#include "io/snapshot_format.hpp"
#include "scenario/compression_test.hpp"
#include "scenario/passive_wall.hpp"
#include "specimen/generator.hpp"
#include "specimen/packing.hpp"

namespace fs = std::filesystem;
using namespace gh;
using namespace gh::scenario;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("gh_passive_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

specimen::Packing make_layer(const Vec3& size, double d_min, double d_max, double e0) {
  specimen::SpecimenParams sp;
  sp.dimension = 2;
  sp.box_size = size;
  sp.grading = specimen::GradingCurve::linear(d_min, d_max);
  sp.e0 = e0;
  sp.compaction.e0_tolerance = 0.01;
  sp.quiet = true;
  sp.threads = 1;
  return specimen::generate(sp).packing;
}

// A 4 × 1.5 cm box of about 400 discs (0.8–1.6 mm), 1 mm thick, dense.
const specimen::Packing& small_box() {
  static const specimen::Packing p = make_layer(Vec3(0.04, 0.015, 0.001), 0.8e-3, 1.6e-3, 0.22);
  return p;
}

PassiveWallScenario passive(const fs::path& dir, const specimen::Packing& packing, const std::string& test_keys,
                            const std::string& output_keys = "") {
  specimen::write_packing(dir / "box.csv", packing);
  std::ofstream(dir / "s.toml") << "[specimen]\npacking = \"box.csv\"\n[test]\ntype = \"passive_wall\"\n" << test_keys
                                << "\n[output]\nprogress_seconds = 1000\n" << output_keys << "\n";
  return load_passive_wall(dir / "s.toml");
}

std::string refusal(const std::string& text) {
  try {
    parse_passive_wall(text, "s.toml", fs::temp_directory_path());
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(PassiveWall, BadScenariosAreRefusedNamingTheKey) {
  const fs::path dir = scratch("refuse");
  specimen::write_packing(dir / "box.csv", small_box());
  const std::string head = "[specimen]\npacking = \"" + (dir / "box.csv").string() + "\"\n[test]\ntype = \"passive_wall\"\n";
  EXPECT_EQ(refusal(head), "");
  EXPECT_NE(refusal(head + "wall_sped = 0.1\n").find("wall_sped"), std::string::npos);
  EXPECT_NE(refusal(head + "wall_speed = 0.1\ninertial_number = 1e-3\n").find("not both"), std::string::npos);
  EXPECT_NE(refusal(head + "final_displacement = 0.1\n[output]\nsnapshots = [0.0, 0.2]\n").find("beyond test.final_displacement"),
            std::string::npos);
  EXPECT_NE(refusal(head + "wall_friction_angle = 90.0\n").find("wall_friction_angle"), std::string::npos);
  EXPECT_NE(refusal(head + "gravity = -9.81\n").find("gravity"), std::string::npos);
  EXPECT_NE(refusal(head + "wall = \"grains\"\nwall_friction_angle = 30.0\n").find("the plane's"), std::string::npos);
  EXPECT_NE(refusal(head + "wall_grain_diameter = 0.002\n").find("wall_grain_diameter is for"), std::string::npos);
  EXPECT_NE(refusal(head + "wall = \"glue\"\n").find("is not one of"), std::string::npos);
  EXPECT_NE(refusal("[specimen]\npacking = \"nope.csv\"\n[test]\ntype = \"passive_wall\"\n").find("no such file"), std::string::npos);
  // The file is recognised by its test type; a compression test's file is not one.
  std::ofstream(dir / "p.toml") << head;
  std::ofstream(dir / "c.toml") << "[test]\ntype = \"plane_strain\"\n";
  EXPECT_TRUE(is_passive_wall_file(dir / "p.toml"));
  EXPECT_FALSE(is_passive_wall_file(dir / "c.toml"));
  fs::remove_all(dir);
}

// The examples read the box their specimen step makes; read alone, that file is their only problem.
TEST(PassiveWall, TheExamplesParseButForTheirSpecimens) {
  for (const std::string name : {"passive_wall_2d", "passive_wall_2d_large"}) {
    const std::string text = read_file(fs::path(GH_SOURCE_DIR) / "examples" / (name + ".toml"));
    try {
      parse_passive_wall(text, name + ".toml", fs::temp_directory_path() / "gh_nowhere" / "examples");
      ADD_FAILURE() << name << ": a missing specimen was accepted";
    } catch (const InputError& e) {
      const std::string m = e.what();
      const std::string box = name.substr(std::string("passive_wall_").size());  // 2d, 2d_large
      EXPECT_NE(m.find("runs/specimen_passive_" + box + "/specimen.csv"), std::string::npos) << m;
      EXPECT_EQ(m.find("problems"), std::string::npos) << m;
    }
  }
}

TEST(PassiveWall, A3DPackingIsRefusedBeforeAnythingIsWritten) {
  const fs::path dir = scratch("three_d");
  specimen::Packing p = small_box();
  p.dimension = 3;
  p.box->hi[2] = p.box->lo[2] + 0.01;
  const PassiveWallScenario s = passive(dir, p, "");
  try {
    run_passive_wall(s, dir / "out", {.quiet = true, .threads = 1});
    FAIL() << "a 3D packing ran";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("runs in 2D"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "out" / "snapshots"));
  fs::remove_all(dir);
}

// Statics: with frictionless side walls nothing but the floor holds the fill up, so at rest it
// carries the weight Σ ρ·(4/3)πR³·g; the run then stays in its plane and K grows from K0.
TEST(PassiveWall, AtRestTheFloorCarriesTheWeightAndTheWallLoadsTheFill) {
  const fs::path dir = scratch("rest");
  const PassiveWallScenario s = passive(dir, small_box(), "gravity = 981.0\nfinal_displacement = 0.03\n",
                                        "interval = 0.005\nsnapshots = [0.0, 0.03]\n");
  const PassiveWallSummary r = run_passive_wall(s, dir / "out", {.quiet = true, .threads = 1});
  EXPECT_NEAR(r.floor_load_at_rest, 1.0, 0.01);
  EXPECT_GT(r.k0, 0.2);
  EXPECT_LT(r.k0, 1.5);
  EXPECT_GT(r.kp, 1.5 * r.k0);
  const CsvTable t = read_csv(dir / "out" / "timeseries.csv");
  EXPECT_NEAR(t.column("u_over_h").tail(1)(0), 0.03, 0.001);
  const CsvTable sn = read_csv(dir / "out" / "snapshots" / "u_0.0300.csv");
  const double z = small_box().box->lo[2] + 0.5e-3;
  for (Eigen::Index i = 0; i < sn.rows.rows(); ++i) ASSERT_EQ(sn.column("z")(i), z);
  const Json j = read_json(dir / "out" / "summary.json");
  EXPECT_EQ(j.value("test", std::string()), "passive_wall");
  for (Eigen::Index k = 0; k < t.rows.rows(); ++k) EXPECT_EQ(t.column("floor_shear_per_m")(k), 0.0);  // a frictionless floor
  fs::remove_all(dir);
}

// A rough floor (floor_friction_angle): the horizontal forces on the fill balance — the wall's push
// against the far wall's and the floor's (the top is free; at 100 g and I = 1e-3 inertia is small)
// — and the floor's shear never exceeds tan δ times its normal load (Coulomb at each contact, so in
// their sum); with friction it takes a part of the push a frictionless floor cannot.
TEST(PassiveWall, ARoughFloorTakesPartOfThePushWithinCoulombsBound) {
  const fs::path dir = scratch("rough_floor");
  const double delta = 30.0;
  const PassiveWallScenario s = passive(dir, small_box(), "gravity = 981.0\nfinal_displacement = 0.03\nfloor_friction_angle = 30.0\n",
                                        "interval = 0.0025\nsnapshots = [0.0, 0.03]\n");
  EXPECT_NEAR(s.floor_friction_angle, delta * std::numbers::pi / 180.0, 1e-15);
  run_passive_wall(s, dir / "out", {.quiet = true, .threads = 1});
  const CsvTable t = read_csv(dir / "out" / "timeseries.csv");
  const Json j = read_json(dir / "out" / "summary.json");
  const double weight_per_m = j.value("unit_weight_n_per_m3", 0.0) * j.value("fill_width_m", 0.0) * j.value("fill_height_m", 0.0);
  ASSERT_GT(weight_per_m, 0.0);
  double push = 0, imbalance = 0, floor = 0;
  for (Eigen::Index k = 0; k < t.rows.rows(); ++k) {
    const double shear = t.column("floor_shear_per_m")(k), normal = t.column("floor_load_over_weight")(k) * weight_per_m;
    EXPECT_LE(std::abs(shear), std::tan(delta * std::numbers::pi / 180.0) * normal * (1 + 1e-9)) << "row " << k;
    if (t.column("u_over_h")(k) < 0.01) continue;  // the fill still settling against the wall
    push += t.column("wall_force_per_m")(k);
    floor += shear;
    imbalance += t.column("wall_force_per_m")(k) - t.column("far_wall_force_per_m")(k) - shear;
  }
  ASSERT_GT(push, 0.0);
  EXPECT_LT(std::abs(imbalance) / push, 0.05);
  EXPECT_GT(floor / push, 0.05);  // the floor holds part of the fill back
  fs::remove_all(dir);
}

// A wall of grains (the very rough wall): a column of touching driven grains outside the fill's
// left face; they stay in their column, in the plane, without turning, and move by exactly the
// wall's displacement; the fill settles against them and loads them.
TEST(PassiveWall, AWallOfGrainsMovesAsOneWithoutTurningAndLoadsTheFill) {
  const fs::path dir = scratch("grains");
  const PassiveWallScenario s = passive(dir, small_box(), "gravity = 981.0\nwall = \"grains\"\nfinal_displacement = 0.02\n",
                                        "interval = 0.005\nsnapshots = [0.0, 0.02]\n");
  const PassiveWallSummary r = run_passive_wall(s, dir / "out", {.quiet = true, .threads = 1});
  EXPECT_GT(r.kp, 1.5 * r.k0);
  // At rest the fill's weight is carried by the floor and, through friction and interlocking, by
  // the wall's grains (the far wall is frictionless): floor = weight + the vertical force on the
  // grains (wall_shear_per_m, positive up), to the settling's unbalanced forces. Either sign is
  // possible: unloaded from above, the fill rises a little along the grains, which then hold it
  // down. (Before 2026-12-25 this asserted floor ≤ weight, which the last bits of the fill's
  // weight, changed by an ordered sum, showed to be chance: 1.0065 against 1.0 + 0.0020.)
  EXPECT_GT(r.floor_load_at_rest, 0.8);
  const Json j = read_json(dir / "out" / "summary.json");
  {
    const CsvTable t = read_csv(dir / "out" / "timeseries.csv");
    const double weight_per_m = j.value("unit_weight_n_per_m3", 0.0) * j.value("fill_width_m", 0.0) * j.value("fill_height_m", 0.0);
    ASSERT_GT(weight_per_m, 0.0);
    ASSERT_EQ(t.column("u_over_h")(0), 0.0);
    EXPECT_NEAR(t.column("floor_load_over_weight")(0), 1.0 + t.column("wall_shear_per_m")(0) / weight_per_m, 0.01);
    EXPECT_NEAR(t.column("floor_load_over_weight")(0), r.floor_load_at_rest, 1e-12);
  }
  const auto grains = static_cast<Eigen::Index>(j.value("wall_grains", 0));
  EXPECT_GE(grains, 8);  // 15 mm of 1.2 mm grains (d50 of 0.8–1.6 mm)
  const CsvTable a = read_csv(dir / "out" / "snapshots" / "u_0.0000.csv"), b = read_csv(dir / "out" / "snapshots" / "u_0.0200.csv");
  const Eigen::Index n = a.rows.rows();
  const double u = 0.02 * r.height;
  for (Eigen::Index i = n - grains; i < n; ++i) {  // rows in id order: the wall's grains come last
    EXPECT_NEAR(b.column("x")(i) - a.column("x")(i), b.column("x")(n - 1) - a.column("x")(n - 1), 1e-15);
    EXPECT_NEAR(b.column("x")(i) - a.column("x")(i), u, 0.02 * u);  // the last row reaches u/H = 0.02 within a step
    EXPECT_EQ(b.column("y")(i), a.column("y")(i));
    EXPECT_EQ(b.column("rotz")(i), 0.0);
    EXPECT_LT(b.column("x")(i), small_box().box->lo[0] + u);  // outside the fill's initial face, moved by u
  }
  fs::remove_all(dir);
}

class PassiveWallResume : public ::testing::TestWithParam<std::string> {};

TEST_P(PassiveWallResume, RunStoppedAndResumedEqualsTheWholeRun) {
  const fs::path dir = scratch("resume_" + GetParam());
  const PassiveWallScenario s = passive(dir, small_box(), "gravity = 981.0\nfinal_displacement = 0.02\nwall = \"" + GetParam() + "\"\n",
                                        "interval = 0.005\nsnapshots = [0.0, 0.02]\nincrement_steps = [10]\n");
  const PassiveWallSummary whole = run_passive_wall(s, dir / "whole", {.quiet = true, .threads = 1});
  run_passive_wall(s, dir / "split", {.quiet = true, .threads = 1, .max_steps = whole.push_steps / 2});
  run_passive_wall(s, dir / "split", {.quiet = true, .threads = 1, .resume = true});
  EXPECT_EQ(read_file(dir / "whole" / "timeseries.csv"), read_file(dir / "split" / "timeseries.csv"));
  EXPECT_EQ(read_file(dir / "whole" / "snapshots" / "u_0.0200.csv"), read_file(dir / "split" / "snapshots" / "u_0.0200.csv"));
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Walls, PassiveWallResume, ::testing::Values("plane", "grains"));

// Through the CLI: the test is told by its file's type; the run writes its files and the folder's
// resume says it is finished; a refused packing leaves no folder behind.
TEST(PassiveWall, TheCliRunsItAndRefusesA3DPackingWithoutAFolder) {
  const fs::path dir = scratch("cli");
  passive(dir, small_box(), "gravity = 981.0\nfinal_displacement = 0.01\n", "interval = 0.005\nsnapshots = [0.0, 0.01]\ncontacts = true\n");
  const std::string cli = GH_CLI_PATH;
  ASSERT_EQ(std::system((cli + " --quiet --threads 1 run " + (dir / "s.toml").string() + " --out " + (dir / "out").string() + " > " +
                         (dir / "stdout.txt").string()).c_str()),
            0);
  for (const char* f : {"timeseries.csv", "summary.json", "run.log", "run.json", "snapshots/u_0.0100.csv", "snapshots/particles.xdmf"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  EXPECT_NE(read_file(dir / "stdout.txt").find("peak K"), std::string::npos) << read_file(dir / "stdout.txt");
  // Shorter than the peak window (0.02): K_p is the mean of every row, above K0.
  const Json j = read_json(dir / "out" / "summary.json");
  EXPECT_FALSE(j.value("kp_window_full", true));
  EXPECT_GT(j.value("kp", 0.0), j.value("k0", 1e9));
  ASSERT_EQ(std::system((cli + " run --resume " + (dir / "out").string() + " > " + (dir / "resume.txt").string()).c_str()), 0);
  EXPECT_NE(read_file(dir / "resume.txt").find("finished already (u/H = 0.01"), std::string::npos) << read_file(dir / "resume.txt");
  // analyze reads its u_<u/H>.csv snapshots as a 2D compression test's: a row per snapshot, u/H in
  // the eps1 column, the maps labelled by u/H.
  ASSERT_EQ(std::system((cli + " --quiet --threads 1 analyze " + (dir / "out").string()).c_str()), 0);
  const CsvTable zones = read_csv(dir / "out" / "analysis" / "shear_zone.csv", {"eps1"});
  ASSERT_EQ(zones.rows.rows(), 2);
  EXPECT_NEAR(zones.column("eps1")(1), 0.01, 1e-4);  // the step that reaches it
  EXPECT_TRUE(fs::exists(dir / "out" / "analysis" / "maps" / "u_0.0100_rotation.csv"));
  EXPECT_EQ(read_json(dir / "out" / "analysis" / "summary.json").value("dimension", 0), 2);
  // With contact lists, its micromechanics: at rest the Love–Weber σ_yy over the box is the weight's
  // mean overburden, ∫σ_yy dV / V = γ·H²/(2·h) for a fill of height H in a box of height h (σ_yy =
  // γ·(H − y) below the surface, nothing above it).
  const CsvTable micro = read_csv(dir / "out" / "analysis" / "micromechanics.csv", {"eps1", "sigma_yy", "sigma_zz"});
  ASSERT_EQ(micro.rows.rows(), 2);
  const double gamma = j.value("unit_weight_n_per_m3", 0.0), height = j.value("fill_height_m", 0.0);
  const Box box = *io::find_box(read_csv(dir / "out" / "snapshots" / "u_0.0000.csv", {"id"}));
  const double overburden = gamma * height * height / (2.0 * box.size()[1]);
  EXPECT_NEAR(micro.column("sigma_yy")(0), overburden, 0.05 * overburden);
  EXPECT_EQ(micro.column("sigma_zz")(0), 0.0);
  // A new run over it with --force starts clean: an earlier run's snapshot would be read with the new.
  std::ofstream(dir / "out" / "snapshots" / "u_0.5000.csv") << "stale\n";
  ASSERT_EQ(std::system((cli + " --quiet --threads 1 run " + (dir / "s.toml").string() + " --out " + (dir / "out").string() +
                         " --force > /dev/null").c_str()),
            0);
  EXPECT_FALSE(fs::exists(dir / "out" / "snapshots" / "u_0.5000.csv"));
  EXPECT_TRUE(fs::exists(dir / "out" / "snapshots" / "u_0.0100.csv"));
  specimen::Packing p = small_box();
  p.dimension = 3;
  specimen::write_packing(dir / "box.csv", p);
  EXPECT_EQ(WEXITSTATUS(std::system((cli + " --quiet run " + (dir / "s.toml").string() + " --out " + (dir / "refused").string() + " 2> /dev/null").c_str())), 2);
  EXPECT_FALSE(fs::exists(dir / "refused"));
  fs::remove_all(dir);
}

// Rankine: behind a frictionless wall the passive state is σh = K_p·σv with K_p = (1 + sin φ)/(1 −
// sin φ). φ comes from a 2D plane strain test of the same grading and density at σc = γ·H/2, the
// fill's mean overburden (its minor principal stress in the passive state). Gravity 100 g: the
// stresses stay far below E_c (rigid grains either way, σ/E_c ≈ 1e-4), so K does not depend on g,
// and the quasi-static wall may move 10 × faster than at 1 g (docs/validation.md has both).
TEST(PassiveWall, FrictionlessWallGivesRankinesPassiveCoefficient) {
  const fs::path dir = scratch("rankine");
  const specimen::Packing box = make_layer(Vec3(0.12, 0.04, 0.0025), 1.25e-3, 3.75e-3, 0.20);
  const PassiveWallScenario smooth = passive(dir, box, "gravity = 981.0\nfinal_displacement = 0.2\n", "interval = 0.0025\nsnapshots = [0.0]\n");
  const PassiveWallSummary wall = run_passive_wall(smooth, dir / "smooth", {.quiet = true, .threads = 1});
  const double overburden = 0.5 * wall.unit_weight * wall.height;

  specimen::write_packing(dir / "column.csv", make_layer(Vec3(0.04, 0.14, 0.0025), 1.25e-3, 3.75e-3, 0.20));
  std::ofstream(dir / "ps.toml") << "[specimen]\npacking = \"column.csv\"\n[test]\ntype = \"plane_strain\"\nconfining_stress = "
                                 << overburden << "\nfinal_strain = 0.12\n[consolidation]\nfrictionless = false\n"
                                 << "[output]\nsnapshot_strains = [0.0]\nsnapshot_interval = 0.0\nparaview = false\n";
  const RunSummary ps = run_compression(load_scenario(dir / "ps.toml"), dir / "ps", {.quiet = true, .threads = 1});
  const double sin_phi = std::sin(ps.peak_phi_deg * std::numbers::pi / 180);
  const double rankine = (1 + sin_phi) / (1 - sin_phi);
  RecordProperty("kp", std::to_string(wall.kp));
  RecordProperty("rankine", std::to_string(rankine));
  EXPECT_NEAR(wall.kp / rankine, 1.0, 0.2) << "K_p " << wall.kp << " at u/H = " << wall.kp_displacement << "; phi " << ps.peak_phi_deg
                                           << " deg at " << overburden << " Pa gives " << rankine;
  // Rankine's K0 < 1 < K_p and the line of action near H/3 (a triangular pressure).
  EXPECT_LT(wall.k0, 1.0);
  EXPECT_NEAR(wall.resultant_height_at_peak, 1.0 / 3.0, 0.08);
  fs::remove_all(dir);
}
