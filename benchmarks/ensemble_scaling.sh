#!/usr/bin/env bash
# Parallel efficiency of `jamrheo ensemble`: the same study with 1 and 2 local workers and with 1
# and 2 MPI ranks, checking that every run gives the same per-sample results.
# Usage: benchmarks/ensemble_scaling.sh [build/jamrheo] [study.toml]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
J=${1:-$here/build/jamrheo}
S=${2:-$here/benchmarks/ensemble_bench.toml}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
run() {  # run NAME command...
  local name=$1
  shift
  local t0 t1
  t0=$(date +%s.%N)
  "$@" >"$T/$name.log" 2>&1
  t1=$(date +%s.%N)
  echo "$t1 - $t0" | bc
}
w1=$(run w1 "$J" ensemble "$S" -o "$T/w1" --workers 1)
w2=$(run w2 "$J" ensemble "$S" -o "$T/w2" --workers 2)
m1=$(run m1 mpirun -np 1 "$J" ensemble "$S" -o "$T/m1")
m2=$(run m2 mpirun -np 2 "$J" ensemble "$S" -o "$T/m2")
for d in w2 m1 m2; do
  /usr/bin/python3 "$here/tests/cli/compare_study.py" "$T/w1" "$T/$d" | tail -1 | sed "s/^/w1 vs $d: /"
done
printf '| run | wall (s) | speed-up | efficiency |\n| --- | --- | --- | --- |\n'
printf '| 1 local worker | %.1f | 1 | 1 |\n' "$w1"
printf '| 2 local workers | %.1f | %.2f | %.2f |\n' "$w2" "$(echo "$w1 / $w2" | bc -l)" "$(echo "$w1 / (2 * $w2)" | bc -l)"
printf '| 1 MPI rank | %.1f | 1 | 1 |\n' "$m1"
printf '| 2 MPI ranks | %.1f | %.2f | %.2f |\n' "$m2" "$(echo "$m1 / $m2" | bc -l)" "$(echo "$m1 / (2 * $m2)" | bc -l)"
