// gh::Config, the TOML layer under every scenario and specimen file: parse, then typed look-ups
// of keys the example files use, each under every type so that type and range refusals run, then
// finish(), which walks the unknown keys and suggests near ones.
#include <string>

#include "config_look_up.hpp"
#include "core/config.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(gh::fuzz::text(data, size));
  gh::fuzz::accepts(
      [&] {
        gh::Config cfg = gh::Config::parse(text, "fuzz.toml");
        gh::fuzz::config_look_up(cfg.root(), 0);
        cfg.finish();
      },
      {"fuzz.toml"});
  return 0;
}
