#!/usr/bin/env bash
# Cost of contact events in slow start-up: events, steps and linear-solver setups per event, and
# wall time, for the runs that show where the time goes (N = 256; prepare --seed 1).
# Usage: benchmarks/startup_events.sh [build/jamrheo] [out/bench]   (about a minute and a half on one core)
set -euo pipefail
J=$(realpath "${1:-build/jamrheo}")
out=${2:-out/bench}
mkdir -p "$out"
cd "$out"
"$J" prepare --N 256 --pressure 1e-3 --seed 1 -o se_p1e-3.h5 --overwrite >/dev/null
"$J" prepare --N 256 --pressure 3.16e-4 --seed 1 -o se_p3e-4.h5 --overwrite >/dev/null
echo "| packing | gamma_dot | gamma_max | rtol | events | steps | steps / event | setups / event | wall (s) |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
run() {  # run PACKING GAMMA_DOT GAMMA_MAX RTOL
  local f="se_$(basename "$1" .h5)_g$2_r$4.h5"
  "$J" startup "$1" --gamma-dot "$2" --gamma-max "$3" --rtol "$4" -o "$f" --overwrite >/dev/null
  /usr/bin/python3 - "$f" "$1" "$2" "$3" "$4" <<'EOP'
import sys, h5py
f = h5py.File(sys.argv[1], "r")
s, su = f["/solver"].attrs, f["/startup"].attrs
ev = len(f["/events/t"])
per = lambda x: f"{x / ev:.1f}" if ev else "–"
print(f"| {sys.argv[2]} | {sys.argv[3]} | {sys.argv[4]} | {sys.argv[5]} | {ev} | {int(s['steps'])} | "
      f"{per(s['steps'])} | {per(s['linear_setups'])} | {su['wall_seconds']:.2f} |")
EOP
}
for r in 1e-6 1e-8 1e-10; do run se_p1e-3.h5 1e-9 1e-3 $r; done
for r in 1e-6 1e-8; do run se_p3e-4.h5 1e-10 2e-3 $r; done
