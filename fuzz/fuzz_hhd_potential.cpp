// The vortex stage's reader of the HHD output (io::parse_hhd_potential). The input is
// nodes.csv, a NUL byte, cells.csv (no NUL: both halves get the same bytes).
#include <algorithm>

#include "fuzz_common.hpp"
#include "io/hhd_tables.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto all = gh::fuzz::text(data, size);
  const std::size_t cut = all.find('\0');
  const auto nodes = all.substr(0, cut);
  const auto cells = cut == std::string_view::npos ? all : all.substr(cut + 1);
  gh::fuzz::accepts([&] { gh::io::parse_hhd_potential(nodes, "nodes.csv", cells, "cells.csv"); }, {"nodes.csv", "cells.csv"});
  return 0;
}
