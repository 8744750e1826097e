#pragma once
// Invariants that stay checked in release builds. SEABED_CHECK(condition)
// is for what the code relies on and a caller could break: a size that must
// match, a solver that must succeed, a state that must hold. Its failure
// would give wrong physics without a word (an Eigen read past an end, a
// dynamics term left stale), so it aborts with the condition, the file and
// the line instead. Bad input never gets here: the loaders refuse it first
// with an InputError (the error tiers of docs/architecture.md). The cost is a
// compare and a branch the predictor takes every time; `assert` stays for
// checks too costly to keep.

namespace seabed {

[[noreturn]] void check_failed(const char* condition, const char* file, int line);

}  // namespace seabed

#define SEABED_CHECK(condition)                                        \
  do {                                                                 \
    if (!(condition)) ::seabed::check_failed(#condition, __FILE__, __LINE__); \
  } while (false)
