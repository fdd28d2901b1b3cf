// CSV of spheres with ids (specimen::parse_id_csv): box and timestep lines, named columns.
#include <string>

#include "fuzz_common.hpp"
#include "specimen/id_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(gh::fuzz::text(data, size));
  gh::fuzz::accepts([&] { gh::specimen::parse_id_csv(text, "fuzz.csv"); }, {"fuzz.csv"});
  return 0;
}
