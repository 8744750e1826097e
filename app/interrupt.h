#pragma once
// Ctrl-C and SIGTERM for the headless commands: the handler only sets a flag,
// which the run loops check between control periods, so a run stops at a
// period boundary and what it recorded is written as usual. The handlers reset
// themselves (SA_RESETHAND): a second signal ends the process at once.

#include <csignal>

namespace seabed {

class InterruptGuard {
 public:
  // Installs the handlers for SIGINT and SIGTERM and clears the flag;
  // the destructor puts the previous handlers back.
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  // The signal received since construction; 0: none.
  static int signal_received();

 private:
  struct sigaction previous_int_ {};
  struct sigaction previous_term_ {};
};

// Exit code of a command stopped by a signal (the shell's 128 + SIGINT).
inline constexpr int kInterruptedExitCode = 130;

}  // namespace seabed
