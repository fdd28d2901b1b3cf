#include "analysis/snapshot.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "core/ordered_sum.hpp"
#include "io/snapshot_format.hpp"

namespace gh::analysis {

namespace {

Eigen::VectorXi integer_column(const CsvTable& t, std::string_view name) {
  const Eigen::VectorXd v = t.column(name);
  Eigen::VectorXi out(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (v(i) != std::floor(v(i)) || std::abs(v(i)) > 2e9)
      throw InputError(t.source + ":" + std::to_string(t.line_of_row[i]) + ": column '" + std::string(name) +
                       "' must be an integer");
    out(i) = static_cast<int>(v(i));
  }
  return out;
}

}  // namespace

Snapshot parse_snapshot(std::string_view text, const std::string& source) {
  const CsvTable t = parse_csv(text, source, {"id", "x", "y", "z", "r", "rotx", "roty", "rotz", "contacts"});
  Snapshot s;
  s.source = source;
  s.label = std::filesystem::path(source).stem().string();
  const auto box = io::find_box(t);
  if (!box) throw InputError(source + ": missing comment line '# box x0 y0 z0 x1 y1 z1'");
  s.box = *box;
  s.dimension = io::find_dimension(t);
  const io::RunState state = io::read_state(t);
  s.eps1 = state.eps1;
  s.step = state.step;
  s.time = state.time;
  const Eigen::Index n = t.rows.rows();
  if (n == 0) throw InputError(source + ": no spheres");
  s.id = integer_column(t, "id");
  s.contacts = integer_column(t, "contacts");
  s.radius = t.column("r");
  s.centre.resize(3, n);
  s.rotation.resize(3, n);
  s.centre.row(0) = t.column("x").transpose();
  s.centre.row(1) = t.column("y").transpose();
  s.centre.row(2) = t.column("z").transpose();
  s.rotation.row(0) = t.column("rotx").transpose();
  s.rotation.row(1) = t.column("roty").transpose();
  s.rotation.row(2) = t.column("rotz").transpose();
  if (t.find("ux") >= 0 && t.find("uy") >= 0 && t.find("uz") >= 0) {
    s.displacement.resize(3, n);
    s.displacement.row(0) = t.column("ux").transpose();
    s.displacement.row(1) = t.column("uy").transpose();
    s.displacement.row(2) = t.column("uz").transpose();
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::string where = source + ":" + std::to_string(t.line_of_row[i]) + ": ";
    if (!(s.radius(i) > 0)) throw InputError(where + "radius must be positive");
    if (s.contacts(i) < 0) throw InputError(where + "contacts must not be negative");
  }
  // A repeated sphere (a duplicated line, two spheres at one centre) would be counted twice in
  // every void ratio and average; refuse it, naming both lines.
  auto refuse_repeats = [&](auto key, const char* what) {
    std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), Eigen::Index{0});
    std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) { return key(a) < key(b); });
    for (std::size_t k = 1; k < order.size(); ++k)
      if (key(order[k]) == key(order[k - 1])) {
        const auto [a, b] = std::minmax(order[k - 1], order[k]);
        throw InputError(source + ":" + std::to_string(t.line_of_row[b]) + ": " + what + " (same as line " +
                         std::to_string(t.line_of_row[a]) + ")");
      }
  };
  refuse_repeats([&](Eigen::Index i) { return s.id(i); }, "duplicate sphere id");
  refuse_repeats([&](Eigen::Index i) { return std::tuple(s.centre(0, i), s.centre(1, i), s.centre(2, i)); },
                 "duplicate sphere centre");
  return s;
}

Snapshot read_snapshot(const std::filesystem::path& path) { return parse_snapshot(read_file(path), path.string()); }

std::vector<std::filesystem::path> list_snapshots(const std::filesystem::path& run_dir) {
  const auto dir = run_dir / "snapshots";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) throw InputError(dir.string() + ": no such folder");
  // eps_<ε1>.csv of a compression test, or u_<u/H>.csv of a passive wall test (never both).
  std::vector<std::pair<double, std::filesystem::path>> found;
  std::string prefix;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const auto name = entry.path().filename().string();
    if (!entry.is_regular_file() || entry.path().extension() != ".csv") continue;
    const std::string kind = name.rfind("eps_", 0) == 0 ? "eps_" : name.rfind("u_", 0) == 0 ? "u_" : "";
    if (kind.empty()) continue;
    if (!prefix.empty() && kind != prefix) throw InputError(dir.string() + ": both eps_*.csv and u_*.csv snapshots (two runs in one folder?)");
    prefix = kind;
    const std::string number = entry.path().stem().string().substr(kind.size());
    double eps = 0;
    if (parse_number(number, eps) != NumberParse::ok)
      throw InputError(entry.path().string() + ": snapshot name is not " + kind + "<number>.csv");
    found.emplace_back(eps, entry.path());
  }
  if (found.empty()) throw InputError(dir.string() + ": no eps_*.csv (or u_*.csv) snapshots");
  std::sort(found.begin(), found.end());
  std::vector<std::filesystem::path> paths;
  for (auto& f : found) paths.push_back(std::move(f.second));
  return paths;
}

double mass_median_diameter(const Eigen::VectorXd& radius) {
  if (radius.size() == 0) throw InputError("mass_median_diameter: no spheres");
  std::vector<Eigen::Index> order(radius.size());
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return radius(a) < radius(b); });
  const double total = ordered_sum(radius.size(), [&](Eigen::Index i) { return radius(i) * radius(i) * radius(i); });
  double cumulative = 0.0;
  for (auto i : order) {
    cumulative += std::pow(radius(i), 3);
    if (cumulative >= 0.5 * total) return 2.0 * radius(i);
  }
  return 2.0 * radius(order.back());
}

}  // namespace gh::analysis
