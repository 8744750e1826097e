// SEABED_CHECK (description/check.cc): nothing when the condition holds; when
// it does not, the process stops (also in a release build) and says which
// condition, in which file and line.

#include "description/check.h"

#include <gtest/gtest.h>

namespace seabed {
namespace {

int evaluations = 0;
bool counted(bool value) {
  ++evaluations;
  return value;
}

TEST(Check, AHoldingConditionIsEvaluatedOnceAndDoesNothing) {
  evaluations = 0;
  SEABED_CHECK(counted(true));
  EXPECT_EQ(evaluations, 1);
}

TEST(CheckDeathTest, ABrokenInvariantAbortsWithItsConditionFileAndLine) {
  const int size = 3;
  EXPECT_DEATH(SEABED_CHECK(size == 4),
               "internal invariant failed: size == 4 \\(.*check_test\\.cc:[0-9]+\\); stopping rather than computing on");
}

TEST(CheckDeathTest, StaysInABuildWithoutAsserts) {
  // NDEBUG or not: SEABED_CHECK is not assert.
  EXPECT_DEATH(SEABED_CHECK(false), "internal invariant failed: false");
}

}  // namespace
}  // namespace seabed
