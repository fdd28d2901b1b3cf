#include "scenario/snapshot_schedule.hpp"

#include <algorithm>
#include <cmath>


namespace gh::scenario {

SnapshotSchedule::SnapshotSchedule(const OutputSpec& o, double final_strain, double strain_per_step) {
  std::vector<double> eps = o.snapshot_strains;
  if (o.snapshot_interval > 0)
    for (long k = 0; k * o.snapshot_interval <= final_strain + 1e-12; ++k) eps.push_back(static_cast<double>(k) * o.snapshot_interval);
  std::sort(eps.begin(), eps.end());
  for (double e : eps) {
    e = std::min(e, final_strain);
    if (!targets_.empty() && strain_label(e) == targets_.back().label) continue;
    SnapshotTarget t;
    t.eps = e;
    t.start = std::max(0.0, e - o.increment_window);
    t.label = strain_label(e);
    const auto at = static_cast<std::int64_t>(std::ceil((e - 1e-12) / strain_per_step));
    for (const long k : o.increment_steps) t.step_windows.push_back({k, std::max<std::int64_t>(0, at - k), -1, {}});
    targets_.push_back(std::move(t));
  }
}

void SnapshotSchedule::advance(double e, std::int64_t step, const std::function<const Vec3Array&()>& position,
                               const std::function<void(const SnapshotTarget&)>& write) {
  for (auto& t : targets_) {
    if (!t.started && e >= t.start - 1e-12) {
      t.started = true;
      t.start_position = position();
      t.start_step = step;
    }
    for (auto& w : t.step_windows)
      if (!t.written && w.captured_at < 0 && step >= w.capture_at) {
        w.captured_at = step;
        w.position = position();
      }
    if (t.started && !t.written && e >= t.eps - 1e-12) complete(t, write);
  }
}

void SnapshotSchedule::finish(const std::function<void(const SnapshotTarget&)>& write) {
  for (auto& t : targets_)
    if (!t.written && t.started) complete(t, write);
}

void SnapshotSchedule::complete(SnapshotTarget& t, const std::function<void(const SnapshotTarget&)>& write) {
  write(t);
  t.written = true;
  t.start_position.resize(3, 0);  // the windows are no longer needed
  for (auto& w : t.step_windows) w.position.resize(3, 0);
}

void SnapshotSchedule::save(ArchiveWriter& w) const {
  w.put(static_cast<std::uint64_t>(targets_.size()));
  for (const SnapshotTarget& t : targets_) {
    w.put(t.eps);
    w.put(t.start);
    w.put(t.label);
    w.put(t.started);
    w.put(t.written);
    w.put(t.start_position);
    w.put(t.start_step);
    w.put(static_cast<std::uint64_t>(t.step_windows.size()));
    for (const auto& sw : t.step_windows) {
      w.put(static_cast<std::int64_t>(sw.nominal));
      w.put(sw.capture_at);
      w.put(sw.captured_at);
      w.put(sw.position);
    }
  }
}

void SnapshotSchedule::load(ArchiveReader& r) {
  const std::uint64_t targets = r.get_uint64();
  if (targets > r.remaining()) r.fail(r.offset(), "driver: bad snapshot count");
  targets_.clear();
  for (std::uint64_t k = 0; k < targets; ++k) {
    SnapshotTarget t;
    t.eps = r.get_double();
    t.start = r.get_double();
    t.label = r.get_string();
    t.started = r.get_bool();
    t.written = r.get_bool();
    t.start_position = r.get<Vec3Array>();
    t.start_step = r.get_int64();
    const std::uint64_t windows = r.get_uint64();
    if (windows > r.remaining()) r.fail(r.offset(), "driver: bad increment window count");
    for (std::uint64_t j = 0; j < windows; ++j) {
      SnapshotTarget::StepWindow sw;
      sw.nominal = static_cast<long>(r.get_int64());
      sw.capture_at = r.get_int64();
      sw.captured_at = r.get_int64();
      sw.position = r.get<Vec3Array>();
      t.step_windows.push_back(std::move(sw));
    }
    targets_.push_back(std::move(t));
  }
}

}  // namespace gh::scenario
