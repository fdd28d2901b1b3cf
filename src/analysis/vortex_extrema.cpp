#include "analysis/vortex_extrema.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"

namespace gh::analysis {

std::vector<VortexExtremum> parse_extrema(std::string_view text, const std::string& source) {
  static const std::array<std::string_view, 6> names = {"section_z", "x", "y", "value", "kind", "persistence"};
  std::array<std::size_t, 6> col{};
  std::size_t ncols = 0;
  bool have_header = false;
  std::vector<VortexExtremum> out;
  std::size_t pos = 0;
  long line_no = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = trim_line(text.substr(pos, end - pos));  // as parse_csv
    pos = end + 1;
    ++line_no;
    if (line.empty() || line.front() == '#') continue;
    const std::string where = source + ":" + std::to_string(line_no) + ": ";
    // Rows are counted before splitting: a corrupt line can hold millions of fields.
    if (const auto n = static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1; have_header && n != ncols)
      throw InputError(where + "row has " + std::to_string(n) + " fields, header has " + std::to_string(ncols));
    const auto fields = split_fields(line);
    if (!have_header) {
      for (std::size_t k = 0; k < names.size(); ++k) {
        std::size_t c = 0;
        while (c < fields.size() && fields[c] != names[k]) ++c;
        if (c == fields.size()) throw InputError(where + "missing column '" + std::string(names[k]) + "'");
        col[k] = c;
      }
      ncols = fields.size();
      have_header = true;
      continue;
    }
    if (fields.size() != ncols)
      throw InputError(where + "row has " + std::to_string(fields.size()) + " fields, header has " + std::to_string(ncols));
    double v[6] = {};
    for (std::size_t k = 0; k < names.size(); ++k) {
      if (k == 4) continue;  // kind is text
      const std::string_view f = fields[col[k]];
      if (const NumberParse why = parse_number(f, v[k]); why != NumberParse::ok)
        throw InputError(where + "column '" + std::string(names[k]) + "': " + number_problem(f, why));
    }
    VortexExtremum x{v[0], v[1], v[2], v[3], Handedness::right, v[5]};
    const std::string_view kind = fields[col[4]];
    if (kind == "right") x.kind = Handedness::right;
    else if (kind == "left") x.kind = Handedness::left;
    else throw InputError(where + "column 'kind': " + quote(kind) + " is neither 'right' nor 'left'");
    out.push_back(x);
  }
  if (!have_header) throw InputError(source + ": empty file (no header line)");
  return out;
}

std::vector<VortexExtremum> read_extrema(const std::filesystem::path& path) {
  return parse_extrema(read_file(path), path.string());
}

}  // namespace gh::analysis
