#include "core/csv.hpp"

#include <charconv>
#include <cmath>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace gh {

namespace {

[[noreturn]] void fail(const std::string& source, long line, const std::string& what) {
  throw InputError(source + ":" + std::to_string(line) + ": " + what);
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
  if (text.find('\0') != std::string_view::npos) throw InputError(source + ": binary data (NUL byte), not CSV text");
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = trim(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (line.empty()) continue;
    if (line.front() == '#') {
      if (!have_header) t.comments.emplace_back(trim(line.substr(1)));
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
      for (std::size_t a = 0; a < t.columns.size(); ++a)
        for (std::size_t b = a + 1; b < t.columns.size(); ++b)
          if (t.columns[a] == t.columns[b]) fail(source, line_no, "duplicate column '" + t.columns[a] + "'");
      have_header = true;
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
      const char* b = field.data();
      const char* e = field.data() + field.size();
      if (!field.empty() && *b == '+') ++b;
      auto [ptr, ec] = std::from_chars(b, e, v);
      if (field.empty() || ec != std::errc() || ptr != e)
        fail(source, line_no, "column '" + t.columns[ncols - 1] + "': '" + std::string(field) + "' is not a number");
      if (!std::isfinite(v))
        fail(source, line_no, "column '" + t.columns[ncols - 1] + "': value is not finite");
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
    if (t.find(r) < 0) throw InputError(source + ": missing column '" + r + "'");
  const Eigen::Index nrows = static_cast<Eigen::Index>(t.line_of_row.size());
  const Eigen::Index ncols = static_cast<Eigen::Index>(t.columns.size());
  t.rows = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(values.data(), nrows, ncols);
  return t;
}

CsvTable read_csv(const std::filesystem::path& path, const std::vector<std::string>& required) {
  return parse_csv(read_file(path), path.string(), required);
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

}  // namespace gh
