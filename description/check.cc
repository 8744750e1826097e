#include "description/check.h"

#include <cstdio>
#include <cstdlib>

namespace seabed {

void check_failed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "seabed: internal invariant failed: %s (%s:%d); stopping rather than computing on\n",
               condition, file, line);
  std::fflush(stderr);
  std::abort();
}

}  // namespace seabed
