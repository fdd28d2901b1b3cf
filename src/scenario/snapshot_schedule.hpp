#pragma once
// When the shearing stage writes its snapshots (output.snapshot_strains, snapshot_interval,
// increment_window, increment_steps; docs/scenario.md), and the positions each one's increments
// are taken from. The driver calls `advance` after every step; it hands back each target whose
// strain is reached, with the start positions of its windows, to be written.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/archive.hpp"
#include "core/geometry.hpp"
#include "scenario/scenario.hpp"

namespace gh::scenario {

// A snapshot requested at strain `eps`, with its strain window starting at `start`.
struct SnapshotTarget {
  double eps = 0, start = 0;
  std::string label;  // strain_label(eps): the file is snapshots/eps_<label>.csv
  bool started = false, written = false;
  Vec3Array start_position;     // positions where the strain window started
  std::int64_t start_step = 0;  // shear step at which the strain window started
  // output.increment_steps: captured at the predicted snapshot step minus k (shear steps).
  struct StepWindow {
    long nominal = 0;
    std::int64_t capture_at = 0, captured_at = -1;
    Vec3Array position;
  };
  std::vector<StepWindow> step_windows;
};

class SnapshotSchedule {
 public:
  SnapshotSchedule() = default;
  // The requested strains and the regular ones up to `final_strain`, merged by their label, each
  // clipped to `final_strain`. The plate moves at a constant speed, so ε1 grows by
  // `strain_per_step` every step and the step that reaches a target is known in advance: its
  // k-step windows start k steps before it.
  SnapshotSchedule(const OutputSpec& output, double final_strain, double strain_per_step);

  // After a step (and at ε1 = 0): starts the windows that begin at this strain or step, then calls
  // `write` for every target reached and releases its windows' positions.
  // `position` is asked only at the steps a window starts (a distributed run gathers them then).
  void advance(double eps1, std::int64_t step, const std::function<const Vec3Array&()>& position,
               const std::function<void(const SnapshotTarget&)>& write);
  void advance(double eps1, std::int64_t step, const Vec3Array& position, const std::function<void(const SnapshotTarget&)>& write) {
    advance(eps1, step, [&]() -> const Vec3Array& { return position; }, write);
  }
  // At the end of the run: writes the targets whose window started but whose strain rounding left
  // a hair above the last strain reached.
  void finish(const std::function<void(const SnapshotTarget&)>& write);

  const std::vector<SnapshotTarget>& targets() const { return targets_; }

  // For checkpoints: the targets with their state and captured positions.
  void save(ArchiveWriter& w) const;
  void load(ArchiveReader& r);

 private:
  void complete(SnapshotTarget& t, const std::function<void(const SnapshotTarget&)>& write);
  std::vector<SnapshotTarget> targets_;
};

}  // namespace gh::scenario
