#include "core/csv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace gh {

namespace {

[[noreturn]] void fail(const std::string& source, long line, const std::string& what) {
  throw InputError(source + ":" + std::to_string(line) + ": " + what);
}

// A header of numbers is a first data row: say so, rather than only "missing column" or
// "duplicate column '0.5'".
std::string header_hint(const std::vector<std::string>& columns) {
  double v = 0;
  const bool numeric =
      std::all_of(columns.begin(), columns.end(), [&](const std::string& c) { return parse_number(c, v) == NumberParse::ok; });
  return numeric ? " (the header line is missing: it holds numbers)" : "";
}

}  // namespace

int CsvTable::find(std::string_view name) const {
  for (std::size_t c = 0; c < columns.size(); ++c)
    if (columns[c] == name) return static_cast<int>(c);
  return -1;
}

Eigen::VectorXd CsvTable::column(std::string_view name) const {
  const int c = find(name);
  if (c < 0) throw InputError(source + ": missing column '" + std::string(name) + "'");
  return rows.col(c);
}

CsvTable parse_csv(std::string_view text, const std::string& source, const std::vector<std::string>& required) {
  CsvTable t;
  t.source = source;
  std::vector<double> values;
  long line_no = 0;
  std::size_t pos = 0;
  bool have_header = false;
  long header_line = 0;
  if (text.find('\0') != std::string_view::npos) throw InputError(source + ": binary data (NUL byte), not CSV text");
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    // A byte order mark can start any line of a concatenated file (`cat head.csv excel.csv`).
    std::string_view line = trim_line(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (line.empty()) continue;
    if (line.front() == '#') {
      if (!have_header) {
        t.comments.emplace_back(trim(line.substr(1)));
        t.line_of_comment.push_back(line_no);
      }
      continue;
    }
    if (!have_header) {
      std::size_t p = 0;
      while (true) {
        const std::size_t q = line.find(',', p);
        std::string_view name = trim(line.substr(p, q == std::string_view::npos ? std::string_view::npos : q - p));
        if (name.empty()) fail(source, line_no, "empty column name in header");
        t.columns.emplace_back(name);
        if (q == std::string_view::npos) break;
        p = q + 1;
      }
      // Sorted, not pairwise: a corrupt header can hold a million names.
      std::vector<std::string_view> names(t.columns.begin(), t.columns.end());
      std::sort(names.begin(), names.end());
      if (auto d = std::adjacent_find(names.begin(), names.end()); d != names.end())
        fail(source, line_no, "duplicate column " + quote(*d) + header_hint(t.columns));
      have_header = true;
      header_line = line_no;
      continue;
    }
    std::size_t p = 0, ncols = 0;
    while (true) {
      const std::size_t q = line.find(',', p);
      std::string_view field = trim(line.substr(p, q == std::string_view::npos ? std::string_view::npos : q - p));
      ++ncols;
      if (ncols > t.columns.size())
        fail(source, line_no, "more fields than the " + std::to_string(t.columns.size()) + " header columns");
      double v = 0;
      if (const NumberParse why = parse_number(field, v); why != NumberParse::ok)
        fail(source, line_no, "column " + quote(t.columns[ncols - 1]) + ": " + number_problem(field, why));
      values.push_back(v);
      if (q == std::string_view::npos) break;
      p = q + 1;
    }
    if (ncols != t.columns.size())
      fail(source, line_no, "row has " + std::to_string(ncols) + " fields, header has " + std::to_string(t.columns.size()));
    t.line_of_row.push_back(line_no);
  }
  if (!have_header) throw InputError(source + ": empty file (no header line)");
  for (const auto& r : required)
    if (t.find(r) < 0) fail(source, header_line, "missing column '" + r + "'" + header_hint(t.columns));
  const Eigen::Index nrows = static_cast<Eigen::Index>(t.line_of_row.size());
  const Eigen::Index ncols = static_cast<Eigen::Index>(t.columns.size());
  t.rows = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(values.data(), nrows, ncols);
  return t;
}

CsvTable read_csv(const std::filesystem::path& path, const std::vector<std::string>& required) {
  return parse_csv(read_file(path), path.string(), required);
}

NumberParse parse_number(std::string_view field, double& v) {
  const char* b = field.data();
  const char* e = field.data() + field.size();
  // from_chars takes no '+', but our own writers never emit one and other tools do; "+-1" is not a number.
  if (b != e && *b == '+') {
    ++b;
    if (b != e && (*b == '-' || *b == '+')) return NumberParse::not_a_number;
  }
  if (b == e) return NumberParse::not_a_number;
  const auto [ptr, ec] = std::from_chars(b, e, v);
  if (ec == std::errc::result_out_of_range) return NumberParse::out_of_range;
  if (ec != std::errc() || ptr != e) return NumberParse::not_a_number;
  if (!std::isfinite(v)) return NumberParse::not_finite;
  return NumberParse::ok;
}

std::string number_problem(std::string_view field, NumberParse why) {
  switch (why) {
    case NumberParse::ok: break;
    case NumberParse::not_a_number: return quote(field) + " is not a number";
    case NumberParse::out_of_range: return quote(field) + " is out of the range of a double";
    case NumberParse::not_finite: return quote(field) + " is not finite";
  }
  return quote(field) + " is a number";
}

std::string quote(std::string_view field) {
  constexpr std::size_t kMax = 80;
  // Appended piece by piece: GCC 12 warns (-Wrestrict, a false positive) on "'" + std::string(...).
  std::string out(1, '\'');
  out.append(field.substr(0, kMax));
  if (field.size() <= kMax) return out += '\'';
  out += "...' (";
  out += std::to_string(field.size());
  return out += " characters)";
}

std::string_view trim_line(std::string_view line) {
  // Until nothing changes: "\xEF\xBB\xBF \xEF\xBB\xBFx" must not leave a mark that a
  // write-back and a second read would strip (fuzz_csv found both).
  for (std::string_view t = trim(line);; t = trim(t.substr(3)))
    if (!t.starts_with("\xEF\xBB\xBF")) return t;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t p = 0;
  while (true) {
    const std::size_t q = line.find(',', p);
    fields.push_back(trim(line.substr(p, q == std::string_view::npos ? std::string_view::npos : q - p)));
    if (q == std::string_view::npos) return fields;
    p = q + 1;
  }
}

std::string format_number(double v) {
  std::string s;
  append_number(s, v);
  return s;
}

void append_number(std::string& out, double v) {
  char buf[32];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, ptr);
}

CsvWriter::CsvWriter(const std::vector<std::string>& columns, const std::vector<std::string>& comments)
    : ncols_(columns.size()) {
  for (const auto& c : comments) text_ += "# " + c + "\n";
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i) text_ += ',';
    text_ += columns[i];
  }
  text_ += '\n';
}

void CsvWriter::row(std::initializer_list<double> values) { row(values.begin(), values.size()); }

void CsvWriter::row(const double* values, std::size_t n) {
  if (n != ncols_) throw std::logic_error("CsvWriter: row length does not match header");
  for (std::size_t i = 0; i < n; ++i) {
    if (i) text_ += ',';
    append_number(text_, values[i]);
  }
  text_ += '\n';
}

void CsvWriter::write(const std::filesystem::path& path) const { write_file_atomic(path, text_); }

void CsvWriter::restore(std::string text) {
  if (text.compare(0, text_.size(), text_) != 0 || (!text.empty() && text.back() != '\n'))
    throw std::invalid_argument("CsvWriter::restore: the text is not a table with this header");
  text_ = std::move(text);
}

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

}  // namespace gh
