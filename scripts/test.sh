#!/usr/bin/env bash
# The whole test suite: installs packages, builds, runs the unit, command-line, fault and
# regression tests and clang-tidy (.clang-tidy), then builds again with AddressSanitizer + UndefinedBehaviorSanitizer and runs the unit tests there.
# Long physics validations are opt-in: ctest --test-dir build -L validation. The fault-injection
# test (label faults) runs in the first build only: under the sanitizers it is slow and tests
# nothing the sanitizers add; so does the regression tier (its reference numbers are the
# Release build's).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh" "$root/build"
ctest --test-dir "$root/build" -LE validation --output-on-failure
"$root/scripts/tidy.sh" "$root/build"

"$root/scripts/setup.sh" "$root/build-asan" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DJAMRHEO_SANITIZE=ON
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir "$root/build-asan" -LE "validation|faults|reference|catalogue" --output-on-failure
