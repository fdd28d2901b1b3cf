// DEM snapshots as the analysis reads them (analysis::parse_snapshot).
#include "analysis/snapshot.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  gh::fuzz::accepts([&] { gh::analysis::parse_snapshot(gh::fuzz::text(data, size), "eps_0.0100.csv"); }, {"eps_0.0100.csv"});
  return 0;
}
