#pragma once
// Guards run before a command allocates anything big: a value far outside the range that sand
// tests use is most likely a unit slip (mm for m, kPa or GPa for Pa), and a resource estimate above
// the limit (a box in mm makes a grid a million times too fine) would take the machine down.
// Both are refused with a message naming the value, the range or estimate, and the likely mistake
// (InputError, exit code 2); `allow_implausible` turns the plausibility refusals into warnings.
#include <cstddef>
#include <string>
#include <vector>

namespace gh {

struct GuardLimits {
  double memory_bytes = 0.0;  // 0: default_memory_limit()
  bool allow_implausible = false;
};

// 80 % of the machine's physical memory [bytes].
double default_memory_limit();

// "1.2 GiB", "340 MiB": a byte count for messages.
std::string format_bytes(double bytes);

// A unit a value may have been given in by mistake: the value meant is `value * factor` of the
// key's own unit ("kPa" with factor 1e3 for a stress in Pa).
struct UnitSlip {
  double factor;
  const char* unit;
};

// Collects the problems of one input, then refuses them together.
class Guards {
 public:
  explicit Guards(GuardLimits limits) : limits_(limits) {}

  // `key` = `value` [unit] should lie in [lo, hi]: otherwise a refusal (a warning with
  // allow_implausible) naming the range and the first slip that would bring it into range.
  void plausible(const std::string& key, double value, double lo, double hi, const std::string& unit,
                 const std::vector<UnitSlip>& slips = {}, const std::string& why = "");
  // A confining stress [Pa]: the range of laboratory sand tests, [1 kPa, 100 MPa] (one place for
  // the specimen's and the scenario's key).
  void confining_stress(const std::string& key, double value) {
    plausible(key, value, 1e3, 1e8, "Pa", pressure_slips());
  }
  // Always a warning, never a refusal.
  void warn(const std::string& text) { warnings_.push_back(text); }
  // A refusal independent of `allow_implausible` (geometry that cannot be right).
  void refuse(const std::string& text) { refusals_.push_back(text); }
  // `what` needs about `bytes` of memory (`detail`: the estimate's terms): refused above the limit.
  void memory(const std::string& what, double bytes, const std::string& detail);

  const std::vector<std::string>& warnings() const { return warnings_; }
  // Throws InputError listing every refusal (prefixed with `source`), if any.
  void finish(const std::string& source) const;

  // The slips of a stress in Pa and of a length in m.
  static const std::vector<UnitSlip>& pressure_slips();
  static const std::vector<UnitSlip>& length_slips();

 private:
  GuardLimits limits_;
  std::vector<std::string> refusals_, warnings_;
};

}  // namespace gh
