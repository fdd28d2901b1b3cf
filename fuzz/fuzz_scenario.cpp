// Scenario files (scenario::parse_scenario), with a base directory that does not exist so that a
// relative packing path is refused without touching the file system beyond a stat.
#include <string>

#include "fuzz_common.hpp"
#include "scenario/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(gh::fuzz::text(data, size));
  gh::fuzz::accepts([&] { gh::scenario::parse_scenario(text, "fuzz.toml", "/nonexistent/gh-fuzz"); }, {"fuzz.toml"});
  return 0;
}
