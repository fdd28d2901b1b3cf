#include "analysis/snapshot.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numeric>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"

namespace gh::analysis {

namespace {

std::vector<std::string_view> split_words(std::string_view s) {
  std::vector<std::string_view> words;
  std::size_t p = 0;
  while (p < s.size()) {
    while (p < s.size() && (s[p] == ' ' || s[p] == '\t')) ++p;
    std::size_t q = p;
    while (q < s.size() && s[q] != ' ' && s[q] != '\t') ++q;
    if (q > p) words.push_back(s.substr(p, q - p));
    p = q;
  }
  return words;
}

bool parse_number(std::string_view word, double& v) {
  const char* b = word.data();
  const char* e = word.data() + word.size();
  if (b != e && *b == '+') ++b;
  auto [ptr, ec] = std::from_chars(b, e, v);
  return ec == std::errc() && ptr == e && std::isfinite(v);
}

// Finds the comment starting with `keyword` and returns its words after the keyword.
std::vector<std::string_view> comment_words(const CsvTable& t, std::string_view keyword) {
  for (const auto& c : t.comments) {
    auto words = split_words(c);
    if (!words.empty() && words.front() == keyword) return {words.begin() + 1, words.end()};
  }
  throw InputError(t.source + ": missing comment line '# " + std::string(keyword) + " ...'");
}

Box parse_box(const CsvTable& t) {
  const auto words = comment_words(t, "box");
  double v[6];
  if (words.size() != 6) throw InputError(t.source + ": '# box' needs 6 numbers x0 y0 z0 x1 y1 z1");
  for (int i = 0; i < 6; ++i)
    if (!parse_number(words[i], v[i])) throw InputError(t.source + ": '# box': '" + std::string(words[i]) + "' is not a number");
  Box box;
  box.lo = Vec3(v[0], v[1], v[2]);
  box.hi = Vec3(v[3], v[4], v[5]);
  if (!box.valid()) throw InputError(t.source + ": '# box' is empty (each upper bound must exceed the lower)");
  return box;
}

// `# eps1 <value> step <n> time <t>`
void parse_state(const CsvTable& t, Snapshot& s) {
  const auto words = comment_words(t, "eps1");
  double eps = 0, step = 0, time = 0;
  if (words.size() != 5 || words[1] != "step" || words[3] != "time" || !parse_number(words[0], eps) ||
      !parse_number(words[2], step) || !parse_number(words[4], time) || step != std::floor(step))
    throw InputError(t.source + ": malformed '# eps1 <value> step <n> time <t>' line");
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
