#include "specimen/lammps_dump.hpp"

#include <charconv>
#include <cmath>
#include <sstream>
#include <unordered_set>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"

namespace gh::specimen {

namespace {

// Lines of the text with their numbers, read one at a time.
class Lines {
 public:
  Lines(std::string_view text, const std::string& source) : text_(text), source_(source) {}
  bool next(std::string_view& line) {
    while (pos_ < text_.size()) {
      const std::size_t end = std::min(text_.find('\n', pos_), text_.size());
      line = text_.substr(pos_, end - pos_);
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      pos_ = end + 1;
      ++number_;
      if (line.find_first_not_of(" \t") != std::string_view::npos) return true;
    }
    return false;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(source_ + ":" + std::to_string(number_) + ": " + what);
  }
  std::size_t remaining() const { return pos_ < text_.size() ? text_.size() - pos_ : 0; }
  std::string_view required(const char* what) {
    std::string_view line;
    if (!next(line)) fail(std::string("the file ends where ") + what + " should follow (truncated?)");
    return line;
  }

 private:
  std::string_view text_;
  const std::string& source_;
  std::size_t pos_ = 0;
  long number_ = 0;
};

double number(std::string_view w, const Lines& lines, const char* what) {
  double v = 0;
  if (const NumberParse why = parse_number(w, v); why != NumberParse::ok) lines.fail(std::string(what) + " " + number_problem(w, why));
  return v;
}

std::int64_t integer(std::string_view w, const Lines& lines, const char* what) {
  std::int64_t v = 0;
  const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
  if (ec != std::errc() || end != w.data() + w.size()) lines.fail(std::string(what) + " " + quote(w) + " is not an integer");
  return v;
}

int column(const std::vector<std::string_view>& names, std::string_view name) {
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k] == name) return static_cast<int>(k);
  return -1;
}

}  // namespace

std::vector<DumpFrame> parse_lammps_dump(std::string_view text, const std::string& source) {
  std::vector<DumpFrame> frames;
  Lines lines(text, source);
  std::string_view line;
  while (lines.next(line)) {
    if (line.rfind("ITEM: TIMESTEP", 0) != 0) lines.fail("expected 'ITEM: TIMESTEP', found " + quote(line));
    DumpFrame f;
    f.timestep = integer(split_words(lines.required("the timestep")).at(0), lines, "timestep");
    if (lines.required("ITEM: NUMBER OF ATOMS").rfind("ITEM: NUMBER OF ATOMS", 0) != 0) lines.fail("expected 'ITEM: NUMBER OF ATOMS'");
    const std::int64_t count = integer(split_words(lines.required("the number of atoms")).at(0), lines, "number of atoms");
    if (count < 1 || count > 1'000'000'000) lines.fail("number of atoms " + std::to_string(count) + " is not in [1, 10^9]");
    const std::string_view bounds = lines.required("ITEM: BOX BOUNDS");
    if (bounds.rfind("ITEM: BOX BOUNDS", 0) != 0) lines.fail("expected 'ITEM: BOX BOUNDS'");
    f.boundary = std::string(bounds.substr(std::min<std::size_t>(bounds.size(), 17)));
    const bool triclinic = f.boundary.find("xy") != std::string::npos;
    for (int a = 0; a < 3; ++a) {
      const auto w = split_words(lines.required("a box bounds line"));
      if (w.size() < (triclinic ? 3u : 2u)) lines.fail("a box bounds line needs " + std::string(triclinic ? "3" : "2") + " numbers");
      f.box.lo[a] = number(w[0], lines, "box bound");
      f.box.hi[a] = number(w[1], lines, "box bound");
      if (triclinic && number(w[2], lines, "tilt factor") != 0.0)
        lines.fail("a triclinic box with a tilt factor is not supported (only orthogonal boxes)");
      if (!(f.box.hi[a] > f.box.lo[a])) lines.fail("an empty box (upper bound not above the lower)");
    }
    const std::string_view atoms = lines.required("ITEM: ATOMS");
    if (atoms.rfind("ITEM: ATOMS", 0) != 0) lines.fail("expected 'ITEM: ATOMS id x y z radius ...'");
    const auto names = split_words(atoms.substr(11));
    const int c_id = column(names, "id");
    int c_x = column(names, "x"), c_y = column(names, "y"), c_z = column(names, "z");
    if (c_x < 0 && c_y < 0 && c_z < 0) c_x = column(names, "xu"), c_y = column(names, "yu"), c_z = column(names, "zu");
    if (column(names, "xs") >= 0 && c_x < 0) lines.fail("scaled coordinates (xs ys zs) are not supported: dump x y z or xu yu zu");
    const int c_r = column(names, "radius"), c_d = column(names, "diameter");
    if (c_id < 0 || c_x < 0 || c_y < 0 || c_z < 0 || (c_r < 0 && c_d < 0))
      lines.fail("ITEM: ATOMS needs the columns id, x y z (or xu yu zu) and radius (or diameter)");
    const int c_v[3] = {column(names, "vx"), column(names, "vy"), column(names, "vz")};
    const int c_w[3] = {column(names, "omegax"), column(names, "omegay"), column(names, "omegaz")};
    f.has_velocity = c_v[0] >= 0 && c_v[1] >= 0 && c_v[2] >= 0;
    f.has_angular_velocity = c_w[0] >= 0 && c_w[1] >= 0 && c_w[2] >= 0;
    // Every atom line has at least 2 bytes per column: a count the rest of the file cannot hold is
    // refused before the arrays are allocated (a corrupt count would ask for gigabytes).
    if (static_cast<double>(count) * 2.0 * static_cast<double>(names.size()) > static_cast<double>(lines.remaining()))
      lines.fail("NUMBER OF ATOMS " + std::to_string(count) + " is more than the rest of the file holds (truncated?)");
    const auto n = static_cast<Eigen::Index>(count);
    f.id.resize(static_cast<std::size_t>(n));
    f.position.resize(3, n);
    f.radius.resize(n);
    if (f.has_velocity) f.velocity.resize(3, n);
    if (f.has_angular_velocity) f.angular_velocity.resize(3, n);
    std::unordered_set<std::int64_t> seen;
    for (Eigen::Index i = 0; i < n; ++i) {
      const std::string_view row = lines.required("an atom line");
      if (row.rfind("ITEM:", 0) == 0)
        lines.fail("frame of timestep " + std::to_string(f.timestep) + " has " + std::to_string(i) + " atom lines, not " +
                   std::to_string(count) + " (truncated)");
      const auto w = split_words(row);
      if (w.size() != names.size())
        lines.fail(std::to_string(w.size()) + " values, the ATOMS header names " + std::to_string(names.size()));
      f.id[static_cast<std::size_t>(i)] = integer(w[static_cast<std::size_t>(c_id)], lines, "id");
      if (!seen.insert(f.id[static_cast<std::size_t>(i)]).second)
        lines.fail("id " + std::to_string(f.id[static_cast<std::size_t>(i)]) + " appears twice in the frame");
      const int c_xyz[3] = {c_x, c_y, c_z};
      for (int a = 0; a < 3; ++a) f.position(a, i) = number(w[static_cast<std::size_t>(c_xyz[a])], lines, "position");
      f.radius[i] = c_r >= 0 ? number(w[static_cast<std::size_t>(c_r)], lines, "radius")
                             : 0.5 * number(w[static_cast<std::size_t>(c_d)], lines, "diameter");
      if (!(f.radius[i] > 0)) lines.fail("radius must be positive");
      for (int a = 0; a < 3; ++a) {
        if (f.has_velocity) f.velocity(a, i) = number(w[static_cast<std::size_t>(c_v[a])], lines, "velocity");
        if (f.has_angular_velocity) f.angular_velocity(a, i) = number(w[static_cast<std::size_t>(c_w[a])], lines, "angular velocity");
      }
    }
    frames.push_back(std::move(f));
  }
  if (frames.empty()) throw InputError(source + ": no frame (an empty file, or not a LAMMPS text dump)");
  return frames;
}

std::vector<DumpFrame> read_lammps_dump(const std::filesystem::path& path) { return parse_lammps_dump(read_file(path), path.string()); }

}  // namespace gh::specimen
