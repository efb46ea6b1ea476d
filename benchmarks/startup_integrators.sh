#!/usr/bin/env bash
# Slow start-up with contact events: CVODE's BDF (the default, a restart at order 1 at every
# event) against ARKODE's ESDIRK (integrator = esdirk: a restart keeps the step size), at N = 256
# and N = 1024. Per run: events, steps and linear-solver setups per event, seconds in setups
# (factorisations), wall, the error of G_r against a BDF run at a tighter rtol (largest
# |G_r - G_r,ref| over the outputs relative to the largest |G_r,ref|, and the median relative
# error), and where the steps go: the median number of steps between two events, and the steps
# per decade of the time between them (steps ~ a log10(gap / 0.01 tau0)). Runs one after another.
# Usage: benchmarks/startup_integrators.sh [build/jamrheo] [out/integrators]   (about 10 minutes)
set -euo pipefail
J=$(realpath "${1:-build/jamrheo}")
out=${2:-out/integrators}
mkdir -p "$out"
cd "$out"
[ -f p256_1e-3.h5 ] || "$J" prepare --N 256 --pressure 1e-3 --seed 1 -o p256_1e-3.h5 >/dev/null
[ -f p256_3e-4.h5 ] || "$J" prepare --N 256 --pressure 3.16e-4 --seed 1 -o p256_3e-4.h5 >/dev/null
[ -f p1024_1e-4.h5 ] || "$J" prepare --N 1024 --pressure 1e-4 --seed 1 -o p1024_1e-4.h5 >/dev/null
echo "| run | integrator | rtol | events | steps / event | setups / event | setup s | wall (s) | G_r error, max | median | median steps between events | steps per decade of the gap |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
case_() {  # case_ NAME PACKING REF_RTOL "START-UP FLAGS" RTOL...
  local name=$1 p=$2 rr=$3 flags=$4
  shift 4
  [ -f "ref_$name.h5" ] || "$J" startup "$p" $flags --rtol "$rr" --checkpoint-interval 0 -o "ref_$name.h5" >/dev/null
  for r in "$@"; do
    for integ in cvode esdirk; do
      f="${name}_${integ}_r$r.h5"
      [ -f "$f" ] || "$J" startup "$p" $flags --rtol "$r" --integrator $integ --checkpoint-interval 0 -o "$f" >/dev/null
      /usr/bin/python3 - "$f" "ref_$name.h5" "$name" "$integ" "$r" <<'EOP'
import sys, h5py, numpy as np
f, ref = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
s, su, e = f["/solver"].attrs, f["/startup"].attrs, f["/events"]
ev = len(e["t"])
a, b = f["/startup/G_r"][()], ref["/startup/G_r"][()]
n = min(len(a), len(b))
err = np.max(np.abs(a[:n] - b[:n])) / np.max(np.abs(b[:n]))
med = np.median(np.abs(a[1:n] - b[1:n]) / np.abs(b[1:n]))
t, st = e["t"][()], e["steps"][()]
gap, dst = np.diff(t), np.diff(st)
m = gap > 1.0
slope = np.polyfit(np.log10(gap[m] / 0.01), dst[m], 1)[0] if m.sum() > 3 else float("nan")
per = lambda x: f"{x / ev:.1f}" if ev else "–"
print(f"| {sys.argv[3]} | {sys.argv[4]} | {sys.argv[5]} | {ev} | {per(s['steps'])} | {per(s['linear_setups'])} | "
      f"{s['setup_seconds']:.1f} | {su['wall_seconds']:.1f} | {err:.1e} | {med:.1e} | {np.median(dst):.0f} | {slope:.1f} |")
EOP
    done
  done
}
case_ "N256 p1e-3 g1e-9 to 1e-3" p256_1e-3.h5 1e-10 "--gamma-dot 1e-9 --gamma-max 1e-3" 1e-6 1e-8
case_ "N256 p3.16e-4 g1e-10 to 2e-3" p256_3e-4.h5 1e-10 "--gamma-dot 1e-10 --gamma-max 2e-3" 1e-6 1e-8
case_ "N1024 p1e-4 g1e-10 to 3e-5" p1024_1e-4.h5 1e-8 "--gamma-dot 1e-10 --gamma-max 3e-5" 1e-6 1e-7
