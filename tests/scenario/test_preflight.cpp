// The checks before a run (scenario/preflight.hpp): estimates computed independently here from the
// cut, and the plausibility refusals turned into warnings by allow_implausible.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/error.hpp"
#include "scenario/preflight.hpp"

namespace {

using namespace gh::scenario;

Scenario tiny(const std::string& extra_material = "", const std::string& extra = "") {
  const auto packing = std::filesystem::path(GH_SOURCE_DIR) / "tests" / "data" / "packing_10k.csv";
  return parse_scenario("[specimen]\npacking = \"" + packing.string() +
                            "\"\nsub_box = [0.0, 0.0, 0.0, 0.0135, 0.027, 0.009]\n[material]\n" + extra_material +
                            "\n[test]\nstrain_rate = 20.0\nfinal_strain = 0.003\n" + extra,
                        "tiny.toml", ".");
}

}  // namespace

TEST(Preflight, EstimatesFollowFromTheCut) {
  const Scenario s = tiny();
  const auto specimen = load_specimen(s);
  const RunEstimate e = preflight(s, {});
  EXPECT_EQ(e.spheres, specimen.size());
  // Membrane on the two x faces (plane strain), grid spacing half the smallest radius.
  const double spacing = 0.5 * specimen.radii.minCoeff();
  EXPECT_EQ(e.membrane_cells, static_cast<std::size_t>(2 * std::ceil(0.027 / spacing) * std::ceil(0.009 / spacing)));
  // dt = 0.5 · R_min·sqrt(ρ/E) with the paper's ρ = 2550 kg/m³ and E_c = 0.3 GPa.
  EXPECT_NEAR(e.time_step, 0.5 * specimen.radii.minCoeff() * std::sqrt(2550.0 / 0.3e9), 1e-15);
  EXPECT_NEAR(static_cast<double>(e.shear_steps), std::ceil(0.003 / (20.0 * e.time_step)), 1.0);
  EXPECT_GT(e.memory_bytes, static_cast<double>(e.spheres) * 1000);
  EXPECT_TRUE(e.warnings.empty());
}

TEST(Preflight, ImplausibleValuesAreRefusedOrWarnedOnRequest) {
  const Scenario s = tiny("young = 0.3\n");
  try {
    preflight(s, {});
    FAIL() << "young = 0.3 Pa accepted";
  } catch (const gh::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("given in GPa?"), std::string::npos) << e.what();
  }
  const RunEstimate e = preflight(s, {.memory_bytes = 0, .allow_implausible = true});
  ASSERT_GE(e.warnings.size(), 2u);  // young, and the time step it gives
  EXPECT_NE(e.warnings[0].find("accepted: --allow-implausible"), std::string::npos) << e.warnings[0];
  // A memory limit is not a plausibility question: allow_implausible does not lift it.
  EXPECT_THROW(preflight(tiny(), {.memory_bytes = 1e6, .allow_implausible = true}), gh::InputError);
}

TEST(Preflight, QuickButNotQuasiStaticIsAWarning) {
  // I between 1e-2 and 0.05: run, with a warning.
  Scenario fast = tiny();
  fast.loading.strain_rate = 80.0;  // I ≈ 0.02
  const RunEstimate w = preflight(fast, {});
  ASSERT_EQ(w.warnings.size(), 1u);
  EXPECT_NE(w.warnings[0].find("not quasi-static"), std::string::npos);
}
