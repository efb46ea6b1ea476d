#!/usr/bin/env bash
# Cost growth with N: a relaxation at gamma0 = 1e-6 to t_end = 1e5 (rtol 1e-6) and, with
# --startup, a slow start-up at gamma_dot = 1e-9 to gamma = 1e-3, on harmonic packings at
# p = 1e-3 (prepare --seed 1): wall time, peak memory, factor nonzeros, setups, events.
# Usage: benchmarks/cost_growth.sh [build/jamrheo] [out/cost_growth] [--startup]
#   SIZES="256 1024 4096 16384" (the default) picks the sizes.
set -euo pipefail
J=$(realpath "${1:-build/jamrheo}")
out=${2:-out/cost_growth}
startup=${3:-}
mkdir -p "$out"
cd "$out"
row() {  # row KIND N FILE SECONDS KBYTES
  /usr/bin/python3 - "$@" <<'EOP'
import sys, h5py
kind, n, f, sec, kb = sys.argv[1:6]
h = h5py.File(f, "r")
s = h["/solver"].attrs
print(f"| {kind} | {n} | {float(sec):.1f} | {int(kb) / 1024:.0f} | {int(s['factor_nonzeros'])} | "
      f"{int(s['linear_setups'])} | {int(s['symbolic_analyses'])} | {int(s['steps'])} | {len(h['/events/t'])} |")
EOP
}
echo "| run | N | wall (s) | peak memory (MiB) | factor nonzeros | setups | symbolic analyses | steps | events |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for n in ${SIZES:-256 1024 4096 16384}; do
  [ -f "p$n.h5" ] || "$J" prepare --N "$n" --pressure 1e-3 --seed 1 -o "p$n.h5" >/dev/null
  /usr/bin/time -f "%e %M" -o t.txt "$J" relax "p$n.h5" --gamma0 1e-6 --t-end 1e5 --rtol 1e-6 -o "relax$n.h5" \
    --overwrite >/dev/null
  read -r sec kb <t.txt
  row "relaxation, gamma0 1e-6 to t 1e5" "$n" "relax$n.h5" "$sec" "$kb"
  if [ "$startup" = "--startup" ]; then
    /usr/bin/time -f "%e %M" -o t.txt "$J" startup "p$n.h5" --gamma-dot 1e-9 --gamma-max 1e-3 -o "startup$n.h5" \
      --overwrite >/dev/null
    read -r sec kb <t.txt
    row "start-up, gamma_dot 1e-9 to gamma 1e-3" "$n" "startup$n.h5" "$sec" "$kb"
  fi
done
