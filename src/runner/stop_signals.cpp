#include "jamrheo/runner/stop_signals.hpp"

namespace jamrheo::runner {
namespace {

volatile std::sig_atomic_t g_stop = 0;
int g_depth = 0;
extern "C" void on_stop(int sig) { g_stop = sig; }

}  // namespace

StopSignalGuard::StopSignalGuard(bool interrupt_waits) {
  if (g_depth++ == 0) g_stop = 0;
  struct sigaction sa {};
  sa.sa_handler = on_stop;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = interrupt_waits ? 0 : SA_RESTART;
  sigaction(SIGINT, &sa, &old_int_);
  sigaction(SIGTERM, &sa, &old_term_);
}

StopSignalGuard::~StopSignalGuard() {
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
  --g_depth;
}

bool StopSignalGuard::requested() { return g_stop != 0; }

void StopSignalGuard::reset_in_worker() {
  struct sigaction sa {};
  sa.sa_handler = SIG_DFL;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  g_depth = 0;
}

}  // namespace jamrheo::runner
