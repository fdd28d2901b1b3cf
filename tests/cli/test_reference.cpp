// docs/reference.md is `grainhodge reference`'s output (commands from the option tables, file keys
// from the parameter schemas): the committed file must be what the program prints now, and every
// key it lists must carry its unit and meaning.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "core/atomic_file.hpp"
#include "scenario/scenario.hpp"
#include "specimen/config.hpp"

namespace fs = std::filesystem;

namespace {

std::string program_output(const std::string& args) {
  std::string out;
  if (FILE* p = ::popen((std::string(GH_CLI_PATH) + " " + args).c_str(), "r")) {
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    ::pclose(p);
  }
  return out;
}

}  // namespace

TEST(Reference, CommittedReferenceIsWhatTheProgramPrints) {
  const std::string now = program_output("reference");
  ASSERT_FALSE(now.empty());
  const std::string committed = gh::read_file(fs::path(GH_SOURCE_DIR) / "docs" / "reference.md");
  EXPECT_EQ(committed, now) << "docs/reference.md is stale: regenerate it with\n"
                               "  build/apps/grainhodge/grainhodge reference > docs/reference.md";
}

TEST(Reference, EveryFileKeyHasItsUnitAndMeaning) {
  // Declared once in the schemas (core/schema.hpp); a key read without a Key would show up here.
  const auto scenario_keys = gh::scenario::scenario_keys();
  const auto specimen_keys = gh::specimen::specimen_keys();
  EXPECT_GT(scenario_keys.size(), 30u);
  EXPECT_GT(specimen_keys.size(), 25u);
  for (const auto* keys : {&scenario_keys, &specimen_keys})
    for (const auto& k : *keys) {
      EXPECT_FALSE(k.unit.empty()) << k.key << " has no unit";
      EXPECT_GT(k.help.size(), 3u) << k.key << " has no meaning";
      EXPECT_FALSE(k.type.empty()) << k.key << " has no type";
    }
}

TEST(Reference, KeysCarryTheReadersDefaults) {
  // Spot checks against the structs the readers fill (independent of the recording).
  const gh::scenario::Scenario s;
  for (const auto& k : gh::scenario::scenario_keys()) {
    if (k.key == "test.confining_stress") {
      EXPECT_EQ(std::stod(k.fallback), s.loading.confining_stress);
    } else if (k.key == "engine.damping") {
      EXPECT_EQ(std::stod(k.fallback), s.engine.damping);
    } else if (k.key == "test.type") {
      EXPECT_EQ(k.allowed, "plane_strain, triaxial");
    }
  }
}
