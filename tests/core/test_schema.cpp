// core/schema.hpp: one field list read from TOML, recorded for --resume and written to JSON. A toy
// struct with every kind of field; the expected values are the ones written into the file.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <utility>

#include "core/error.hpp"
#include "core/schema.hpp"

using gh::Config;
using gh::Range;
using gh::schema::Key;
using gh::schema::OnResume;

namespace {

enum class Shape { round, angular };

struct Params {
  double stiffness = 1.0;
  double angle = 0.1;  // rad
  long steps = 10;
  bool on = false;
  Shape shape = Shape::round;
  std::vector<long> windows;
  std::optional<double> rate;
  double note = 3.0;  // free on resume
};

template <class V, class P>
void fields(V& v, P& p) {
  v.section("law", [&] {
    v.number(Key{"stiffness", "N/m", "spring", Range::positive()}, p.stiffness);
    v.angle(Key{"angle_deg", "deg", "friction", Range::half_open(0.0, 90.0)}, p.angle);
    v.integer(Key{"steps", "steps", "count", Range::closed(1, 100)}, p.steps);
    v.flag(Key{"on", "-", "switch"}, p.on);
    v.choice(Key{"shape", "-", "grain shape"}, p.shape, {{"round", Shape::round}, {"angular", Shape::angular}});
  });
  v.integers(Key{"windows", "steps", "windows", Range::closed(1, 1e3)}, p.windows);
  v.optional(Key{"rate", "1/s", "rate", Range::positive()}, p.rate);
  v.number(Key{"note", "-", "free", {}, OnResume::free}, p.note);
}

Params read(const std::string& text) {
  Config cfg = Config::parse(text, "p.toml");
  Params p;
  gh::schema::Reader r(cfg, "p.toml");
  fields(r, p);
  cfg.finish();
  return p;
}

}  // namespace

TEST(Schema, ReadsEveryKindOfFieldAndKeepsDefaults) {
  const Params p = read("windows = [1, 20]\n[law]\nstiffness = 2.5\nangle_deg = 30\nsteps = 7\non = true\nshape = \"angular\"\n");
  EXPECT_EQ(p.stiffness, 2.5);
  EXPECT_NEAR(p.angle, std::numbers::pi / 6, 1e-15);
  EXPECT_EQ(p.steps, 7);
  EXPECT_TRUE(p.on);
  EXPECT_EQ(p.shape, Shape::angular);
  EXPECT_EQ(p.windows, (std::vector<long>{1, 20}));
  EXPECT_FALSE(p.rate.has_value());
  EXPECT_EQ(p.note, 3.0);
  const Params d = read("");
  EXPECT_EQ(d.stiffness, 1.0);
  EXPECT_NEAR(d.angle, 0.1, 1e-15);
  EXPECT_EQ(d.shape, Shape::round);
}

TEST(Schema, RefusesOutOfRangeValuesAndUnknownKeys) {
  const auto refusal = [](const std::string& text) -> std::string {
    try {
      read(text);
    } catch (const gh::InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(refusal("[law]\nsteps = 0\n").find("'law.steps' = 0 is outside [1, 100]"), std::string::npos);
  EXPECT_NE(refusal("[law]\nangle_deg = 90\n").find("is outside [0, 90)"), std::string::npos);
  EXPECT_NE(refusal("windows = [1.5]\n").find("windows: 1.5 is not a whole number"), std::string::npos);
  EXPECT_NE(refusal("[law]\nshape = \"cubic\"\n").find("not one of: round, angular"), std::string::npos);
  EXPECT_NE(refusal("[law]\nstifness = 2\n").find("did you mean 'law.stiffness'"), std::string::npos);
}

TEST(Schema, DescribesUnitsAndMeaningsForTheReference) {
  Config cfg = Config::parse("", "p.toml");
  Params p;
  gh::schema::Reader r(cfg);
  fields(r, p);
  ASSERT_EQ(cfg.keys().size(), 8u);
  EXPECT_EQ(cfg.keys()[0].key, "law.stiffness");
  EXPECT_EQ(cfg.keys()[0].unit, "N/m");
  EXPECT_EQ(cfg.keys()[0].allowed, "(0, inf)");
  EXPECT_EQ(cfg.keys()[1].fallback, "5.72958");  // 0.1 rad in degrees, six digits
  EXPECT_EQ(cfg.keys()[4].allowed, "round, angular");
  EXPECT_EQ(cfg.keys()[6].key, "rate");
  EXPECT_EQ(cfg.keys()[6].help, "rate");
}

TEST(Schema, SettingsListTheFixedFieldsExactly) {
  Params p;
  p.stiffness = 0.1 + 0.2;  // not 0.3: the text must read back as the same double
  p.angle = std::numbers::pi / 4;
  p.windows = {1, 10};
  gh::schema::Settings s;
  fields(s, std::as_const(p));
  const auto& v = s.values();
  ASSERT_EQ(v.size(), 7u);  // `note` is free
  EXPECT_EQ(v[0].first, "law.stiffness");
  EXPECT_EQ(std::stod(v[0].second), 0.1 + 0.2);
  EXPECT_EQ(v[1].first, "law.angle_deg");
  EXPECT_NEAR(std::stod(v[1].second), 45.0, 1e-12);
  EXPECT_EQ(v[4].second, "round");
  EXPECT_EQ(v[5].second, "[1, 10]");
  EXPECT_EQ(v[6].second, "(absent)");
}

TEST(Schema, JsonHoldsTheValuesAsTheFileGivesThem) {
  Params p;
  p.angle = std::numbers::pi / 3;
  p.rate = 2.0;
  gh::Json j = gh::Json::object();
  gh::schema::JsonWriter w(j);
  fields(w, std::as_const(p));
  EXPECT_EQ(j["law"]["stiffness"].get<double>(), 1.0);
  EXPECT_NEAR(j["law"]["angle_deg"].get<double>(), 60.0, 1e-12);
  EXPECT_EQ(j["law"]["shape"].get<std::string>(), "round");
  EXPECT_EQ(j["rate"].get<double>(), 2.0);
  EXPECT_EQ(j["note"].get<double>(), 3.0);
}
