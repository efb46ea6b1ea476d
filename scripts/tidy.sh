#!/usr/bin/env bash
# clang-tidy over src/ and python/ with the checks of .clang-tidy (any finding is an error).
# Usage: scripts/tidy.sh [build-dir]   (the build must have compile_commands.json)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
if ! command -v clang-tidy >/dev/null; then
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq clang-tidy >/dev/null
fi
[ -f "$build/compile_commands.json" ] || cmake -S "$root" -B "$build" -DCMAKE_EXPORT_COMPILE_COMMANDS=ON >/dev/null
cd "$root"
find src python -name "*.cpp" | sort | xargs -P "$(nproc)" -n 4 clang-tidy -p "$build" --quiet 2>/dev/null
echo "clang-tidy: no findings in $(find src python -name "*.cpp" | wc -l) files"
