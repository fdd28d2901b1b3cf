#pragma once
// SIGINT / SIGTERM during a run (docs/reliability.md): the handler only raises a flag (all a
// signal handler may safely do); a run's loop looks at it after every step, writes a checkpoint
// and stops with Stopped. SA_RESETHAND: a second signal takes the default action, so a second
// Ctrl-C still kills a run that does not react.
namespace gh::scenario {

// The signal caught since the handlers were installed (SIGINT or SIGTERM), 0 if none.
int pending_stop_signal();

// Installs the handlers for its lifetime (clearing the flag) and restores the previous ones.
class StopSignalHandlers {
 public:
  StopSignalHandlers();
  ~StopSignalHandlers();
  StopSignalHandlers(const StopSignalHandlers&) = delete;
  StopSignalHandlers& operator=(const StopSignalHandlers&) = delete;

 private:
  struct Saved;
  Saved* saved_;
};

}  // namespace gh::scenario
