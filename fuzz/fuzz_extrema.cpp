// Both readers of extrema.csv (vortices::parse_extrema_csv, analysis::parse_extrema). They must
// agree: the analysis reader is the looser one (any column order, extra columns), so a file the
// vortex stage accepts must read the same there.
#include "analysis/vortex_extrema.hpp"
#include "fuzz_common.hpp"
#include "vortices/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto text = gh::fuzz::text(data, size);
  std::vector<gh::vortices::ExtremumRecord> strict;
  std::vector<gh::analysis::VortexExtremum> loose;
  const bool a = gh::fuzz::accepts([&] { strict = gh::vortices::parse_extrema_csv(text, "extrema.csv"); }, {"extrema.csv"});
  const bool b = gh::fuzz::accepts([&] { loose = gh::analysis::parse_extrema(text, "extrema.csv"); }, {"extrema.csv"});
  if (!a) return 0;
  if (!b || loose.size() != strict.size()) gh::fuzz::bug("the readers disagree", "vortices accepts, analysis not");
  for (std::size_t i = 0; i < strict.size(); ++i) {
    const auto& s = strict[i];
    const auto& l = loose[i];
    const bool right = s.extremum.kind == gh::vortices::Handedness::right;
    if (s.section_z != l.section_z || s.extremum.x != l.x || s.extremum.y != l.y || s.extremum.value != l.value ||
        s.extremum.persistence != l.persistence || right != (l.kind == gh::analysis::Handedness::right))
      gh::fuzz::bug("the readers disagree", "different values");
  }
  return 0;
}
