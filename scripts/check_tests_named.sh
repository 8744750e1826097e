#!/bin/sh
# Tests mirror the sources (docs/architecture.md, "Tests"): every .cc of the
# C++ layers below the server (app/, control/, description/, engine/,
# safety/) has a test file named after it, NAME.cc -> tests/*/NAME_test.cc,
# which a tests/*/CMakeLists.txt compiles. Lists the sources that have none.
#   scripts/check_tests_named.sh [SOURCE_ROOT]
# Exit 0: every source has its test file; 1: some have none.
root=${1:-$(dirname "$0")/..}
cd "$root" || exit 2
missing=0
for source in app/*.cc control/*.cc description/*.cc engine/*.cc safety/*.cc; do
  name=$(basename "$source" .cc)
  found=""
  for test in tests/*/"${name}_test.cc"; do
    [ -f "$test" ] || continue
    # Compiled: named in the CMakeLists.txt of its folder.
    if grep -qw "${name}_test.cc" "$(dirname "$test")/CMakeLists.txt"; then found=$test; fi
  done
  if [ -z "$found" ]; then
    echo "$source: no tests/*/${name}_test.cc in a test executable"
    missing=1
  fi
done
[ "$missing" -eq 0 ] && echo "every source of app/, control/, description/, engine/ and safety/ has its test file"
exit "$missing"
