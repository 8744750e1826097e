// InterruptGuard (app/interrupt.cc): SIGINT and SIGTERM set the flag the run
// loops poll instead of ending the process; the flag starts clear; the
// previous handlers come back with the guard's end.

#include "app/interrupt.h"

#include <gtest/gtest.h>

#include <csignal>

namespace seabed {
namespace {

int seen = 0;
void count_signal(int signal_number) { seen = signal_number; }

TEST(InterruptGuard, ASignalSetsTheFlagInsteadOfEndingTheProcess) {
  for (const int signal_number : {SIGINT, SIGTERM}) {
    InterruptGuard guard;
    EXPECT_EQ(InterruptGuard::signal_received(), 0);
    ASSERT_EQ(std::raise(signal_number), 0);
    EXPECT_EQ(InterruptGuard::signal_received(), signal_number);
  }
}

TEST(InterruptGuard, PutsThePreviousHandlersBack) {
  struct sigaction mine {};
  mine.sa_handler = count_signal;
  struct sigaction before {};
  ASSERT_EQ(::sigaction(SIGTERM, &mine, &before), 0);
  {
    InterruptGuard guard;
    std::raise(SIGTERM);
    EXPECT_EQ(seen, 0);  // the guard's handler took it
  }
  std::raise(SIGTERM);
  EXPECT_EQ(seen, SIGTERM);
  ::sigaction(SIGTERM, &before, nullptr);
}

TEST(InterruptGuard, TheExitCodeOfAStoppedCommandIsTheShells) { EXPECT_EQ(kInterruptedExitCode, 128 + SIGINT); }

}  // namespace
}  // namespace seabed
