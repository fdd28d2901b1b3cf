#pragma once
// One declaration per parameter. Each parameter struct has a `fields(visitor, struct)` function
// next to it that names every field once with its file key, unit, allowed range and meaning
// (a `schema::Key`). Visitors walk that list:
//   - Reader fills the struct from a TOML file (core/config.hpp: unknown keys, types, ranges) and
//     records the key's unit and meaning for the generated reference (`grainhodge reference`);
//   - Settings lists the values a resumed run must keep, as exact text, for the checkpoint;
//   - JsonWriter writes the parameters as read into a JSON summary (SI units; angles in degrees
//     under their `_deg` keys, as in the file).
// So the reader, the checkpoint, the summaries and the reference cannot disagree about a key.
//
//   template <class V, class P> void fields(V& v, P& p) {   // P: Params or const Params
//     v.number({"gain", "-", "fraction of the correction per step", Range::open_closed(0, 1)}, p.gain);
//   }
//   schema::Reader r(cfg); fields(r, params);                 // read
//   schema::Settings s; fields(s, std::as_const(params));     // record
#include <cmath>
#include <limits>
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/config.hpp"
#include "core/csv.hpp"
#include "core/geometry.hpp"
#include "core/json.hpp"
#include "core/units.hpp"

namespace gh::schema {

// Whether `grainhodge run --resume` refuses a scenario in which this key changed.
enum class OnResume { fixed, free };

struct Key {
  const char* name;       // the key in its TOML table
  const char* unit;       // "Pa", "m", "1/s", "kg/m³", "deg", "steps", "s", "-" (none), "path"
  const char* help;       // what it means
  Range range = {};       // allowed values (each element of a list)
  OnResume resume = OnResume::fixed;
  const char* shown_default = nullptr;  // for the reference when the struct's value is not the story
};

template <class E>
using Choices = std::initializer_list<std::pair<const char*, E>>;

template <class E>
const char* name_of(E value, Choices<E> choices) {
  for (const auto& [name, e] : choices)
    if (e == value) return name;
  return "";
}

// Reads a TOML table into a struct through its field list; problems are collected by the Config
// (cfg.finish() reports them, unknown keys included). Absent keys keep the struct's values.
class Reader {
 public:
  Reader(Config& cfg, std::string source = "", std::filesystem::path base_dir = ".")
      : cfg_(&cfg), sec_(cfg.root()), source_(std::move(source)), base_dir_(std::move(base_dir)) {}

  template <class F>
  void section(const char* name, F&& body) {
    const ConfigSection outer = sec_;
    sec_ = sec_.section(name);
    body();
    sec_ = outer;
  }
  void number(const Key& k, double& x) { x = sec_.number(k.name, x, k.range), doc(k); }
  void required(const Key& k, double& x) { x = sec_.required_number(k.name, k.range), doc(k); }
  // Absent: `fallback` (another field's value), described by k.shown_default.
  void number_or(const Key& k, double& x, double fallback) { x = sec_.number(k.name, fallback, k.range), doc(k); }
  // Stored in radians, written in degrees.
  void angle(const Key& k, double& radians) {
    radians = sec_.number(k.name, radians / kRadiansPerDegree, k.range) * kRadiansPerDegree, doc(k);
  }
  // Absent: no value. The range is shown in the reference but left to the struct's own checks,
  // which say what the value means when it is wrong (e.g. the top plate's direction).
  void optional(const Key& k, std::optional<double>& x) {
    if (sec_.optional(k.name, "number", k.shown_default ? k.shown_default : "absent", range_text(k.range)))
      x = sec_.number(k.name, 0.0);
    doc(k);
  }
  template <class I>
  void integer(const Key& k, I& x) {
    x = static_cast<I>(sec_.integer(k.name, static_cast<long>(x), bound(k.range.lo, k.range.lo_open, -1), bound(k.range.hi, k.range.hi_open, 1)));
    doc(k);
  }
  void flag(const Key& k, bool& x) { x = sec_.boolean(k.name, x), doc(k); }
  template <class E>
  void choice(const Key& k, E& x, Choices<E> choices) {
    std::vector<std::string> names;
    for (const auto& c : choices) names.emplace_back(c.first);
    const std::string got = sec_.string(k.name, name_of(x, choices), names);
    for (const auto& [name, e] : choices)
      if (got == name) x = e;
    doc(k);
  }
  void numbers(const Key& k, std::vector<double>& x) {
    if (k.shown_default) {
      if (sec_.optional(k.name, "numbers", k.shown_default, range_text(k.range))) x = sec_.numbers(k.name, {}, k.range);
    } else {
      x = sec_.numbers(k.name, x, k.range);
    }
    doc(k);
  }
  // Whole numbers (e.g. step counts) given as a TOML array.
  void integers(const Key& k, std::vector<long>& x) {
    if (sec_.optional(k.name, "integers", k.shown_default ? k.shown_default : "[]", range_text(k.range))) {
      x.clear();
      for (const double v : sec_.numbers(k.name, {})) {
        if (v != std::floor(v) || !k.range.contains(v))
          cfg_->problem(source_ + ": " + dotted(k) + ": " + format_number(v) + " is not a whole number in " + k.range.describe());
        else
          x.push_back(static_cast<long>(v));
      }
    }
    doc(k);
  }
  // A file; a relative path is taken relative to the file's folder.
  void path(const Key& k, std::filesystem::path& x) {
    const std::string text = sec_.string(k.name, x.string());
    if (!text.empty()) {
      const std::filesystem::path p(text);
      x = p.is_absolute() ? p : base_dir_ / p;
    }
    doc(k);
  }
  // [x0, y0, z0, x1, y1, z1]; absent: no box.
  void box(const Key& k, std::optional<Box>& x) {
    if (sec_.optional(k.name, "numbers", k.shown_default ? k.shown_default : "absent", "[x0, y0, z0, x1, y1, z1]")) {
      const auto b = sec_.numbers(k.name, {});
      if (b.size() != 6)
        cfg_->problem(source_ + ": '" + dotted(k) + "' needs 6 numbers [x0, y0, z0, x1, y1, z1] in " + k.unit);
      else
        x = Box{Vec3(b[0], b[1], b[2]), Vec3(b[3], b[4], b[5])};
    }
    doc(k);
  }

  ConfigSection& current() { return sec_; }

 private:
  static std::string range_text(const Range& r) { return r.unbounded() ? "" : r.describe(); }
  static long bound(double v, bool open, int side) {
    if (std::isinf(v)) return side < 0 ? std::numeric_limits<long>::min() : std::numeric_limits<long>::max();
    return static_cast<long>(v) - (open ? side : 0);
  }
  std::string dotted(const Key& k) const { return sec_.path().empty() ? k.name : sec_.path() + "." + k.name; }
  void doc(const Key& k) { sec_.document(k.name, k.unit, k.help, k.shown_default ? k.shown_default : ""); }
  Config* cfg_;
  ConfigSection sec_;
  std::string source_;
  std::filesystem::path base_dir_;
};

// The values a resumed run must keep (OnResume::fixed), as ("section.key", exact text) pairs.
class Settings {
 public:
  template <class F>
  void section(const char* name, F&& body) {
    const std::string outer = prefix_;
    prefix_ += std::string(name) + ".";
    body();
    prefix_ = outer;
  }
  void number(const Key& k, const double& x) { add(k, format_number(x)); }
  void required(const Key& k, const double& x) { add(k, format_number(x)); }
  void number_or(const Key& k, const double& x, double) { add(k, format_number(x)); }
  void angle(const Key& k, const double& radians) { add(k, format_number(radians * kDegreesPerRadian)); }
  void optional(const Key& k, const std::optional<double>& x) { add(k, x ? format_number(*x) : "(absent)"); }
  template <class I>
  void integer(const Key& k, const I& x) { add(k, format_number(static_cast<double>(x))); }
  void flag(const Key& k, const bool& x) { add(k, x ? "true" : "false"); }
  template <class E>
  void choice(const Key& k, const E& x, Choices<E> choices) { add(k, name_of(x, choices)); }
  template <class T>
  void numbers(const Key& k, const std::vector<T>& x) { add(k, list(x)); }
  template <class T>
  void integers(const Key& k, const std::vector<T>& x) { add(k, list(x)); }
  void path(const Key& k, const std::filesystem::path& x) { add(k, x.string()); }
  void box(const Key& k, const std::optional<Box>& x) {
    add(k, x ? list(std::vector<double>{x->lo.x(), x->lo.y(), x->lo.z(), x->hi.x(), x->hi.y(), x->hi.z()}) : "(absent)");
  }

  const std::vector<std::pair<std::string, std::string>>& values() const { return values_; }

 private:
  template <class T>
  static std::string list(const std::vector<T>& v) {
    std::string s = "[";
    for (std::size_t k = 0; k < v.size(); ++k) s.append(k ? ", " : "").append(format_number(static_cast<double>(v[k])));
    return s.append("]");
  }
  void add(const Key& k, std::string value) {
    if (k.resume == OnResume::fixed) values_.emplace_back(prefix_ + k.name, std::move(value));
  }
  std::string prefix_;
  std::vector<std::pair<std::string, std::string>> values_;
};

// The parameters as read, into a JSON object with one member per section.
class JsonWriter {
 public:
  explicit JsonWriter(Json& root) : j_(&root) {}
  template <class F>
  void section(const char* name, F&& body) {
    Json* outer = j_;
    j_ = &(*j_)[name];
    *j_ = Json::object();
    body();
    j_ = outer;
  }
  void number(const Key& k, const double& x) { (*j_)[k.name] = x; }
  void required(const Key& k, const double& x) { (*j_)[k.name] = x; }
  void number_or(const Key& k, const double& x, double) { (*j_)[k.name] = x; }
  void angle(const Key& k, const double& radians) { (*j_)[k.name] = radians * kDegreesPerRadian; }
  void optional(const Key& k, const std::optional<double>& x) { (*j_)[k.name] = x ? Json(*x) : Json(nullptr); }
  template <class I>
  void integer(const Key& k, const I& x) { (*j_)[k.name] = x; }
  void flag(const Key& k, const bool& x) { (*j_)[k.name] = x; }
  template <class E>
  void choice(const Key& k, const E& x, Choices<E> choices) { (*j_)[k.name] = name_of(x, choices); }
  template <class T>
  void numbers(const Key& k, const std::vector<T>& x) { (*j_)[k.name] = x; }
  template <class T>
  void integers(const Key& k, const std::vector<T>& x) { (*j_)[k.name] = x; }
  void path(const Key& k, const std::filesystem::path& x) { (*j_)[k.name] = x.string(); }
  void box(const Key& k, const std::optional<Box>& x) {
    (*j_)[k.name] = x ? Json{x->lo.x(), x->lo.y(), x->lo.z(), x->hi.x(), x->hi.y(), x->hi.z()} : Json(nullptr);
  }

 private:
  Json* j_;
};

}  // namespace gh::schema
