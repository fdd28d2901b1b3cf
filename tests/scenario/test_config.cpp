// Scenario files: defaults, relative paths, and every refusal the issue asks for (unknown key,
// missing specimen, negative speed, strain targets out of order or beyond the final strain,
// the membrane not implemented yet), each with a message that names the problem.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <string>
#include <unistd.h>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "scenario/compression_test.hpp"
#include "scenario/scenario.hpp"
#include "specimen/config.hpp"

namespace fs = std::filesystem;
using namespace gh::scenario;

namespace {

const fs::path kTestData = fs::path(GH_SOURCE_DIR) / "tests" / "data";
const std::string kPackingLine = "[specimen]\npacking = \"packing_10k.csv\"\n";

Scenario parse(const std::string& text) { return parse_scenario(text, "test.toml", kTestData); }

// The InputError message of parsing `text` ("" if it parsed).
std::string refusal(const std::string& text) {
  try {
    parse(text);
  } catch (const gh::InputError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(ScenarioConfig, DefaultsAreThePapersTest) {
  const Scenario s = parse(kPackingLine);
  EXPECT_EQ(s.type, TestType::PlaneStrain);
  EXPECT_EQ(s.lateral_boundary, LateralBoundaryType::Membrane);
  EXPECT_EQ(s.specimen.packing, kTestData / "packing_10k.csv");
  EXPECT_DOUBLE_EQ(s.loading.confining_stress, 200e3);
  EXPECT_FALSE(s.loading.strain_rate);
  EXPECT_FALSE(s.loading.inertial_number);
  EXPECT_NEAR(s.material.friction_angle, 18.0 * std::numbers::pi / 180.0, 1e-15);
  EXPECT_DOUBLE_EQ(s.material.rolling_stiffness, 0.7);
  EXPECT_DOUBLE_EQ(s.material.rolling_limit, 0.4);
  EXPECT_DOUBLE_EQ(s.material.density, 2550.0);
  EXPECT_DOUBLE_EQ(s.engine.damping, 0.08);
  const std::vector<double> expected = {0.0, 0.015, 0.03, 0.05, 0.10, 0.20, 0.30};
  EXPECT_EQ(s.output.snapshot_strains, expected);
}

TEST(ScenarioConfig, DefaultSnapshotStrainsAreCappedByTheFinalStrain) {
  const Scenario s = parse(kPackingLine + "[test]\nfinal_strain = 0.07\n");
  const std::vector<double> expected = {0.0, 0.015, 0.03, 0.05, 0.07};
  EXPECT_EQ(s.output.snapshot_strains, expected);
}

TEST(ScenarioConfig, OverridesAreRead) {
  const Scenario s = parse(kPackingLine +
                           "[material]\nfriction_angle_deg = 30\ndensity = 2650\n"
                           "[test]\ntype = \"triaxial\"\nconfining_stress = 100e3\nstrain_rate = 2.0\nfinal_strain = 0.15\n"
                           "[output]\nsnapshot_strains = [0.0, 0.1]\nincrement_window = 0.01\nenergy_balance = true\n");
  EXPECT_EQ(s.type, TestType::Triaxial);
  EXPECT_NEAR(s.material.friction_angle, std::numbers::pi / 6.0, 1e-15);
  EXPECT_DOUBLE_EQ(s.material.density, 2650.0);
  EXPECT_DOUBLE_EQ(*s.loading.strain_rate, 2.0);
  EXPECT_DOUBLE_EQ(s.output.increment_window, 0.01);
  EXPECT_TRUE(s.output.energy_balance);
}

// One [material] block for the specimen and the scenario files: the same keys are accepted by
// both (twisting was the scenario's only, wall_young the specimen's only) and mean the same.
TEST(ScenarioConfig, MaterialBlockIsTheSpecimens) {
  const std::string material = "[material]\nyoung = 0.5e9\nrolling_limit = 0.3\ntwisting = false\nwall_young = 0.2e9\n";
  const Scenario s = parse(kPackingLine + material);
  gh::Config spec = gh::Config::parse("e0 = 0.6\n[box]\nwidth_x = 0.01\nheight_y = 0.02\ndepth_z = 0.01\n" + material, "spec.toml");
  const gh::specimen::SpecimenParams p = gh::specimen::read_specimen_config(spec);
  for (const gh::dem::Material* m : {&s.material, &p.material}) {
    EXPECT_DOUBLE_EQ(m->young, 0.5e9);
    EXPECT_DOUBLE_EQ(m->rolling_limit, 0.3);
    EXPECT_FALSE(m->twisting);
  }
  EXPECT_DOUBLE_EQ(s.wall_material.young, 0.2e9);
  EXPECT_DOUBLE_EQ(p.wall_material.young, 0.2e9);
  // Without wall_young the walls take the grains' E_c in both.
  const Scenario plain = parse(kPackingLine + "[material]\nyoung = 0.5e9\n");
  EXPECT_DOUBLE_EQ(plain.wall_material.young, 0.5e9);
}

TEST(ScenarioConfig, LoadingRateFromTheInertialNumber) {
  // I = ε̇·d50·sqrt(ρ/σc) ⇒ ε̇ = I/(d50·sqrt(ρ/σc)); by hand for d50 = 2 mm, ρ = 2500, σc = 1e5:
  // sqrt(0.025) = 0.158113883, ε̇ = 1e-3/(2e-3·0.158113883) = 3.16227766 1/s.
  LoadingSpec l;
  l.confining_stress = 1e5;
  l.inertial_number = 1e-3;
  EXPECT_NEAR(loading_strain_rate(l, 2e-3, 2500.0), 3.16227766, 1e-8);
  l.inertial_number.reset();  // the default I = 1e-3
  EXPECT_NEAR(loading_strain_rate(l, 2e-3, 2500.0), 3.16227766, 1e-8);
  l.strain_rate = 7.0;
  EXPECT_DOUBLE_EQ(loading_strain_rate(l, 2e-3, 2500.0), 7.0);
}

TEST(ScenarioConfig, MassMedianDiameter) {
  // Volumes 1, 8, 27 (radii 1, 2, 3): half of 36 is reached at radius 3 → d50 = 6.
  Eigen::VectorXd r(3);
  r << 2.0, 3.0, 1.0;
  EXPECT_DOUBLE_EQ(mass_median_diameter(r), 6.0);
}

TEST(ScenarioConfig, UnknownKeyWithSuggestion) {
  const std::string m = refusal(kPackingLine + "[test]\nconfining_stres = 1e5\n");
  EXPECT_TRUE(contains(m, "unknown key 'test.confining_stres'")) << m;
  EXPECT_TRUE(contains(m, "did you mean 'test.confining_stress'")) << m;
}

TEST(ScenarioConfig, OldVtkKeyNamesItsNewName) {
  const std::string m = refusal(kPackingLine + "[output]\nvtk = false\n");
  EXPECT_TRUE(contains(m, "output.vtk is now output.paraview")) << m;
  EXPECT_FALSE(contains(m, "unknown key")) << m;
  EXPECT_FALSE(parse(kPackingLine + "[output]\nparaview = false\n").output.paraview);
}

TEST(ScenarioConfig, MissingSpecimen) {
  EXPECT_TRUE(contains(refusal("[test]\nstrain_rate = 1.0\n"), "specimen.packing is required"));
  const std::string m = refusal("[specimen]\npacking = \"no_such_file.csv\"\n");
  EXPECT_TRUE(contains(m, "no such file")) << m;
}

TEST(ScenarioConfig, NegativeSpeed) {
  const std::string m = refusal(kPackingLine + "[test]\nstrain_rate = -1.0\n");
  EXPECT_TRUE(contains(m, "strain_rate must be > 0")) << m;
  EXPECT_TRUE(contains(refusal(kPackingLine + "[test]\ninertial_number = -1e-3\n"), "inertial_number must be > 0"));
  EXPECT_TRUE(contains(refusal(kPackingLine + "[test]\ninertial_number = 1e-3\nstrain_rate = 1.0\n"), "not both"));
}

TEST(ScenarioConfig, StrainTargetsOutOfOrderOrBeyondTheEnd) {
  std::string m = refusal(kPackingLine + "[test]\nfinal_strain = 0.1\n[output]\nsnapshot_strains = [0.0, 0.05, 0.03]\n");
  EXPECT_TRUE(contains(m, "strictly increasing")) << m;
  m = refusal(kPackingLine + "[test]\nfinal_strain = 0.1\n[output]\nsnapshot_strains = [0.0, 0.2]\n");
  EXPECT_TRUE(contains(m, "beyond test.final_strain")) << m;
}

TEST(ScenarioConfig, MembraneKeysAndTheirLimits) {
  const Scenario s = parse(kPackingLine + "[test]\nlateral_boundary = \"servo_walls\"\n[membrane]\ngrid_spacing = 2e-4\n"
                                          "smoothing = 3e-3\nupdate_interval = 4\nloose_grains = \"guided\"\nloose_grain_speed = 0.2\n");
  EXPECT_EQ(s.lateral_boundary, LateralBoundaryType::ServoWalls);
  EXPECT_EQ(s.membrane.loose_grains, LooseGrains::Guided);
  EXPECT_DOUBLE_EQ(s.membrane.loose_grain_speed, 0.2);
  EXPECT_EQ(parse(kPackingLine).membrane.loose_grains, LooseGrains::Pushed);
  EXPECT_TRUE(contains(refusal(kPackingLine + "[membrane]\nloose_grains = \"gently\"\n"), "is not one of"));
  EXPECT_TRUE(contains(refusal(kPackingLine + "[membrane]\nloose_grain_speed = -0.1\n"), "loose_grain_speed"));
  EXPECT_DOUBLE_EQ(s.membrane.grid_spacing, 2e-4);
  EXPECT_DOUBLE_EQ(s.membrane.smoothing, 3e-3);
  EXPECT_EQ(s.membrane.update_interval, 4);
  EXPECT_TRUE(contains(refusal(kPackingLine + "[membrane]\ngrid_spacing = -1e-3\n"), "grid_spacing"));
  EXPECT_TRUE(contains(refusal(kPackingLine + "[membrane]\nupdate_interval = 0\n"), "update_interval"));
  EXPECT_TRUE(contains(refusal(kPackingLine + "[membrane]\ngrid_spaceing = 1e-3\n"), "did you mean"));
  EXPECT_TRUE(contains(refusal(kPackingLine + "[test]\nlateral_boundary = \"rubber\"\n"), "is not one of"));
}

TEST(ScenarioConfig, AllProblemsAtOnce) {
  const std::string m = refusal("[test]\nstrain_rate = -1.0\nbogus = 1\n");
  EXPECT_TRUE(contains(m, "3 problems")) << m;
}

TEST(ScenarioConfig, ExamplesParse) {
  for (const char* name : {"plane_strain_servo_10k.toml", "triaxial_small.toml"}) {
    const fs::path p = fs::path(GH_SOURCE_DIR) / "examples" / name;
    EXPECT_NO_THROW(load_scenario(p)) << p;
  }
  // The walk-through's scenario reads the specimen its first step makes (tests/cli/test_readme.cpp
  // runs both); read alone, it names that file.
  const std::string text = gh::read_file(fs::path(GH_SOURCE_DIR) / "examples" / "plane_strain_small.toml");
  try {
    parse_scenario(text, "plane_strain_small.toml", fs::temp_directory_path() / "gh_nowhere" / "examples");
    ADD_FAILURE() << "a missing specimen was accepted";
  } catch (const gh::InputError& e) {
    EXPECT_TRUE(contains(e.what(), "runs/specimen_small/specimen.csv")) << e.what();
  }
  const Scenario s = load_scenario(fs::path(GH_SOURCE_DIR) / "examples" / "plane_strain_servo_10k.toml");
  EXPECT_DOUBLE_EQ(*s.loading.strain_rate, 2.0);
  EXPECT_DOUBLE_EQ(s.loading.final_strain, 0.15);
  EXPECT_TRUE(fs::equivalent(s.specimen.packing, kTestData / "packing_10k.csv"));
}

TEST(ScenarioConfig, RunRefusesAnInvalidScenarioBeforeWritingAnything) {
  Scenario s;
  s.specimen.packing = kTestData / "packing_10k.csv";
  s.loading.strain_rate = -2.0;
  const fs::path out = fs::temp_directory_path() / ("gh_scen_refuse_" + std::to_string(::getpid()));
  fs::remove_all(out);
  EXPECT_THROW(run_compression(s, out, {.quiet = true}), gh::InputError);
  EXPECT_FALSE(fs::exists(out));
}

// summary.json's "parameters" (the schema's JSON writer) written back as TOML must read as the
// same scenario: every key reaches the summary under its own name, in the file's units.
TEST(ScenarioConfig, ParametersInTheSummaryReadBackAsTheSameScenario) {
  const Scenario a = parse(kPackingLine +
                           "sub_box = [0.001, 0.002, 0.003, 0.02, 0.03, 0.025]\n"
                           "[material]\nfriction_angle_deg = 25\nyoung = 1e8\ntwisting = false\nwall_young = 2e8\n"
                           "[test]\ntype = \"triaxial\"\nlateral_boundary = \"servo_walls\"\nconfining_stress = 1e5\n"
                           "strain_rate = 3\nfinal_strain = 0.12\n"
                           "[consolidation]\nmax_steps = 1234\nfrictionless = false\n"
                           "[servo]\ngain = 0.3\n[membrane]\nupdate_interval = 3\n[engine]\ndamping = 0.1\n"
                           "[output]\nsnapshot_strains = [0.0, 0.05]\nincrement_steps = [1, 100]\ncheckpoint_steps = 50\n"
                           "[watchdog]\nmax_overlap = 0.3\n");
  // The values given (independent of the writer):
  EXPECT_NEAR(a.material.friction_angle, 25 * std::numbers::pi / 180, 1e-15);
  EXPECT_EQ(a.wall_material.young, 2e8);
  EXPECT_EQ(a.type, TestType::Triaxial);
  ASSERT_TRUE(a.specimen.sub_box.has_value());
  EXPECT_EQ(a.specimen.sub_box->hi.y(), 0.03);
  EXPECT_EQ(a.output.increment_steps, (std::vector<long>{1, 100}));
  EXPECT_EQ(a.consolidation.max_steps, 1234);

  const gh::Json j = parameters_json(a);
  EXPECT_DOUBLE_EQ(j["material"]["friction_angle_deg"].get<double>(), 25.0);
  EXPECT_EQ(j["test"]["type"].get<std::string>(), "triaxial");
  EXPECT_TRUE(j["test"]["inertial_number"].is_null());
  std::string toml;
  for (const auto& [section, keys] : j.items()) {
    toml += "[" + section + "]\n";
    for (const auto& [key, value] : keys.items())
      if (!value.is_null()) toml += key + " = " + value.dump() + "\n";
  }
  const Scenario b = parse(toml);
  EXPECT_EQ(fixed_settings(a), fixed_settings(b)) << toml;
  EXPECT_EQ(parameters_json(b), j) << toml;
  // And a changed key changes the settings a resume compares.
  Scenario c = b;
  c.material.rolling_limit = 0.41;
  EXPECT_NE(fixed_settings(c), fixed_settings(b));
}
