#include "hhd/input.hpp"

#include <cmath>

#include <algorithm>
#include <array>
#include <numeric>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "io/snapshot_format.hpp"

namespace gh::hhd {

Input parse_input(std::string_view text, const std::string& source, int dim, bool need_radii, IncrementChoice increment,
                  std::int64_t* increment_steps) {
  if (dim != 2 && dim != 3) throw InputError(source + ": dimension must be 2 or 3, not " + std::to_string(dim));
  if (increment.steps < 0 || increment.until < 0 || (increment.until > 0 && increment.until >= increment.steps))
    throw InputError("--increment K[:J] needs K > J > 0 (or K > 0 alone)");
  const auto disp = io::increment_columns(increment.steps), until = io::increment_columns(increment.until);
  std::vector<std::string> required = {"x", "y"};
  if (dim == 3) required.push_back("z");
  for (int a = 0; a < dim; ++a) required.push_back(disp[a]);
  for (int a = 0; increment.until > 0 && a < dim; ++a) required.push_back(until[a]);
  const CsvTable t = parse_csv(text, source, required);
  const Eigen::Index n = t.rows.rows();
  if (n == 0) throw InputError(source + ": no data rows");
  auto line = [&](Eigen::Index i) { return std::to_string(t.line_of_row[static_cast<std::size_t>(i)]); };
  Input in;
  const char* pos[3] = {"x", "y", "z"};
  in.points.resize(dim, n);
  in.displacement.resize(dim, n);
  for (int a = 0; a < dim; ++a) {
    in.points.row(a) = t.column(pos[a]).transpose();
    in.displacement.row(a) = t.column(disp[a]).transpose();
    if (increment.until > 0) in.displacement.row(a) -= t.column(until[a]).transpose();
  }
  if (increment_steps) {
    // The actual steps of the window (`# increments` line; 0 if not given).
    *increment_steps = io::increment_steps(t, increment.steps);
    if (increment.until > 0 && *increment_steps > 0) *increment_steps -= io::increment_steps(t, increment.until);
  }
  if (need_radii && t.find("r") < 0) throw InputError(source + ": --mesh regular needs a column 'r' (radius)");
  if (t.find("r") >= 0) {  // read when present: --field local takes its default σ = 5·d50 from the radii
    in.radii = t.column("r");
    for (Eigen::Index i = 0; i < n; ++i)
      if (!(in.radii(i) > 0)) throw InputError(source + ":" + line(i) + ": radius must be positive");
  }
  // Exact duplicates, named by line here; the mesh refuses near duplicates too, by node index.
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  auto key = [&](Eigen::Index i) {
    std::array<double, 3> k{in.points(0, i), in.points(1, i), dim == 3 ? in.points(2, i) : 0.0};
    return k;
  };
  std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) { return key(a) < key(b); });
  for (std::size_t k = 1; k < order.size(); ++k)
    if (key(order[k]) == key(order[k - 1]))
      throw InputError(source + ":" + line(std::max(order[k], order[k - 1])) + ": duplicate point (same as line " +
                       line(std::min(order[k], order[k - 1])) + ")");
  return in;
}

Input read_input(const std::filesystem::path& path, int dim, bool need_radii, IncrementChoice increment,
                 std::int64_t* increment_steps) {
  return parse_input(read_file(path), path.string(), dim, need_radii, increment, increment_steps);
}

}  // namespace gh::hhd
