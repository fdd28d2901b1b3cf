#include "io/vortex_tables.hpp"

#include <algorithm>
#include <cmath>

#include "core/csv.hpp"
#include "core/error.hpp"

namespace gh::io {

namespace {

// Calls row(where, fields) for every data line of a table whose header is one of `headers` (the
// header's index in `header_index`); comment lines '#' and blank lines are skipped, every row must
// have as many fields as its header. `where` is "source:line: " for messages.
template <class Row>
void for_each_row(std::string_view text, const std::string& source,
                  const std::vector<std::vector<std::string_view>>& headers, const std::string& header_problem,
                  std::size_t& header_index, Row row) {
  std::size_t columns = 0;  // once the header is read
  long line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = trim_line(text.substr(pos, end - pos));  // as parse_csv
    pos = end + 1;
    ++line_no;
    if (line.empty() || line.front() == '#') continue;
    const std::string where = source + ":" + std::to_string(line_no) + ": ";
    // Counted before splitting: a corrupt line can hold millions of fields.
    const auto fields_in_line = static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1;
    if (columns == 0) {
      const auto match = std::find_if(headers.begin(), headers.end(), [&](const auto& h) {
        return h.size() == fields_in_line && split_fields(line) == h;
      });
      if (match == headers.end()) throw InputError(where + header_problem);
      header_index = static_cast<std::size_t>(match - headers.begin());
      columns = fields_in_line;
      continue;
    }
    if (fields_in_line != columns)
      throw InputError(where + "row has " + std::to_string(fields_in_line) + " fields, header has " + std::to_string(columns));
    row(where, split_fields(line));
  }
  if (columns == 0) throw InputError(source + ": empty file (no header line)");
}

double number_field(const std::string& where, std::string_view column, std::string_view field) {
  double v = 0;
  if (const NumberParse why = parse_number(field, v); why != NumberParse::ok)
    throw InputError(where + "column '" + std::string(column) + "': " + number_problem(field, why));
  return v;
}

Handedness kind_field(const std::string& where, std::string_view field) {
  try {
    return parse_handedness(field);
  } catch (const InputError& e) {
    throw InputError(where + e.what());
  }
}

void append_row(std::string& s, std::initializer_list<double> values) {
  bool first = true;
  for (const double v : values) {
    if (!first) s += ',';
    first = false;
    append_number(s, v);
  }
}

}  // namespace

std::string_view handedness_name(Handedness h) { return h == Handedness::right ? "right" : "left"; }

Handedness parse_handedness(std::string_view text) {
  if (text == "right") return Handedness::right;
  if (text == "left") return Handedness::left;
  throw InputError("vortex kind must be 'right' or 'left', not " + quote(text));
}

std::string extrema_csv(const std::vector<ExtremumRow>& rows) {
  std::string s = "section_z,x,y,value,kind,persistence,diameter,circulation\n";
  for (const ExtremumRow& e : rows) {
    append_row(s, {e.section_z, e.x, e.y, e.value});
    s += ',';
    s += handedness_name(e.kind);
    s += ',';
    append_number(s, e.persistence);
    for (const double v : {e.diameter, e.circulation}) {
      s += ',';
      if (std::isfinite(v)) append_number(s, v);
      else s += "nan";
    }
    s += '\n';
  }
  return s;
}

std::vector<ExtremumRow> parse_extrema_csv(std::string_view text, const std::string& source) {
  static const std::vector<std::vector<std::string_view>> headers = {
      {"section_z", "x", "y", "value", "kind", "persistence", "diameter", "circulation"},
      {"section_z", "x", "y", "value", "kind", "persistence"}};  // before the sizes were measured
  const auto& names = headers.front();
  std::vector<ExtremumRow> rows;
  std::size_t header = 0;
  for_each_row(text, source, headers, "header must be 'section_z,x,y,value,kind,persistence,diameter,circulation'", header,
               [&](const std::string& where, const std::vector<std::string_view>& f) {
                 double v[8] = {0, 0, 0, 0, 0, 0, std::numeric_limits<double>::quiet_NaN(),
                                std::numeric_limits<double>::quiet_NaN()};
                 for (std::size_t c = 0; c < f.size(); ++c) {
                   if (c == 4 || (c >= 6 && f[c] == "nan")) continue;  // the kind; a size not resolved
                   v[c] = number_field(where, names[c], f[c]);
                 }
                 rows.push_back({v[0], v[1], v[2], v[3], kind_field(where, f[4]), v[5], v[6], v[7]});
               });
  return rows;
}

std::string lines_csv(const std::vector<VortexLine>& lines) {
  std::string s = "line_id,kind,x,y,z\n";
  for (std::size_t id = 0; id < lines.size(); ++id)
    for (const Eigen::Vector3d& p : lines[id].points) {
      s += std::to_string(id);
      s += ',';
      s += handedness_name(lines[id].kind);
      s += ',';
      append_row(s, {p.x(), p.y(), p.z()});
      s += '\n';
    }
  return s;
}

std::vector<VortexLine> parse_lines_csv(std::string_view text, const std::string& source) {
  static const std::vector<std::vector<std::string_view>> headers = {{"line_id", "kind", "x", "y", "z"}};
  std::vector<VortexLine> lines;
  std::size_t header = 0;
  for_each_row(text, source, headers, "header must be 'line_id,kind,x,y,z'", header,
               [&](const std::string& where, const std::vector<std::string_view>& f) {
                 const double id = number_field(where, "line_id", f[0]);
                 const auto next = static_cast<double>(lines.size());
                 const Handedness kind = kind_field(where, f[1]);
                 const Eigen::Vector3d p(number_field(where, "x", f[2]), number_field(where, "y", f[3]),
                                         number_field(where, "z", f[4]));
                 if (id == next) {
                   lines.push_back({kind, {}});
                 } else if (lines.empty() || id != next - 1) {
                   throw InputError(where + "line_id " + std::string(f[0]) + ": expected " +
                                    (lines.empty() ? "0" : std::to_string(lines.size() - 1) + " or " + std::to_string(lines.size())) +
                                    " (a line's points in one run of rows, ids counting from 0)");
                 } else if (lines.back().kind != kind) {
                   throw InputError(where + "line " + std::string(f[0]) + " changes its kind");
                 } else if (!(p.z() > lines.back().points.back().z())) {
                   throw InputError(where + "line " + std::string(f[0]) + ": z does not increase along the line");
                 }
                 lines.back().points.push_back(p);
               });
  return lines;
}

}  // namespace gh::io
