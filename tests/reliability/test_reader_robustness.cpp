// Every reader of user data against bad input (issue 8, docs/reliability.md): the fuzzers' regression
// corpus replayed, a few thousand seeded random corruptions of valid files, and the cases the issue
// names one by one. The rule everywhere: a reader returns, or throws gh::InputError whose message
// names the file (and, where it names a line, a line the file has); never another exception, never
// a hang. CI has no fuzzer; this is what keeps the fuzzers' findings fixed there.
//
// A reader here is called exactly as its harness in fuzz/ calls it, so a file of
// tests/fuzz_corpus/<reader>/ (bytes that once broke fuzz_<reader>) means the same thing to both.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <typeinfo>
#include <vector>

#include "../../fuzz/config_look_up.hpp"
#include "analysis/snapshot.hpp"
#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "hhd/input.hpp"
#include "scenario/scenario.hpp"
#include "specimen/lammps_dump.hpp"
#include "specimen/packing.hpp"
#include "specimen/id_csv.hpp"
#include "specimen/yade_text.hpp"
#include "io/vortex_tables.hpp"
#include "vortices/io.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kSource = GH_SOURCE_DIR;

// A scenario's packing must exist as a file; the readers never open it. One empty file serves all.
const fs::path& scenario_dir() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("gh_reader_robustness_" + std::to_string(::getpid()));
    fs::create_directories(d);
    std::ofstream(d / "packing.csv") << "x,y,z,r\n";
    return d;
  }();
  return dir;
}

struct Reader {
  std::string name;                  // fuzz/seeds/<name>, tests/fuzz_corpus/<name>
  std::vector<std::string> sources;  // the file names it is given, one of which a message must hold
  std::function<void(std::string_view bytes)> read;
  bool seeds_read = true;            // false for config: the example files hold keys it never asks for
};

// The same calls as the harnesses fuzz/fuzz_<name>.cpp.
const std::vector<Reader>& readers() {
  static const std::vector<Reader> all = {
      {"csv", {"fuzz.csv"},
       [](std::string_view b) {
         // As fuzz_csv: an accepted table must come back unchanged through the writer.
         const gh::CsvTable t = gh::parse_csv(b, "fuzz.csv");
         gh::CsvWriter w(t.columns);
         for (Eigen::Index i = 0; i < t.rows.rows(); ++i) {
           const Eigen::VectorXd row = t.rows.row(i).transpose();
           w.row(row.data(), static_cast<std::size_t>(row.size()));
         }
         const gh::CsvTable back = gh::parse_csv(w.text(), "fuzz.csv");
         if (back.columns != t.columns || back.rows.rows() != t.rows.rows() || back.rows != t.rows)
           throw std::logic_error("the table changed through write and read");
       }},
      {"config", {"fuzz.toml"},
       [](std::string_view b) {
         gh::Config cfg = gh::Config::parse(std::string(b), "fuzz.toml");
         gh::fuzz::config_look_up(cfg.root(), 0);
         cfg.finish();
       },
       false},
      {"scenario", {"fuzz.toml"},
       [](std::string_view b) { gh::scenario::parse_scenario(std::string(b), "fuzz.toml", scenario_dir()); }},
      {"packing", {"fuzz.csv"}, [](std::string_view b) { gh::specimen::parse_packing(std::string(b), "fuzz.csv"); }},
      {"lammps_dump", {"fuzz.dump"}, [](std::string_view b) { gh::specimen::parse_lammps_dump(b, "fuzz.dump"); }},
      {"yade_text", {"fuzz.txt"}, [](std::string_view b) { gh::specimen::parse_yade_text(b, "fuzz.txt"); }},
      {"id_csv", {"fuzz.csv"}, [](std::string_view b) { gh::specimen::parse_id_csv(b, "fuzz.csv"); }},
      {"extrema", {"extrema.csv"}, [](std::string_view b) { gh::io::parse_extrema_csv(b, "extrema.csv"); }},
      {"lines", {"lines.csv"}, [](std::string_view b) { gh::io::parse_lines_csv(b, "lines.csv"); }},
      {"hhd_potential", {"nodes.csv", "cells.csv"},
       [](std::string_view b) {
         const std::size_t cut = b.find('\0');
         gh::io::parse_hhd_potential(b.substr(0, cut), "nodes.csv",
                                           cut == std::string_view::npos ? b : b.substr(cut + 1), "cells.csv");
       }},
      {"hhd_input", {"nodes.csv"},
       [](std::string_view b) {
         if (b.empty()) return;
         const unsigned char mode = static_cast<unsigned char>(b[0]);
         gh::hhd::parse_input(b.substr(1), "nodes.csv", (mode & 1) ? 3 : 2, (mode & 2) != 0);
       }},
      {"snapshot", {"eps_0.0100.csv"}, [](std::string_view b) { gh::analysis::parse_snapshot(b, "eps_0.0100.csv"); }},
  };
  return all;
}

std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<fs::path> paths;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file()) paths.push_back(e.path());
  std::sort(paths.begin(), paths.end());
  std::vector<std::string> out;
  for (const auto& p : paths) out.push_back(gh::read_file(p));
  return out;
}

// "" if the contract holds for `bytes`, else what broke it. `ok` tells whether the reader accepted.
std::string check_contract(const Reader& r, std::string_view bytes, bool* ok = nullptr) {
  const auto start = std::chrono::steady_clock::now();
  std::string broken;
  bool accepted = false;
  try {
    r.read(bytes);
    accepted = true;
  } catch (const gh::InputError& e) {
    const std::string m = e.what();
    const long lines = static_cast<long>(std::count(bytes.begin(), bytes.end(), '\n')) + 1;
    bool named = false;
    for (const auto& s : r.sources) {
      if (m.find(s) != std::string::npos) named = true;
      // Every "file:line" in the message must point at a line the file has.
      for (std::size_t at = m.find(s + ":"); at != std::string::npos; at = m.find(s + ":", at + 1)) {
        const std::size_t d = at + s.size() + 1;
        if (d < m.size() && std::isdigit(static_cast<unsigned char>(m[d]))) {
          const long line = std::stol(m.substr(d, 12));
          if (line < 1 || line > lines) broken = "names line " + std::to_string(line) + " of " + std::to_string(lines) + ": " + m;
        }
      }
    }
    if (!named) broken = "InputError does not name the file: " + m.substr(0, 300);
  } catch (const std::exception& e) {
    broken = std::string("not an InputError: ") + typeid(e).name() + ": " + std::string(e.what()).substr(0, 300);
  } catch (...) {
    broken = "a non-std exception";
  }
  // A reader is linear in its input: a 10 MB line takes well under a second even under ASan on a
  // busy machine, while a quadratic loop on it would take hours. 10 s flags the latter, not load.
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (broken.empty() && seconds > 10.0) broken = "took " + std::to_string(seconds) + " s";
  if (ok) *ok = accepted;
  return broken;
}

// ---- random corruptions --------------------------------------------------------------------------

using Rng = std::mt19937_64;

std::size_t pick(Rng& rng, std::size_t n) { return n == 0 ? 0 : std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); }

std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> lines;
  std::size_t p = 0;
  while (true) {
    const std::size_t q = s.find('\n', p);
    lines.push_back(s.substr(p, q == std::string::npos ? std::string::npos : q - p));
    if (q == std::string::npos) return lines;
    p = q + 1;
  }
}

std::string join_lines(const std::vector<std::string>& lines, const char* eol = "\n") {
  std::string s;
  for (std::size_t i = 0; i < lines.size(); ++i) s += (i ? eol : "") + lines[i];
  return s;
}

// A number-like token of s (digits, sign, dot, exponent), as [begin, end); {npos, npos} if none.
std::pair<std::size_t, std::size_t> random_number(Rng& rng, const std::string& s) {
  std::vector<std::size_t> starts;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (std::isdigit(static_cast<unsigned char>(s[i])) && (i == 0 || !std::isalnum(static_cast<unsigned char>(s[i - 1]))))
      starts.push_back(i);
  if (starts.empty()) return {std::string::npos, std::string::npos};
  const std::size_t b = starts[pick(rng, starts.size())];
  std::size_t e = b;
  while (e < s.size() && (std::isdigit(static_cast<unsigned char>(s[e])) || s[e] == '.' || s[e] == 'e' || s[e] == 'E' ||
                          ((s[e] == '-' || s[e] == '+') && e > b && (s[e - 1] == 'e' || s[e - 1] == 'E'))))
    ++e;
  return {b, e};
}

// One corruption of `s`; `big`: the 10 MB line, which is slow enough to be used sparingly.
std::string mutate(Rng& rng, std::string s, bool big) {
  static const char* kBadNumbers[] = {"nan", "NaN", "inf", "-inf", "1e999", "-1e999", "1e-400", "-0", "", "0x10",
                                      "+-1", "1,5", "1.2.3", "--1", "\"1\"", " ", "1e", "abc", "true", "9223372036854775808"};
  auto lines = split_lines(s);
  switch (big ? 14 : pick(rng, 14)) {
    case 0:  // truncated at a random byte (a write cut short)
      s.resize(pick(rng, s.size() + 1));
      break;
    case 1:  // one flipped bit
      if (!s.empty()) s[pick(rng, s.size())] ^= static_cast<char>(1u << pick(rng, 8));
      break;
    case 2:  // random bytes inserted
      for (std::size_t k = 0, n = 1 + pick(rng, 4); k < n; ++k)
        s.insert(s.begin() + static_cast<std::ptrdiff_t>(pick(rng, s.size() + 1)), static_cast<char>(pick(rng, 256)));
      break;
    case 3:  // a run of bytes deleted
      if (!s.empty()) {
        const std::size_t at = pick(rng, s.size());
        s.erase(at, 1 + pick(rng, 16));
      }
      break;
    case 4:
    case 5: {  // a number replaced by a bad one
      const auto [b, e] = random_number(rng, s);
      if (b != std::string::npos) s.replace(b, e - b, kBadNumbers[pick(rng, std::size(kBadNumbers))]);
      break;
    }
    case 6:  // a line duplicated (duplicate points, repeated keys)
      if (!lines.empty()) {
        const std::size_t i = pick(rng, lines.size());
        lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(i), lines[i]);
        s = join_lines(lines);
      }
      break;
    case 7: {  // the header (first line that is not a comment) dropped
      auto it = std::find_if(lines.begin(), lines.end(), [](const std::string& l) { return !l.empty() && l[0] != '#'; });
      if (it != lines.end()) lines.erase(it);
      s = join_lines(lines);
      break;
    }
    case 8:  // Windows line ends
      s = join_lines(lines, "\r\n");
      break;
    case 9:  // a UTF-8 byte order mark
      s.insert(0, "\xEF\xBB\xBF");
      break;
    case 10:  // a NUL byte
      s.insert(s.begin() + static_cast<std::ptrdiff_t>(pick(rng, s.size() + 1)), '\0');
      break;
    case 11:  // two lines swapped
      if (lines.size() > 1) {
        std::swap(lines[pick(rng, lines.size())], lines[pick(rng, lines.size())]);
        s = join_lines(lines);
      }
      break;
    case 12: {  // a field (or a header name) dropped from one line: missing columns, short rows
      const std::size_t i = pick(rng, lines.size());
      const std::size_t c = lines[i].find(',', pick(rng, lines[i].size() + 1));
      if (c != std::string::npos) {
        const std::size_t b = lines[i].rfind(',', c == 0 ? 0 : c - 1);
        lines[i].erase(b == std::string::npos ? 0 : b, c - (b == std::string::npos ? 0 : b));
      }
      s = join_lines(lines);
      break;
    }
    case 13:  // only a prefix of the lines (a file cut at a line end), or none
      lines.resize(pick(rng, lines.size() + 1));
      s = join_lines(lines);
      break;
    case 14: {  // a 10 MB line: one huge field, a million fields, or a million header names
      const std::size_t i = pick(rng, lines.size());
      std::string huge;
      switch (pick(rng, 3)) {
        case 0: huge.assign(10u << 20, '7'); break;
        case 1:
          for (std::size_t k = 0; huge.size() < (10u << 20); ++k) huge += "1,";
          huge += "1";
          break;
        default:
          for (std::size_t k = 0; huge.size() < (10u << 20); ++k) huge += "c" + std::to_string(k) + ",";
          huge += "x";
      }
      lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(i), std::move(huge));
      s = join_lines(lines);
      break;
    }
  }
  return s;
}

// ---- the tests ----------------------------------------------------------------------------------

TEST(ReaderRobustness, SeedsAreValidInputs) {
  // The corruptions below start from these; a seed that does not read would test nothing.
  for (const auto& r : readers()) {
    const auto seeds = files_in(kSource / "fuzz" / "seeds" / r.name);
    ASSERT_FALSE(seeds.empty()) << r.name;
    for (const auto& s : seeds) {
      bool ok = false;
      const std::string broken = check_contract(r, s, &ok);
      EXPECT_TRUE(broken.empty()) << r.name << ": " << broken;
      if (r.seeds_read) {
        EXPECT_TRUE(ok) << r.name << ": a seed is refused";
      }
    }
  }
}

TEST(ReaderRobustness, FuzzCorpusReplays) {
  // tests/fuzz_corpus/<reader>/: every input that once made a fuzzer report a bug.
  std::size_t n = 0;
  for (const auto& r : readers())
    for (const auto& bytes : files_in(kSource / "tests" / "fuzz_corpus" / r.name)) {
      ++n;
      const std::string broken = check_contract(r, bytes);
      EXPECT_TRUE(broken.empty()) << r.name << ": " << broken;
    }
  EXPECT_GT(n, 0u) << "no regression corpus found under tests/fuzz_corpus";
}

TEST(ReaderRobustness, RandomCorruptionsOfValidFiles) {
  Rng rng(20240508);  // fixed: a failure reproduces
  constexpr int kPerReader = 400;  // 3 200 corruptions in all
  std::size_t accepted = 0, refused = 0;
  for (const auto& r : readers()) {
    const auto seeds = files_in(kSource / "fuzz" / "seeds" / r.name);
    for (int k = 0; k < kPerReader; ++k) {
      std::string bytes = seeds[pick(rng, seeds.size())];
      // One to three corruptions stacked; the first two inputs per reader get the 10 MB line alone
      // (stacking more on it would only copy 10 MB around).
      if (k < 2)
        bytes = mutate(rng, std::move(bytes), true);
      else
        for (std::size_t m = 0, n = 1 + pick(rng, 3); m < n; ++m) bytes = mutate(rng, std::move(bytes), false);
      bool ok = false;
      const std::string broken = check_contract(r, bytes, &ok);
      ASSERT_TRUE(broken.empty()) << r.name << " corruption " << k << ": " << broken << "\ninput (first 400 bytes):\n"
                                  << bytes.substr(0, 400);
      (ok ? accepted : refused) += 1;
    }
  }
  // Most corruptions must be caught: a reader that accepts everything would pass the contract.
  EXPECT_GT(refused, 4 * accepted) << accepted << " accepted, " << refused << " refused";
}

// The cases issue 8 names, with what the message must say.
void expect_refused(const std::function<void()>& read, const std::vector<std::string>& fragments) {
  try {
    read();
    ADD_FAILURE() << "accepted; expected: " << fragments.front();
  } catch (const gh::InputError& e) {
    for (const auto& f : fragments) EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what() << "\nmissing: " << f;
  }
}

TEST(ReaderRobustness, MissingColumns) {
  using gh::specimen::parse_packing;
  expect_refused([] { parse_packing("x,y,z\n1,2,3\n", "p.csv"); }, {"p.csv:1: missing column 'r'"});
  expect_refused([] { parse_packing("# box 0 0 0 1 1 1\n0.5,0.25,0.75,0.1\n", "p.csv"); },
                 {"p.csv:2: missing column 'x'", "the header line is missing"});
  expect_refused([] { gh::hhd::parse_input("x,y,z,dx,dy\n0,0,0,1,1\n", "n.csv", 3, false); }, {"n.csv:1: missing column 'dz'"});
  expect_refused([] { gh::io::parse_extrema_csv("section_z,x,y,value,persistence\n", "e.csv"); }, {"e.csv:1: header must be"});
}

TEST(ReaderRobustness, NonNumericFieldsNaNAndOverflow) {
  using gh::specimen::parse_packing;
  expect_refused([] { parse_packing("x,y,z,r\n1,2,3,1\n1,abc,3,1\n", "p.csv"); }, {"p.csv:3: column 'y': 'abc' is not a number"});
  expect_refused([] { parse_packing("x,y,z,r\nnan,2,3,1\n", "p.csv"); }, {"p.csv:2: column 'x': 'nan' is not finite"});
  expect_refused([] { parse_packing("x,y,z,r\n1,2,3,1e999\n", "p.csv"); }, {"p.csv:2: column 'r': '1e999' is out of the range"});
  expect_refused([] { parse_packing("x,y,z,r\n+-1,2,3,1\n", "p.csv"); }, {"p.csv:2: column 'x': '+-1' is not a number"});
  expect_refused([] { parse_packing("# box 0 0 0 1 1 nan\nx,y,z,r\n1,2,3,1\n", "p.csv"); }, {"p.csv:1: malformed '# box"});
  expect_refused([] { parse_packing("# box 0 0 0 1 1 1 2\nx,y,z,r\n1,2,3,1\n", "p.csv"); }, {"p.csv:1: malformed '# box"});
  expect_refused([] { gh::io::parse_extrema_csv("section_z,x,y,value,kind,persistence\n0,0,0,inf,left,1\n", "e.csv"); },
                 {"e.csv:2: column 'value': 'inf' is not finite"});
  // A 10 MB field is named, not echoed.
  std::string huge = "x,y,z,r\n1,2,3," + std::string(10u << 20, 'q') + "\n";
  try {
    parse_packing(huge, "p.csv");
    ADD_FAILURE() << "accepted";
  } catch (const gh::InputError& e) {
    EXPECT_LT(std::string(e.what()).size(), 300u);
    EXPECT_NE(std::string(e.what()).find("(10485760 characters)"), std::string::npos) << e.what();
  }
}

TEST(ReaderRobustness, DuplicatePoints) {
  expect_refused([] { gh::specimen::parse_packing("x,y,z,r\n1,2,3,1\n4,5,6,1\n1,2,3,0.5\n", "p.csv"); },
                 {"p.csv:4: duplicate sphere centre (same as line 2)"});
  expect_refused([] { gh::hhd::parse_input("x,y,dx,dy\n0,0,1,1\n1,0,1,1\n-0,0,2,2\n", "n.csv", 2, false); },
                 {"n.csv:4: duplicate point (same as line 2)"});
  const std::string snap = gh::read_file(kSource / "fuzz/seeds/snapshot/eps_0.0100.csv");
  auto lines = split_lines(snap);
  lines.insert(lines.begin() + 5, lines[3]);  // line 4 (the first sphere) again as line 6
  expect_refused([&] { gh::analysis::parse_snapshot(join_lines(lines), "s.csv"); }, {"s.csv:6: duplicate sphere id (same as line 4)"});
}

TEST(ReaderRobustness, EmptyAndTruncatedFiles) {
  expect_refused([] { gh::specimen::parse_packing("", "p.csv"); }, {"p.csv: empty file"});
  expect_refused([] { gh::specimen::parse_packing("x,y,z,r\n", "p.csv"); }, {"p.csv: no spheres"});
  expect_refused([] { gh::specimen::parse_packing("x,y,z,r\n1,2,3,1\n4,5", "p.csv"); }, {"p.csv:3: row has 2 fields, header has 4"});
  expect_refused([] { gh::analysis::parse_snapshot("", "s.csv"); }, {"s.csv: empty file"});
  expect_refused([] { gh::hhd::parse_input("", "n.csv", 3, false); }, {"n.csv: empty file"});
  expect_refused([] { gh::io::parse_extrema_csv("\n\n", "e.csv"); }, {"e.csv: empty file"});
  expect_refused([] { gh::io::parse_hhd_potential("x,y,u,v,virtual\n0,0,0,0,0\n", "n.csv", "", "c.csv"); }, {"c.csv: empty file"});
  expect_refused([] { gh::Config::parse("[test\nconfining_stress = 1\n", "s.toml"); }, {"s.toml:1: TOML syntax error"});
  expect_refused([] { gh::scenario::parse_scenario("", "s.toml", scenario_dir()); }, {"s.toml: specimen.packing is required"});
  const std::string snap = gh::read_file(kSource / "fuzz/seeds/snapshot/eps_0.0100.csv");
  expect_refused([&] { gh::analysis::parse_snapshot(snap.substr(0, snap.size() - 9), "s.csv"); }, {"s.csv:11: row has"});
  expect_refused([] { gh::read_file("/nonexistent/gh/p.csv"); }, {"/nonexistent/gh/p.csv: no such file"});
}

TEST(ReaderRobustness, HarmlessVariantsRead) {
  // What other tools write and means the same: a byte order mark, CRLF line ends, '+', "-0".
  const std::string base = "# box 0 0 0 1 1 1\nx,y,z,r\n0.5,0.5,0.5,0.1\n-0,+0.25,1e-3,0.05\n";
  const auto p = gh::specimen::parse_packing(base, "p.csv");
  for (const std::string& variant : {"\xEF\xBB\xBF" + base, join_lines(split_lines(base), "\r\n")}) {
    const auto q = gh::specimen::parse_packing(variant, "p.csv");
    EXPECT_EQ(q.centres, p.centres);
    EXPECT_EQ(q.radii, p.radii);
    ASSERT_TRUE(q.box.has_value());
  }
  // The smallest subnormal, as the writer spells it, reads back exactly.
  gh::CsvWriter w({"v"});
  w.row({5e-324});
  EXPECT_EQ(gh::parse_csv(w.text(), "m.csv").rows(0, 0), 5e-324);
}

}  // namespace
