#pragma once
// The look-ups the config harness (fuzz_config.cpp) and its replay in the test suite
// (tests/reliability/test_reader_robustness.cpp) make on a parsed gh::Config: the keys the example
// files use, each under every type, so that type and range refusals run, in sections two deep.
#include "core/config.hpp"

namespace gh::fuzz {

inline void config_look_up(gh::ConfigSection s, int depth) {
  for (const char* k : {"e0", "seed", "packing", "sub_box", "young", "type", "a"}) {
    s.number(k, 0.0, gh::Range::positive());
    s.required_number(k, gh::Range::closed(-1.0, 1.0));
    s.integer(k, 0, 0, 1000);
    s.boolean(k, false);
    s.string(k, "", {"plane_strain", "triaxial"});
    s.numbers(k, {}, gh::Range::half_open(0.0, 1.0));
  }
  if (depth < 1)
    for (const char* t : {"box", "grading", "material", "test", "specimen", "output", "a"})
      config_look_up(s.section(t), depth + 1);
}

}  // namespace gh::fuzz
