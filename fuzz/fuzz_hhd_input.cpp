// The input reader of `grainhodge hhd` (hhd::parse_input). The first byte picks the mode: bit 0
// set = 3D (else 2D), bit 1 set = radii required (regular mesh); so '0' '1' '2' '3' in the corpus.
#include "fuzz_common.hpp"
#include "hhd/input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const int dim = (data[0] & 1) ? 3 : 2;
  const bool radii = (data[0] & 2) != 0;
  gh::fuzz::accepts([&] { gh::hhd::parse_input(gh::fuzz::text(data + 1, size - 1), "nodes.csv", dim, radii); }, {"nodes.csv"});
  return 0;
}
