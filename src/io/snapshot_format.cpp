#include "io/snapshot_format.hpp"

#include <cmath>

#include "core/error.hpp"

namespace gh::io {

namespace {

// The words after `keyword` of the first comment that starts with it, and its "file:line: ".
std::optional<std::vector<std::string_view>> comment_words(const CsvTable& t, std::string_view keyword, std::string& where) {
  for (std::size_t k = 0; k < t.comments.size(); ++k) {
    auto words = split_words(t.comments[k]);
    if (!words.empty() && words.front() == keyword) {
      where = t.source + ":" + std::to_string(t.line_of_comment[k]) + ": ";
      return std::vector<std::string_view>(words.begin() + 1, words.end());
    }
  }
  return std::nullopt;
}

bool number(std::string_view word, double& v) { return parse_number(word, v) == NumberParse::ok; }

}  // namespace

std::vector<std::string> snapshot_columns() {
  std::vector<std::string> cols;
  for (const std::string_view c : split_fields(kSnapshotHeader)) cols.emplace_back(c);
  return cols;
}

std::array<std::string, 3> increment_columns(long k) {
  const std::string suffix = k > 0 ? std::string(1, '_').append(std::to_string(k)) : std::string();
  return {"dx" + suffix, "dy" + suffix, "dz" + suffix};
}

std::string box_comment(const Box& b) {
  std::string s = "box";
  for (int k = 0; k < 3; ++k) s += ' ', append_number(s, b.lo[k]);
  for (int k = 0; k < 3; ++k) s += ' ', append_number(s, b.hi[k]);
  return s;
}

std::optional<Box> find_box(const CsvTable& t) {
  std::string where;
  const auto words = comment_words(t, "box", where);
  if (!words) return std::nullopt;
  double v[6];
  bool ok = words->size() == 6;
  for (std::size_t i = 0; ok && i < 6; ++i) ok = number((*words)[i], v[i]);
  if (!ok) throw InputError(where + "malformed '# box x0 y0 z0 x1 y1 z1' line: it needs 6 numbers");
  const Box box{Vec3(v[0], v[1], v[2]), Vec3(v[3], v[4], v[5])};
  if (!box.valid()) throw InputError(where + "'# box' is empty (each upper bound must exceed the lower)");
  return box;
}

std::string dimension_comment(int dimension) { return "dimension " + std::to_string(dimension); }

int find_dimension(const CsvTable& t) {
  std::string where;
  const auto words = comment_words(t, "dimension", where);
  if (!words) return 3;
  if (words->size() != 1 || ((*words)[0] != "2" && (*words)[0] != "3"))
    throw InputError(where + "malformed '# dimension' line: it needs one value, 2 or 3");
  return (*words)[0] == "2" ? 2 : 3;
}

std::string state_comment(const RunState& s) {
  std::string line = "eps1 ";
  append_number(line, s.eps1);
  line.append(" step ").append(std::to_string(s.step)).append(" time ");
  append_number(line, s.time);
  return line;
}

RunState read_state(const CsvTable& t) {
  std::string where;
  const auto words = comment_words(t, "eps1", where);
  if (!words) throw InputError(t.source + ": missing comment line '# eps1 ...'");
  const auto& w = *words;
  double eps = 0, step = 0, time = 0;
  if (w.size() != 5 || w[1] != "step" || w[3] != "time" || !number(w[0], eps) || !number(w[2], step) || !number(w[4], time) ||
      step != std::floor(step) || !(step >= 0 && step <= 9e15))  // a step count; beyond 2^53 it would not convert to long exactly
    throw InputError(where + "malformed '# eps1 <value> step <n> time <t>' line");
  return {eps, static_cast<long>(step), time};
}

std::string increments_comment(std::int64_t window_steps, const std::vector<StepWindow>& windows) {
  std::string line = "increments window " + std::to_string(window_steps);
  if (!windows.empty()) line += " steps";
  for (const StepWindow& sw : windows) line.append(" ").append(std::to_string(sw.nominal)).append(":").append(std::to_string(sw.steps));
  return line;
}

std::int64_t increment_steps(const CsvTable& t, long k) {
  std::string where;
  const auto words = comment_words(t, "increments", where);
  if (!words || words->size() < 2 || (*words)[0] != "window") return 0;
  const std::string want = std::to_string(k) + ":";
  for (std::size_t w = 1; w < words->size(); ++w) {
    const std::string_view word = (*words)[w];
    std::string_view text;
    if (k == 0 && w == 1) text = word;
    else if (k > 0 && word.substr(0, want.size()) == want) text = word.substr(want.size());
    double v = 0;
    if (!text.empty() && number(text, v) && v >= 0 && v == std::floor(v)) return static_cast<std::int64_t>(v);
  }
  return 0;
}

}  // namespace gh::io
