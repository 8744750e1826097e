#include "app/interrupt.h"

#include <atomic>

namespace seabed {
namespace {

// A lock-free atomic is safe to store from a signal handler (like a volatile
// sig_atomic_t) and also to read from the sweep's worker threads.
std::atomic<std::sig_atomic_t> g_signal{0};
static_assert(std::atomic<std::sig_atomic_t>::is_always_lock_free);

void on_signal(int signal_number) { g_signal = static_cast<std::sig_atomic_t>(signal_number); }

}  // namespace

InterruptGuard::InterruptGuard() {
  g_signal = 0;
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &action, &previous_int_);
  sigaction(SIGTERM, &action, &previous_term_);
}

InterruptGuard::~InterruptGuard() {
  sigaction(SIGINT, &previous_int_, nullptr);
  sigaction(SIGTERM, &previous_term_, nullptr);
}

int InterruptGuard::signal_received() { return g_signal; }

}  // namespace seabed
