#!/bin/sh
# Tests mirror the sources (docs/architecture.md, "Tests"): every .cc of the
# C++ layers and tools (app/, cli/, control/, description/, engine/, safety/,
# tools/, web/) has a test file named after it, NAME.cc ->
# tests/*/NAME_test.cc, which a tests/*/CMakeLists.txt compiles; or, for the
# parts of one object tested through it (the files of the server's
# Server::Impl through server_test.cc), a compiled test file whose first line
# says "// Covers: DIR/NAME.cc ...". The Python module (python/*.cc) is
# tested from Python: a tests/python/test_*.py, which pytest runs (from
# tests/python/CMakeLists.txt), whose first line says
# "# Covers: python/NAME.cc ...".
# Lists the sources that have neither.
#   scripts/check_tests_named.sh [SOURCE_ROOT]
# Exit 0: every source has its test file; 1: some have none.
root=${1:-$(dirname "$0")/..}
cd "$root" || exit 2
missing=0
for source in app/*.cc cli/*.cc control/*.cc description/*.cc engine/*.cc safety/*.cc tools/*.cc web/*.cc; do
  name=$(basename "$source" .cc)
  found=""
  for test in tests/*/"${name}_test.cc"; do
    [ -f "$test" ] || continue
    # Compiled: named in the CMakeLists.txt of its folder.
    if grep -qw "${name}_test.cc" "$(dirname "$test")/CMakeLists.txt"; then found=$test; fi
  done
  if [ -z "$found" ]; then
    for test in tests/*/*_test.cc; do
      head -n 1 "$test" | grep -q "^// Covers:.* $source\( \|\$\)" || continue
      if grep -qw "$(basename "$test")" "$(dirname "$test")/CMakeLists.txt"; then found=$test; fi
    done
  fi
  if [ -z "$found" ]; then
    echo "$source: no tests/*/${name}_test.cc in a test executable"
    missing=1
  fi
done
for source in python/*.cc; do
  [ -f "$source" ] || continue
  found=""
  for test in tests/python/test_*.py; do
    [ -f "$test" ] || continue
    head -n 1 "$test" | grep -q "^# Covers:.* $source\( \|\$\)" || continue
    # Run: tests/python/CMakeLists.txt hands its folder to pytest.
    if grep -q "pytest" tests/python/CMakeLists.txt; then found=$test; fi
  done
  if [ -z "$found" ]; then
    echo "$source: no tests/python/test_*.py that pytest runs with \"# Covers: $source\" on its first line"
    missing=1
  fi
done
[ "$missing" -eq 0 ] && echo "every source of app/, cli/, control/, description/, engine/, python/, safety/, tools/ and web/ has its test file"
exit "$missing"
