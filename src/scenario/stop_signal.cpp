#include "scenario/stop_signal.hpp"

#include <atomic>
#include <csignal>

namespace gh::scenario {

namespace {
std::atomic<int> g_stop_signal{0};
extern "C" void on_stop_signal(int sig) { g_stop_signal.store(sig, std::memory_order_relaxed); }
}  // namespace

int pending_stop_signal() { return g_stop_signal.load(std::memory_order_relaxed); }

struct StopSignalHandlers::Saved {
  struct sigaction old_int {}, old_term {};
};

StopSignalHandlers::StopSignalHandlers() : saved_(new Saved) {
  g_stop_signal.store(0);
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &sa, &saved_->old_int);
  sigaction(SIGTERM, &sa, &saved_->old_term);
}

StopSignalHandlers::~StopSignalHandlers() {
  sigaction(SIGINT, &saved_->old_int, nullptr);
  sigaction(SIGTERM, &saved_->old_term, nullptr);
  delete saved_;
}

}  // namespace gh::scenario
