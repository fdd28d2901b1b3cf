// The reader of extrema.csv (io::parse_extrema_csv; `vortices --compare` and `grainhodge analyze`
// read the vortex stage's files with it).
#include "fuzz_common.hpp"
#include "io/vortex_tables.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto text = gh::fuzz::text(data, size);
  (void)gh::fuzz::accepts([&] { gh::io::parse_extrema_csv(text, "extrema.csv"); }, {"extrema.csv"});
  return 0;
}
