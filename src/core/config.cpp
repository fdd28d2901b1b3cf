#include "core/config.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <toml++/toml.h>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"

namespace gh {

bool Range::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string Range::describe() const {
  std::ostringstream s;
  // An infinite bound is never included (contains() refuses non-finite values).
  s << (lo_open || std::isinf(lo) ? "(" : "[") << lo << ", " << hi << (hi_open || std::isinf(hi) ? ")" : "]");
  return s.str();
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

Config::Config(Config&&) noexcept = default;
Config::~Config() = default;

Config Config::parse(const std::string& text, const std::string& source) {
  Config c;
  c.source_ = source;
  try {
    c.table_ = std::make_unique<toml::table>(toml::parse(text, source));
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << source << ":" << e.source().begin.line << ": TOML syntax error: " << e.description();
    throw InputError(s.str());
  }
  return c;
}

Config Config::load(const std::filesystem::path& file) { return parse(read_file(file), file.string()); }

ConfigSection Config::root() { return ConfigSection(this, table_.get(), ""); }

void Config::mark(const std::string& dotted, std::string type, std::string fallback, std::string allowed) {
  known_.push_back(dotted);
  describe(dotted, std::move(type), std::move(fallback), std::move(allowed));
}

void Config::describe(const std::string& dotted, std::string type, std::string fallback, std::string allowed) {
  KeyDescription& d = description(dotted);
  if (d.type.empty()) d.type = std::move(type), d.fallback = std::move(fallback), d.allowed = std::move(allowed);
}

KeyDescription& Config::description(const std::string& dotted) {
  for (auto& d : described_)
    if (d.key == dotted) return d;
  described_.push_back({dotted, "", "", "", "", ""});
  return described_.back();
}

namespace {
std::string shown(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
std::string shown(const std::vector<double>& v) {
  std::string t = "[";
  for (std::size_t k = 0; k < v.size(); ++k) t += (k ? ", " : "") + shown(v[k]);
  return t + "]";
}
std::string range_text(const Range& r) { return r.unbounded() ? "" : r.describe(); }
}  // namespace

void Config::problem(const std::string& message) { problems_.push_back(message); }

void Config::finish() {
  // Every key in the file must have been read by the program: anything else is a typo or a key
  // this version does not know, and silently ignoring it would run something the user did not ask for.
  std::vector<std::string> unknown;
  auto walk = [&](auto&& self, const toml::table& t, const std::string& prefix) -> void {
    for (const auto& [k, node] : t) {
      const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
      if (const auto* sub = node.as_table()) {
        self(self, *sub, key);
      } else if (std::find(known_.begin(), known_.end(), key) == known_.end()) {
        std::string msg = source_ + ":" + std::to_string(node.source().begin.line) + ": unknown key " + quote(key);
        std::string best;
        std::size_t best_d = 4;
        for (const auto& kn : known_) {
          // The distance is at least the length difference: skip the quadratic comparison then
          // (a corrupt file can hold a megabyte key).
          const std::size_t diff = key.size() > kn.size() ? key.size() - kn.size() : kn.size() - key.size();
          if (diff >= best_d) continue;
          const std::size_t d = edit_distance(key, kn);
          if (d < best_d) best_d = d, best = kn;
        }
        if (!best.empty()) msg += " (did you mean '" + best + "'?)";
        unknown.push_back(msg);
      }
    }
  };
  if (table_) walk(walk, *table_, "");
  std::vector<std::string> all = problems_;
  all.insert(all.end(), unknown.begin(), unknown.end());
  if (all.empty()) return;
  std::string text = all.size() == 1 ? all[0] : std::to_string(all.size()) + " problems in " + source_ + ":";
  if (all.size() > 1)
    for (const auto& p : all) text += "\n  " + p;
  throw InputError(text);
}

std::string ConfigSection::where(const std::string& key) const {
  const std::string dotted = path_.empty() ? key : path_ + "." + key;
  if (table_)
    if (const auto* node = table_->get(key))
      return cfg_->source_ + ":" + std::to_string(node->source().begin.line) + ": '" + dotted + "'";
  return cfg_->source_ + ": '" + dotted + "'";
}

void ConfigSection::document(const std::string& key, const std::string& unit, const std::string& help,
                             const std::string& shown_default) {
  KeyDescription& d = cfg_->description(path_.empty() ? key : path_ + "." + key);
  d.unit = unit;
  d.help = help;
  if (!shown_default.empty()) d.fallback = shown_default;
}

bool ConfigSection::has(const std::string& key) const { return table_ && table_->get(key) != nullptr; }

bool ConfigSection::optional(const std::string& key, const std::string& type, const std::string& fallback, const std::string& allowed) {
  // Marked as read only when present (the typed read that follows marks it); listed either way.
  cfg_->describe(path_.empty() ? key : path_ + "." + key, type, fallback, allowed);
  return has(key);
}

double ConfigSection::number(const std::string& key, double fallback, Range range) {
  cfg_->mark(path_.empty() ? key : path_ + "." + key, "number", shown(fallback), range_text(range));
  if (!has(key)) return fallback;
  const auto* node = table_->get(key);
  double v = 0;
  if (auto f = node->value_exact<double>())
    v = *f;
  else if (auto i = node->value_exact<int64_t>())
    v = static_cast<double>(*i);
  else {
    cfg_->problem(where(key) + " must be a number");
    return fallback;
  }
  if (!range.contains(v)) {
    std::ostringstream s;
    s << where(key) << " = " << v << " is outside " << range.describe();
    cfg_->problem(s.str());
    return fallback;
  }
  return v;
}

double ConfigSection::required_number(const std::string& key, Range range) {
  cfg_->mark(path_.empty() ? key : path_ + "." + key, "number", "required", range_text(range));
  if (!has(key)) {
    cfg_->problem(where(key) + " is required");
    return range.contains(range.lo) ? range.lo : 0.0;
  }
  return number(key, 0.0, range);
}

long ConfigSection::integer(const std::string& key, long fallback, long lo, long hi) {
  // Appended piece by piece: GCC 12 gives a false -Wrestrict on chained operator+ here.
  std::string allowed;
  if (lo != std::numeric_limits<long>::min() || hi != std::numeric_limits<long>::max())
    allowed.append("[")
        .append(lo == std::numeric_limits<long>::min() ? std::string("-inf") : std::to_string(lo))
        .append(", ")
        .append(hi == std::numeric_limits<long>::max() ? std::string("inf") : std::to_string(hi))
        .append("]");
  cfg_->mark(path_.empty() ? key : path_ + "." + key, "integer", std::to_string(fallback), allowed);
  if (!has(key)) return fallback;
  auto i = table_->get(key)->value_exact<int64_t>();
  if (!i) {
    cfg_->problem(where(key) + " must be an integer");
    return fallback;
  }
  if (*i < lo || *i > hi) {
    cfg_->problem(where(key) + " = " + std::to_string(*i) + " is outside [" + std::to_string(lo) + ", " +
                  std::to_string(hi) + "]");
    return fallback;
  }
  return static_cast<long>(*i);
}

bool ConfigSection::boolean(const std::string& key, bool fallback) {
  cfg_->mark(path_.empty() ? key : path_ + "." + key, "boolean", fallback ? "true" : "false");
  if (!has(key)) return fallback;
  auto b = table_->get(key)->value_exact<bool>();
  if (!b) {
    cfg_->problem(where(key) + " must be true or false");
    return fallback;
  }
  return *b;
}

std::string ConfigSection::string(const std::string& key, const std::string& fallback, const std::vector<std::string>& allowed) {
  std::string choices;
  for (const auto& a : allowed) choices += (choices.empty() ? "" : ", ") + a;
  cfg_->mark(path_.empty() ? key : path_ + "." + key, "string", fallback.empty() ? "\"\"" : "\"" + fallback + "\"", choices);
  if (!has(key)) return fallback;
  auto s = table_->get(key)->value_exact<std::string>();
  if (!s) {
    cfg_->problem(where(key) + " must be a string");
    return fallback;
  }
  if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), *s) == allowed.end()) {
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    cfg_->problem(where(key) + " = '" + *s + "' is not one of: " + list);
    return fallback;
  }
  return *s;
}

std::vector<double> ConfigSection::numbers(const std::string& key, const std::vector<double>& fallback, Range range) {
  cfg_->mark(path_.empty() ? key : path_ + "." + key, "numbers", shown(fallback), range_text(range));
  if (!has(key)) return fallback;
  const auto* arr = table_->get(key)->as_array();
  if (!arr) {
    cfg_->problem(where(key) + " must be an array of numbers");
    return fallback;
  }
  std::vector<double> out;
  for (const auto& el : *arr) {
    double v;
    if (auto f = el.value_exact<double>())
      v = *f;
    else if (auto i = el.value_exact<int64_t>())
      v = static_cast<double>(*i);
    else {
      cfg_->problem(where(key) + " must contain only numbers");
      return fallback;
    }
    if (!range.contains(v)) {
      std::ostringstream s;
      s << where(key) << " contains " << v << ", outside " << range.describe();
      cfg_->problem(s.str());
      return fallback;
    }
    out.push_back(v);
  }
  return out;
}

ConfigSection ConfigSection::section(const std::string& key) {
  const std::string dotted = path_.empty() ? key : path_ + "." + key;
  const toml::table* sub = nullptr;
  if (table_)
    if (const auto* node = table_->get(key)) {
      sub = node->as_table();
      if (!sub) cfg_->problem(where(key) + " must be a table [" + dotted + "]");
    }
  return ConfigSection(cfg_, sub, dotted);
}

}  // namespace gh
