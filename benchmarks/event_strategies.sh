#!/usr/bin/env bash
# Event-handling strategies in slow start-up, against the default (a BDF restart at every root):
# events, steps and linear-solver setups per event, wall time, and the error of G_r = sigma/gamma
# against a run at rtol 1e-10 with the default (the largest |G_r - G_r,ref| over the log-spaced
# outputs relative to the largest |G_r,ref|, and the median relative error over the outputs),
# and n_cc at the end. N = 256, prepare --seed 1.
# Usage: benchmarks/event_strategies.sh [build/jamrheo] [out/strategies]   (about 15 minutes on one core)
set -euo pipefail
J=$(realpath "${1:-build/jamrheo}")
out=${2:-out/strategies}
mkdir -p "$out"
cd "$out"
[ -f p1e-3.h5 ] || "$J" prepare --N 256 --pressure 1e-3 --seed 1 -o p1e-3.h5 >/dev/null
[ -f p3e-4.h5 ] || "$J" prepare --N 256 --pressure 3.16e-4 --seed 1 -o p3e-4.h5 >/dev/null
declare -A RUN=([p1e-3]="--gamma-dot 1e-9 --gamma-max 1e-3" [p3e-4]="--gamma-dot 1e-10 --gamma-max 2e-3")
declare -a NAMES=("restart (default)" "continue, tol 1" "target + continue, tol 1" "esdirk 3" "esdirk 4"
  "pcg" "pcg, setup_delta_gamma 2" "ldlt, setup_delta_gamma 2" "grazing after 2 crossings")
declare -a OPTS=("" "--event-continue-tol 1" "--event-targeting true --event-continue-tol 1"
  "--integrator esdirk --max-order 3" "--integrator esdirk --max-order 4" "--linear-solver pcg"
  "--linear-solver pcg --setup-delta-gamma 2" "--setup-delta-gamma 2" "--max-pair-events 2")
echo "| packing | rtol | strategy | events | steps / event | setups / event | Newton failures | wall (s) | G_r error, max | G_r error, median | n_cc end |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for p in p1e-3 p3e-4; do
  [ -f "ref_$p.h5" ] || "$J" startup "$p.h5" ${RUN[$p]} --rtol 1e-10 -o "ref_$p.h5" >/dev/null
  for r in 1e-6 1e-8; do
    for k in "${!NAMES[@]}"; do
      f="run_${p}_r${r}_$k.h5"
      [ -f "$f" ] || "$J" startup "$p.h5" ${RUN[$p]} --rtol "$r" ${OPTS[$k]} -o "$f" >/dev/null || true
      /usr/bin/python3 - "$f" "ref_$p.h5" "$p" "$r" "${NAMES[$k]}" <<'EOP'
import sys, h5py, numpy as np
f, ref = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
s, su = f["/solver"].attrs, f["/startup"].attrs
ev = len(f["/events/t"])
a, b = f["/startup/G_r"][()], ref["/startup/G_r"][()]
n = min(len(a), len(b))
err = np.max(np.abs(a[:n] - b[:n])) / np.max(np.abs(b[:n]))
med = np.median(np.abs(a[1:n] - b[1:n]) / np.abs(b[1:n]))
nm, nb = f["/startup/n_make"][-1], f["/startup/n_break"][-1]
ncc = (nm + nb) / f["/packing/radius"].shape[0]
per = lambda x: f"{x / ev:.1f}" if ev else "–"
print(f"| {sys.argv[3]} | {sys.argv[4]} | {sys.argv[5]} | {ev} | {per(s['steps'])} | {per(s['linear_setups'])} | "
      f"{int(s['nonlinear_failures'])} | {su['wall_seconds']:.2f}{'' if su['status'] == 'finished' else ' (' + su['status'] + ')'} | {err:.1e} | {med:.1e} | {ncc:.4f} |")
EOP
    done
  done
done
