#!/usr/bin/env bash
# Fuzzing (opt-in): builds the libFuzzer targets of tests/fuzz/ with clang, ASan and UBSan in
# build-fuzz/, then fuzzes each for SECONDS (default 600) from its seed corpus, two at a time.
# Crashes land in out/fuzz/<target>/; copy each into tests/fuzz/regressions/<target>/ once fixed,
# where the normal test suite replays it.
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-600}
shift || true
packages=(clang-14 libclang-rt-14-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq "${missing[@]}" >/dev/null
fi
CC=clang-14 CXX=clang++-14 "$root/scripts/setup.sh" "$root/build-fuzz" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DJAMRHEO_SANITIZE=ON -DJAMRHEO_FUZZ=ON -DJAMRHEO_BUILD_TESTS=OFF

targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for f in "$root"/tests/fuzz/fuzz_*.cpp; do targets+=("$(basename "$f" .cpp)"); done
fi
run_one() {
  local t=$1 out="$root/out/fuzz/$1"
  mkdir -p "$out/corpus" "$out/crashes"
  cp -n "$root/tests/fuzz/seeds/$t/"* "$out/corpus/" 2>/dev/null || true
  local started=$(date +%s)
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions="$root/tests/fuzz/lsan.supp" \
    "$root/build-fuzz/$t" -fork=1 -ignore_timeouts=1 -ignore_crashes=1 -ignore_ooms=1 -max_total_time="$seconds" -timeout=30 -rss_limit_mb=4096 \
    -artifact_prefix="$out/crashes/" "$out/corpus" >"$out/log.txt" 2>&1 || true
  local runs
  runs=$(grep -oE "^#[0-9]+" "$out/log.txt" | tail -1 | tr -d '#' || true)
  echo "$t: $(($(date +%s) - started)) s, ${runs:-?} inputs, corpus $(ls "$out/corpus" | wc -l)," \
    "findings $(ls "$out/crashes" | wc -l) (in $out/crashes)"
}
pids=()
for t in "${targets[@]}"; do
  run_one "$t" &
  pids+=($!)
  if [ ${#pids[@]} -ge 2 ]; then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
done
wait
