// The reader of extrema.csv (vortices::parse_extrema_csv; `grainhodge analyze` reads the vortex
// stage's files with it too).
#include "fuzz_common.hpp"
#include "vortices/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto text = gh::fuzz::text(data, size);
  (void)gh::fuzz::accepts([&] { gh::vortices::parse_extrema_csv(text, "extrema.csv"); }, {"extrema.csv"});
  return 0;
}
