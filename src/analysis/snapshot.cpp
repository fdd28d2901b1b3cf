#include "analysis/snapshot.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numeric>
#include <tuple>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"

namespace gh::analysis {

namespace {

bool parse_number(std::string_view word, double& v) { return gh::parse_number(word, v) == NumberParse::ok; }

// Finds the comment starting with `keyword` and returns its words after the keyword; `where`
// becomes "file:line: " of that comment, for messages about it.
std::vector<std::string_view> comment_words(const CsvTable& t, std::string_view keyword, std::string& where) {
  for (std::size_t k = 0; k < t.comments.size(); ++k) {
    auto words = split_words(t.comments[k]);
    if (!words.empty() && words.front() == keyword) {
      where = t.source + ":" + std::to_string(t.line_of_comment[k]) + ": ";
      return {words.begin() + 1, words.end()};
    }
  }
  throw InputError(t.source + ": missing comment line '# " + std::string(keyword) + " ...'");
}

Box parse_box(const CsvTable& t) {
  std::string where;
  const auto words = comment_words(t, "box", where);
  double v[6];
  if (words.size() != 6) throw InputError(where + "'# box' needs 6 numbers x0 y0 z0 x1 y1 z1");
  for (int i = 0; i < 6; ++i)
    if (!parse_number(words[i], v[i])) throw InputError(where + "'# box': " + quote(words[i]) + " is not a number");
  Box box;
  box.lo = Vec3(v[0], v[1], v[2]);
  box.hi = Vec3(v[3], v[4], v[5]);
  if (!box.valid()) throw InputError(where + "'# box' is empty (each upper bound must exceed the lower)");
  return box;
}

// `# eps1 <value> step <n> time <t>`
void parse_state(const CsvTable& t, Snapshot& s) {
  std::string where;
  const auto words = comment_words(t, "eps1", where);
  double eps = 0, step = 0, time = 0;
  if (words.size() != 5 || words[1] != "step" || words[3] != "time" || !parse_number(words[0], eps) ||
      !parse_number(words[2], step) || !parse_number(words[4], time) || step != std::floor(step) ||
      !(step >= 0 && step <= 9e15))  // a step count; beyond 2^53 it would not convert to long exactly
    throw InputError(where + "malformed '# eps1 <value> step <n> time <t>' line");
  s.eps1 = eps;
  s.step = static_cast<long>(step);
  s.time = time;
}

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
  s.box = parse_box(t);
  parse_state(t, s);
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
  std::vector<std::pair<double, std::filesystem::path>> found;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const auto name = entry.path().filename().string();
    if (!entry.is_regular_file() || entry.path().extension() != ".csv" || name.rfind("eps_", 0) != 0) continue;
    const std::string number = entry.path().stem().string().substr(4);
    double eps = 0;
    if (!parse_number(number, eps)) throw InputError(entry.path().string() + ": snapshot name is not eps_<number>.csv");
    found.emplace_back(eps, entry.path());
  }
  if (found.empty()) throw InputError(dir.string() + ": no eps_*.csv snapshots");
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
  const double total = radius.array().cube().sum();
  double cumulative = 0.0;
  for (auto i : order) {
    cumulative += std::pow(radius(i), 3);
    if (cumulative >= 0.5 * total) return 2.0 * radius(i);
  }
  return 2.0 * radius(order.back());
}

}  // namespace gh::analysis
