#pragma once
// Scenario files in TOML: typed look-ups that refuse unknown keys (with the nearest known key as
// a suggestion), wrong types, missing required keys and out-of-range values, collecting every
// problem before failing so the user sees them all at once. SI units unless a key's name says
// otherwise (e.g. `friction_angle_deg`).
//
//   gh::Config cfg = gh::Config::load("scenario.toml");
//   auto mat = cfg.section("material");
//   double e = mat.number("young", 0.3e9, gh::Range::positive());
//   ...
//   cfg.finish();  // throws InputError listing every problem, unknown keys included
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace toml {
inline namespace v3 {
class table;
}
}  // namespace toml

namespace gh {

struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static Range closed(double a, double b) { return {a, b, false, false}; }
  static Range half_open(double a, double b) { return {a, b, false, true}; }  // [a, b)
  static Range open_closed(double a, double b) { return {a, b, true, false}; }  // (a, b]
  static Range open(double a, double b) { return {a, b, true, true}; }  // (a, b)
  bool contains(double v) const;
  bool unbounded() const { return lo == -std::numeric_limits<double>::infinity() && hi == std::numeric_limits<double>::infinity(); }
  std::string describe() const;
};

// Levenshtein distance, for "did you mean" suggestions.
std::size_t edit_distance(const std::string& a, const std::string& b);

class Config;

// A key as the program reads it: its type, the value it takes when absent, the values allowed. The
// readers' own look-ups record them, so a reference generated from them cannot drift from the code
// (`grainhodge reference`).
struct KeyDescription {
  std::string key;       // dotted: "test.confining_stress"
  std::string type;      // number, integer, boolean, string, numbers
  std::string fallback;  // "200000", "required", "absent (optional)"
  std::string allowed;   // "(0, inf)", "plane_strain, triaxial", ""
  std::string unit;      // "Pa", "m", "-", ... (schema::Key; empty for keys read without one)
  std::string help;      // what it means (schema::Key)
};

// A table of the file (the root or a [section]); keys read through it are marked as known.
class ConfigSection {
 public:
  bool has(const std::string& key) const;
  // has(), for a key without a default (read only when present): also lists it in Config::keys().
  // `fallback` says what absence means.
  bool optional(const std::string& key, const std::string& type, const std::string& fallback = "absent (optional)",
                const std::string& allowed = "");
  // Records a key's unit and meaning for the reference (and, if given, the default to show).
  void document(const std::string& key, const std::string& unit, const std::string& help, const std::string& shown_default = "");
  double number(const std::string& key, double fallback, Range range = {});
  double required_number(const std::string& key, Range range = {});
  long integer(const std::string& key, long fallback, long lo = std::numeric_limits<long>::min(),
               long hi = std::numeric_limits<long>::max());
  bool boolean(const std::string& key, bool fallback);
  std::string string(const std::string& key, const std::string& fallback, const std::vector<std::string>& allowed = {});
  std::vector<double> numbers(const std::string& key, const std::vector<double>& fallback, Range range = {});
  // Sub-table [this.key]; an absent one reads as empty (all defaults).
  ConfigSection section(const std::string& key);
  const std::string& path() const { return path_; }

 private:
  friend class Config;
  ConfigSection(Config* cfg, const toml::table* table, std::string path) : cfg_(cfg), table_(table), path_(std::move(path)) {}
  std::string where(const std::string& key) const;
  Config* cfg_;
  const toml::table* table_;  // may be null (absent section)
  std::string path_;          // "" for the root, "material", "test.loading", ...
};

class Config {
 public:
  static Config load(const std::filesystem::path& file);
  static Config parse(const std::string& text, const std::string& source);
  Config(Config&&) noexcept;
  ~Config();

  ConfigSection root();
  ConfigSection section(const std::string& key) { return root().section(key); }
  // Records a problem found by the caller (e.g. an inconsistent combination of values).
  void problem(const std::string& message);
  // Throws InputError listing all problems, including keys that were never read.
  void finish();
  const std::string& source() const { return source_; }
  // Every key read so far, in the order first read.
  const std::vector<KeyDescription>& keys() const { return described_; }

 private:
  friend class ConfigSection;
  Config() = default;
  void mark(const std::string& dotted_key, std::string type = "", std::string fallback = "", std::string allowed = "");
  // Lists a key in keys() (first description wins) without marking it as read.
  void describe(const std::string& dotted_key, std::string type, std::string fallback, std::string allowed);
  KeyDescription& description(const std::string& dotted_key);
  std::string source_;
  std::unique_ptr<toml::table> table_;
  std::vector<std::string> known_;     // dotted keys the program read
  std::vector<KeyDescription> described_;
  std::vector<std::string> problems_;
};

}  // namespace gh
