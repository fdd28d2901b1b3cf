#include "specimen/id_csv.hpp"

#include <cmath>
#include <limits>
#include <unordered_map>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "io/snapshot_format.hpp"
#include "specimen/packing.hpp"

namespace gh::specimen {

DumpFrame parse_id_csv(std::string_view text, const std::string& source) {
  const CsvTable t = parse_csv(text, source, {"id", "x", "y", "z"});
  const bool has_r = t.find("r") >= 0, has_d = t.find("diameter") >= 0;
  if (has_r == has_d)
    throw InputError(source + ": " + (has_r ? "both columns 'r' and 'diameter': give one" : "missing column 'r' (radius) or 'diameter'"));
  const auto n = static_cast<Eigen::Index>(t.rows.rows());
  if (n == 0) throw InputError(source + ": no sphere");
  auto where = [&](Eigen::Index i) { return source + ":" + std::to_string(t.line_of_row[static_cast<std::size_t>(i)]) + ": "; };
  DumpFrame f;
  const Eigen::VectorXd id = t.column("id");
  f.radius = has_r ? t.column("r") : Eigen::VectorXd(0.5 * t.column("diameter"));
  f.position.resize(3, n);
  f.position.row(0) = t.column("x").transpose();
  f.position.row(1) = t.column("y").transpose();
  f.position.row(2) = t.column("z").transpose();
  std::unordered_map<std::int64_t, Eigen::Index> seen;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (id(i) != std::floor(id(i)) || std::abs(id(i)) > 9e15) throw InputError(where(i) + "id " + format_number(id(i)) + " is not an integer");
    const auto key = static_cast<std::int64_t>(id(i));
    if (const auto [it, fresh] = seen.emplace(key, i); !fresh)
      throw InputError(where(i) + "id " + std::to_string(key) + " appears twice (also line " +
                       std::to_string(t.line_of_row[static_cast<std::size_t>(it->second)]) + ")");
    f.id.push_back(key);
    if (!(f.radius(i) > 0)) throw InputError(where(i) + "radius must be positive");
  }
  auto vectors = [&](const char* a, const char* b, const char* c, Vec3Array& out) {
    const int found = (t.find(a) >= 0) + (t.find(b) >= 0) + (t.find(c) >= 0);
    if (found == 0) return false;
    if (found != 3) throw InputError(source + ": columns " + a + ", " + b + ", " + c + " come together");
    out.resize(3, n);
    out.row(0) = t.column(a).transpose();
    out.row(1) = t.column(b).transpose();
    out.row(2) = t.column(c).transpose();
    return true;
  };
  f.has_velocity = vectors("vx", "vy", "vz", f.velocity);
  f.has_angular_velocity = vectors("wx", "wy", "wz", f.angular_velocity);
  if (const auto box = io::find_box(t)) {
    f.box = *box;
    f.boundary = "the file's box";
  } else {
    f.box = bounding_box(f.position, f.radius);
    f.boundary = "bounding box of the spheres";
  }
  for (std::size_t k = 0; k < t.comments.size(); ++k) {
    const auto w = split_words(t.comments[k]);
    if (w.empty() || w[0] != "timestep") continue;
    double step = 0;
    if (w.size() != 2 || parse_number(w[1], step) != NumberParse::ok || step != std::floor(step) || !(std::abs(step) <= 9e15))
      throw InputError(source + ":" + std::to_string(t.line_of_comment[k]) + ": malformed '# timestep N' line");
    f.timestep = static_cast<std::int64_t>(step);
  }
  return f;
}

DumpFrame read_id_csv(const std::filesystem::path& path) { return parse_id_csv(read_file(path), path.string()); }

}  // namespace gh::specimen
