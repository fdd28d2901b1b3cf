// gh::Config, the TOML layer under every scenario and specimen file: parse, then typed look-ups
// of keys the example files use, each under every type so that type and range refusals run, then
// finish(), which walks the unknown keys and suggests near ones.
#include <string>

#include "core/config.hpp"
#include "fuzz_common.hpp"

namespace {

void look_up(gh::ConfigSection s, int depth) {
  for (const char* k : {"e0", "seed", "packing", "sub_box", "young", "type", "a"}) {
    s.number(k, 0.0, gh::Range::positive());
    s.required_number(k, gh::Range::closed(-1.0, 1.0));
    s.integer(k, 0, 0, 1000);
    s.boolean(k, false);
    s.string(k, "", {"plane_strain", "triaxial"});
    s.numbers(k, {}, gh::Range::half_open(0.0, 1.0));
  }
  if (depth < 1)
    for (const char* t : {"box", "grading", "material", "test", "specimen", "output", "a"}) look_up(s.section(t), depth + 1);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(gh::fuzz::text(data, size));
  gh::fuzz::accepts(
      [&] {
        gh::Config cfg = gh::Config::parse(text, "fuzz.toml");
        look_up(cfg.root(), 0);
        cfg.finish();
      },
      {"fuzz.toml"});
  return 0;
}
