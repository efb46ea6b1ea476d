#!/usr/bin/env bash
# The whole test suite: installs packages, builds, runs the unit and command-line tests, then
# builds again with AddressSanitizer + UndefinedBehaviorSanitizer and runs the unit tests there.
# Long physics validations are opt-in: ctest --test-dir build -L validation.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh" "$root/build"
ctest --test-dir "$root/build" -LE validation --output-on-failure

"$root/scripts/setup.sh" "$root/build-asan" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DJAMRHEO_SANITIZE=ON
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir "$root/build-asan" -LE validation --output-on-failure
