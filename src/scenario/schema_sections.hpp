#pragma once
// The scenario-file keys that every test reads the same way (core/schema.hpp visitors): the
// engine's, the watchdog's and the run control's (progress lines, checkpoints). One place, so the
// compression tests and the passive wall test cannot drift apart. V: a schema visitor; the
// structs const or not.
#include <limits>

#include "core/schema.hpp"
#include "scenario/scenario.hpp"

namespace gh::scenario {

template <class V, class E>
void engine_fields(V& v, E& e) {
  using schema::Key;
  v.number(Key{"time_step_factor", "-", "dt = factor·R_min·sqrt(ρ/E_c)", Range::open_closed(0.0, 1.0)}, e.time_step_factor);
  v.number(Key{"damping", "-", "α, Cundall's local damping (eq. 8)", Range::half_open(0.0, 1.0)}, e.damping);
}

template <class V, class W>
void watchdog_fields(V& v, W& w) {
  using schema::Key;
  using schema::OnResume;
  v.number(Key{"max_overlap", "-", "an overlap beyond this fraction of the smaller radius stops the run", Range::open(0.0, 1.0), OnResume::free},
           w.max_overlap);
  v.number(Key{"max_kinetic_ratio", "-", "kinetic energy above this multiple of the elastic energy stops the run", Range::positive(), OnResume::free},
           w.max_kinetic_ratio);
}

// In the [output] section: progress_seconds, checkpoint_seconds, checkpoint_steps.
template <class V, class O>
void run_control_fields(V& v, O& o) {
  using schema::Key;
  using schema::OnResume;
  v.number(Key{"progress_seconds", "s", "a progress line every this many seconds", Range::positive(), OnResume::free}, o.progress_seconds);
  v.number(Key{"checkpoint_seconds", "s", "a checkpoint every this many seconds of wall time (0: not by time)", Range::non_negative(), OnResume::free},
           o.checkpoint_seconds);
  v.integer(Key{"checkpoint_steps", "steps", "a checkpoint every this many steps (0: not by steps)", Range::closed(0, std::numeric_limits<double>::infinity()),
                OnResume::free},
            o.checkpoint_steps);
}

}  // namespace gh::scenario
