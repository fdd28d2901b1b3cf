#pragma once
// Numeric CSV tables: the exchange format of every stage (packings, snapshots, HHD fields).
//
// Format: an optional run of comment lines starting with '#', one header line of column names,
// then rows of finite numbers separated by commas. Readers are strict: a missing column, a
// non-numeric field, NaN/Inf, a short or long row or an empty file is an InputError naming the
// file and line. Writers go through AtomicFile, so an existing file is never half-overwritten.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace gh {

struct CsvTable {
  std::string source;                 // file name, for error messages
  std::vector<std::string> comments;  // comment lines before the header, without the '#', trimmed
  std::vector<long> line_of_comment;  // 1-based line number of each comment
  std::vector<std::string> columns;   // header names
  Eigen::MatrixXd rows;               // rows × columns
  std::vector<long> line_of_row;      // 1-based line number of each row in the file

  // Index of a column, or -1.
  int find(std::string_view name) const;
  // The column's values; InputError naming the file if it is missing.
  Eigen::VectorXd column(std::string_view name) const;
};

// Parses CSV text; `source` names it in errors. Columns in `required` must be present.
CsvTable parse_csv(std::string_view text, const std::string& source,
                   const std::vector<std::string>& required = {});
// Reads and parses a CSV file (InputError if it cannot be read).
CsvTable read_csv(const std::filesystem::path& path, const std::vector<std::string>& required = {});

// Appends the shortest decimal text that reads back as exactly `v`.
void append_number(std::string& out, double v);
// The same as a new string.
std::string format_number(double v);

// How a field failed to read as a number (parse_number).
enum class NumberParse { ok, not_a_number, out_of_range, not_finite };
// Reads a whole field as a double: an optional leading '+', then what std::from_chars accepts,
// nothing after it. Every reader of numeric text goes through it, so they all accept and refuse
// the same spellings. On `ok` the value is finite.
NumberParse parse_number(std::string_view field, double& v);
// "'<field>' is not a number" / "is out of range" / "is not finite", for error messages.
std::string number_problem(std::string_view field, NumberParse why);
// The field in quotes for an error message, cut to 80 characters: a corrupt file can hold a
// megabyte "field", and echoing all of it would bury the message.
std::string quote(std::string_view field);
// A line as the readers see it: trimmed, and without UTF-8 byte order marks at its start (some
// Windows tools write one, and a concatenated file can have one at any line).
std::string_view trim_line(std::string_view line);

// Text without leading and trailing blanks (space, tab, CR).
std::string_view trim(std::string_view s);
// The comma-separated fields of one line, each trimmed; for tables with text columns.
std::vector<std::string_view> split_fields(std::string_view line);
// The words of a comment line, separated by blanks and tabs (e.g. "# box x0 y0 z0 x1 y1 z1").
std::vector<std::string_view> split_words(std::string_view s);

// Builds CSV text row by row; `write` commits it atomically.
class CsvWriter {
 public:
  explicit CsvWriter(const std::vector<std::string>& columns, const std::vector<std::string>& comments = {});
  // Appends one row; its length must match the header.
  void row(std::initializer_list<double> values);
  void row(const double* values, std::size_t n);
  const std::string& text() const { return text_; }
  void write(const std::filesystem::path& path) const;
  // Continues from text an earlier writer with the same header produced (a resumed run);
  // std::invalid_argument if it does not start with this writer's header.
  void restore(std::string text);

 private:
  std::size_t ncols_;
  std::string text_;
};

}  // namespace gh
