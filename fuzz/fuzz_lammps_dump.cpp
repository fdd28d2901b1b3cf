// LAMMPS/LIGGGHTS text dumps (specimen::parse_lammps_dump): frames of `dump custom` output.
#include <string>

#include "fuzz_common.hpp"
#include "specimen/lammps_dump.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(gh::fuzz::text(data, size));
  gh::fuzz::accepts([&] { gh::specimen::parse_lammps_dump(text, "fuzz.dump"); }, {"fuzz.dump"});
  return 0;
}
