#pragma once
// Counts heap allocations on this thread's watch, for the tests that the
// control-rate path does not allocate. Link
// tests/support/allocation_counter.cc into the test binary; it interposes
// glibc's malloc family (Eigen allocates with malloc, not operator new). Under
// sanitizers, which interpose malloc themselves, counting is unavailable.

namespace seabed::testing {

class AllocationCounter {
 public:
  static bool available();
  AllocationCounter();   // starts counting
  ~AllocationCounter();  // stops
  long stop();           // stops and returns the count
};

}  // namespace seabed::testing
