#include "core/guards.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>

#include "core/error.hpp"

namespace gh {

double default_memory_limit() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return 16.0 * 1024 * 1024 * 1024;  // unknown: a workstation's
  return 0.8 * static_cast<double>(pages) * static_cast<double>(page);
}

std::string format_bytes(double bytes) {
  const char* unit[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int k = 0;
  while (bytes >= 1024 && k < 6) bytes /= 1024, ++k;
  char buf[48];
  if (bytes >= 1e5)
    std::snprintf(buf, sizeof buf, "%.3g %s", bytes, unit[k]);
  else
    std::snprintf(buf, sizeof buf, bytes < 10 ? "%.1f %s" : "%.0f %s", bytes, unit[k]);
  return buf;
}

namespace {
// Six significant digits: "200000", "3e+08", "0.166379" (messages, not data).
std::string show(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
std::string with_unit(double v, const std::string& unit) { return unit.empty() ? show(v) : show(v) + " " + unit; }
}  // namespace

void Guards::plausible(const std::string& key, double value, double lo, double hi, const std::string& unit,
                       const std::vector<UnitSlip>& slips, const std::string& why) {
  if (value >= lo && value <= hi) return;
  std::string text = key + " = " + with_unit(value, unit) + " lies outside [" + show(lo) + ", " + with_unit(hi, unit) + "]" +
                     (why.empty() ? "" : " (" + why + ")");
  for (const UnitSlip& s : slips)
    if (const double meant = value * s.factor; meant >= lo && meant <= hi) {
      text += "; given in " + std::string(s.unit) + "? " + show(value) + " " + s.unit + " is " + with_unit(meant, unit);
      break;
    }
  if (limits_.allow_implausible)
    warnings_.push_back(text + " (accepted: --allow-implausible)");
  else
    refusals_.push_back(text + " (--allow-implausible accepts it)");
}

void Guards::memory(const std::string& what, double bytes, const std::string& detail) {
  const double limit = limits_.memory_bytes > 0 ? limits_.memory_bytes : default_memory_limit();
  if (!(bytes <= limit))
    refusals_.push_back(what + " would need about " + format_bytes(bytes) + " of memory (" + detail + "), more than the limit of " +
                        format_bytes(limit) + " (--memory-limit GIB raises it; check the lengths are in m)");
}

void Guards::finish(const std::string& source) const {
  if (refusals_.empty()) return;
  std::string text = source + ": ";
  if (refusals_.size() == 1) {
    text += refusals_[0];
  } else {
    text += std::to_string(refusals_.size()) + " problems:";
    for (const auto& r : refusals_) text += "\n  " + r;
  }
  throw InputError(text);
}

const std::vector<UnitSlip>& Guards::pressure_slips() {
  static const std::vector<UnitSlip> s = {{1e3, "kPa"}, {1e6, "MPa"}, {1e9, "GPa"}};
  return s;
}

const std::vector<UnitSlip>& Guards::length_slips() {
  static const std::vector<UnitSlip> s = {{1e-3, "mm"}, {1e-2, "cm"}};
  return s;
}

}  // namespace gh
