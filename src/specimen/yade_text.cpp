#include "specimen/yade_text.hpp"

#include <unordered_set>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "specimen/packing.hpp"

namespace gh::specimen {

DumpFrame parse_yade_text(std::string_view text, const std::string& source) {
  std::string format = "x_y_z_r";
  bool with_id = false, have_format = false;
  std::vector<std::int64_t> ids;
  std::vector<double> values;  // x, y, z, r per sphere
  std::unordered_set<std::int64_t> seen;
  long line_no = 0;
  std::size_t pos = 0;
  auto fail = [&](const std::string& what) { throw InputError(source + ":" + std::to_string(line_no) + ": " + what); };
  while (pos < text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    const std::string_view line = trim_line(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (line.empty()) continue;
    const auto w = split_words(line);
    // YADE's export always starts with its format line: a file without one is not an export.
    if (!have_format && !(w.size() >= 2 && w[0] == "#format"))
      fail("expected YADE's '#format x_y_z_r' line first (yade.export.text writes it)");
    if (line[0] == '#') {
      if (w.size() >= 2 && w[0] == "#format") {
        format = std::string(w[1]);
        if (format != "x_y_z_r" && format != "x_y_z_r_matId" && format != "x_y_z_r_attrs" && format != "id_x_y_z_r_matId")
          fail("unknown YADE text format " + quote(format) + " (x_y_z_r, x_y_z_r_matId, x_y_z_r_attrs or id_x_y_z_r_matId)");
        with_id = format == "id_x_y_z_r_matId";
        have_format = true;
      }
      continue;
    }
    const std::size_t first = with_id ? 1 : 0;
    // Each format's column count (x_y_z_r_attrs: 4 and whatever attributes were exported).
    const std::size_t columns = format == "x_y_z_r" ? 4 : format == "x_y_z_r_matId" ? 5 : format == "id_x_y_z_r_matId" ? 6 : 0;
    if (columns ? w.size() != columns : w.size() < 4)
      fail(std::to_string(w.size()) + " values; format " + format + " has " + (columns ? std::to_string(columns) : std::string("at least 4")));
    if (with_id) {
      double id = 0;
      if (parse_number(w[0], id) != NumberParse::ok || id != static_cast<double>(static_cast<std::int64_t>(id)))
        fail("id " + quote(w[0]) + " is not an integer");
      if (!seen.insert(static_cast<std::int64_t>(id)).second) fail("id " + quote(w[0]) + " appears twice");
      ids.push_back(static_cast<std::int64_t>(id));
    } else {
      ids.push_back(static_cast<std::int64_t>(ids.size()));
    }
    for (std::size_t k = 0; k < 4; ++k) {
      double v = 0;
      if (const NumberParse why = parse_number(w[first + k], v); why != NumberParse::ok) fail(number_problem(w[first + k], why));
      values.push_back(v);
    }
    if (!(values.back() > 0)) fail("radius must be positive");
  }
  if (ids.empty()) throw InputError(source + ": no sphere (an empty file, or not a YADE text export)");
  DumpFrame f;
  const auto n = static_cast<Eigen::Index>(ids.size());
  f.id = std::move(ids);
  f.position.resize(3, n);
  f.radius.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double* v = &values[static_cast<std::size_t>(4 * i)];
    f.position.col(i) = Vec3(v[0], v[1], v[2]);
    f.radius[i] = v[3];
  }
  f.box = bounding_box(f.position, f.radius);
  f.boundary = "bounding box of the spheres";
  return f;
}

DumpFrame read_yade_text(const std::filesystem::path& path) { return parse_yade_text(read_file(path), path.string()); }

}  // namespace gh::specimen
