// InputError (description/input_error.cc): "FILE: FIELD: PROBLEM", the empty
// parts left out, and each part kept for the callers that re-frame it.

#include "description/input_error.h"

#include <gtest/gtest.h>

#include <string>

namespace seabed {
namespace {

TEST(InputError, ReadsFileFieldProblem) {
  const InputError e("scenario.json", "/physics/substeps", "expected an integer in [1, 64], got 100");
  EXPECT_STREQ(e.what(), "scenario.json: /physics/substeps: expected an integer in [1, 64], got 100");
  EXPECT_EQ(e.file(), "scenario.json");
  EXPECT_EQ(e.field(), "/physics/substeps");
  EXPECT_EQ(e.problem(), "expected an integer in [1, 64], got 100");
}

TEST(InputError, LeavesOutAnEmptyFileOrField) {
  EXPECT_STREQ(InputError("", "--shard", "expected K/M").what(), "--shard: expected K/M");
  EXPECT_STREQ(InputError("a.csv", "", "no such file").what(), "a.csv: no such file");
  EXPECT_STREQ(InputError("", "", "nothing to do").what(), "nothing to do");
}

TEST(InputError, IsARuntimeErrorForTheCatchAllOfTheCommandLine) {
  try {
    throw InputError("f", "g", "h");
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "f: g: h");
  }
}

}  // namespace
}  // namespace seabed
