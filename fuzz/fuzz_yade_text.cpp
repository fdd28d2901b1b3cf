// YADE text exports (specimen::parse_yade_text): #format line, comments, x y z r per sphere.
#include <string>

#include "fuzz_common.hpp"
#include "specimen/yade_text.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(gh::fuzz::text(data, size));
  gh::fuzz::accepts([&] { gh::specimen::parse_yade_text(text, "fuzz.txt"); }, {"fuzz.txt"});
  return 0;
}
