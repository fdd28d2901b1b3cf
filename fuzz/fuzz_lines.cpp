// The reader of lines.csv (io::parse_lines_csv), the vortex stage's 3D vortex lines.
#include "fuzz_common.hpp"
#include "io/vortex_tables.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto text = gh::fuzz::text(data, size);
  (void)gh::fuzz::accepts([&] { gh::io::parse_lines_csv(text, "lines.csv"); }, {"lines.csv"});
  return 0;
}
