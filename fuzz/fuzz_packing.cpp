// Packing files (specimen::parse_packing): x,y,z,r with an optional `# box` comment line.
#include <string>

#include "fuzz_common.hpp"
#include "specimen/packing.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(gh::fuzz::text(data, size));
  gh::fuzz::accepts([&] { gh::specimen::parse_packing(text, "fuzz.csv"); }, {"fuzz.csv"});
  return 0;
}
