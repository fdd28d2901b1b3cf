// The strict numeric CSV reader (core/csv). Besides the contract, a table it accepts must come
// back unchanged through the writer: what we write we must read, exactly.
#include "core/csv.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  gh::CsvTable t;
  if (!gh::fuzz::accepts([&] { t = gh::parse_csv(gh::fuzz::text(data, size), "fuzz.csv"); }, {"fuzz.csv"})) return 0;
  gh::fuzz::accepts([&] { gh::parse_csv(gh::fuzz::text(data, size), "fuzz.csv", {"x", "r"}); }, {"fuzz.csv"});
  gh::CsvWriter w(t.columns);
  for (Eigen::Index i = 0; i < t.rows.rows(); ++i) {
    const Eigen::VectorXd row = t.rows.row(i).transpose();
    w.row(row.data(), static_cast<std::size_t>(row.size()));
  }
  gh::CsvTable back;
  if (!gh::fuzz::accepts([&] { back = gh::parse_csv(w.text(), "rewritten.csv"); }, {"rewritten.csv"}))
    gh::fuzz::bug("the writer's text does not read back", w.text().c_str());
  if (back.columns != t.columns || back.rows.rows() != t.rows.rows() || back.rows.cols() != t.rows.cols() || back.rows != t.rows) gh::fuzz::bug("round trip changed the table", w.text().c_str());
  return 0;
}
