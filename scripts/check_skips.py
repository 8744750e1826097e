#!/usr/bin/env python3
"""Lists every skipped test of a ctest run, with its reason, and fails on any
skip whose reason is not allowed: coverage that silently vanishes (a missing
Chromium, a GTEST_SKIP that spread) must fail CI, not leave it green.

    check_skips.py JUNIT [--allow REASON]...

JUNIT is ctest's --output-junit file (scripts/test.sh writes
BUILD/ctest-junit.xml). A skip is allowed when its reason contains one of the
--allow texts; with none given, every skip fails. Exit 0: no skip or only
allowed ones; 1: a skip that is not allowed; 2: no such file, or no tests in it.
"""

import argparse
import re
import sys
import xml.etree.ElementTree as ElementTree


def skip_reason(output):
    """The reason a test gave for its skip, from its output."""
    lines = output.splitlines()
    for i, line in enumerate(lines):
        # GTEST_SKIP() << "why": "file.cc:NN: Skipped" and the message below it.
        if re.search(r": Skipped$", line.strip()):
            rest = [l.strip() for l in lines[i + 1:] if l.strip() and not l.startswith("[")]
            return rest[0] if rest else "(GTEST_SKIP without a message)"
        # The browser test's exit 77.
        if line.startswith("SKIP: "):
            return line[len("SKIP: "):].strip()
    return "(no reason in the test's output)"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("junit")
    parser.add_argument("--allow", action="append", default=[], metavar="REASON")
    args = parser.parse_args()
    try:
        root = ElementTree.parse(args.junit).getroot()
    except (OSError, ElementTree.ParseError) as error:
        print(f"check_skips: {args.junit}: {error}", file=sys.stderr)
        return 2
    cases = root.iter("testcase")
    total, skipped = 0, []
    for case in cases:
        total += 1
        if case.get("status") == "notrun" or case.find("skipped") is not None:
            out = case.find("system-out")
            skipped.append((case.get("name"), skip_reason(out.text if out is not None and out.text else "")))
    if total == 0:
        print(f"check_skips: {args.junit} holds no test results", file=sys.stderr)
        return 2
    unknown = [(name, why) for name, why in skipped if not any(a in why for a in args.allow)]
    print(f"check_skips: {total} tests, {len(skipped)} skipped, {len(unknown)} of them not allowed")
    for name, why in skipped:
        verdict = "not allowed" if (name, why) in unknown else "allowed"
        print(f"  skipped ({verdict}): {name}: {why}")
    return 1 if unknown else 0


if __name__ == "__main__":
    sys.exit(main())
