#include <gtest/gtest.h>

#include "core/config.hpp"
#include "core/error.hpp"

using gh::Config;
using gh::InputError;
using gh::Range;

namespace {
std::string error_of(const std::string& text, void (*read)(Config&)) {
  try {
    Config c = Config::parse(text, "s.toml");
    read(c);
    c.finish();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

void read_material(Config& c) {
  auto m = c.section("material");
  m.number("young", 0.3e9, Range::positive());
  m.number("density", 2550, Range::positive());
  m.string("law", "paper", {"paper", "yade"});
  c.root().integer("seed", 1, 0);
}
}  // namespace

TEST(Config, ReadsValuesAndDefaults) {
  Config c = Config::parse("seed = 7\n[material]\nyoung = 1e8\n", "s.toml");
  auto m = c.section("material");
  EXPECT_EQ(m.number("young", 0.3e9, Range::positive()), 1e8);
  EXPECT_EQ(m.number("density", 2550, Range::positive()), 2550);
  EXPECT_EQ(c.root().integer("seed", 1, 0), 7);
  EXPECT_NO_THROW(c.finish());
}

TEST(Config, UnknownKeyNamesLineAndSuggestsNearest) {
  const auto e = error_of("[material]\nyoung = 1e8\ndensty = 3\n", read_material);
  EXPECT_NE(e.find("s.toml:3: unknown key 'material.densty' (did you mean 'material.density'?)"), std::string::npos) << e;
}

TEST(Config, ListsEveryProblemAtOnce) {
  const auto e = error_of("seed = -1\n[material]\nyoung = -5\nlaw = \"other\"\ndensity = \"heavy\"\n", read_material);
  EXPECT_NE(e.find("4 problems"), std::string::npos) << e;
  EXPECT_NE(e.find("'material.young' = -5 is outside"), std::string::npos) << e;
  EXPECT_NE(e.find("must be a number"), std::string::npos) << e;
  EXPECT_NE(e.find("is not one of: paper, yade"), std::string::npos) << e;
  EXPECT_NE(e.find("'seed' = -1 is outside"), std::string::npos) << e;
}

TEST(Config, SyntaxErrorNamesLine) {
  const auto e = error_of("[material]\nyoung = = 3\n", read_material);
  EXPECT_NE(e.find("s.toml:2: TOML syntax error"), std::string::npos) << e;
}

TEST(Config, RejectsNonFiniteAndRequiresRequired) {
  auto read = [](Config& c) { c.root().required_number("speed", Range::positive()); };
  EXPECT_NE(error_of("speed = nan\n", read).find("outside"), std::string::npos);
  EXPECT_NE(error_of("", read).find("'speed' is required"), std::string::npos);
}
