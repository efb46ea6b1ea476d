#!/usr/bin/env bash
# Start-up work-precision: the error of sigma/(G0 gamma) at the log-spaced output strains against a
# run at rtol 1e-10, against wall time, for rtol 1e-4 ... 1e-9, at three strain rates, for CVODE's
# BDF (default) and ARKODE's ESDIRK; velocity Verlet at dt = 0.03 (near its stability limit) where
# the run is short enough, and otherwise its cost estimated from its measured cost per step (said
# so in the table). N = 256, p = 1e-3, prepare --seed 1. Runs one after another.
# Usage: benchmarks/startup_work_precision.sh [build/jamrheo] [out/startup_wp]   (about 10 minutes)
set -euo pipefail
J=$(realpath "${1:-build/jamrheo}")
out=${2:-out/startup_wp}
mkdir -p "$out"
cd "$out"
[ -f p.h5 ] || "$J" prepare --N 256 --pressure 1e-3 --seed 1 -o p.h5 >/dev/null
echo "| gamma_dot | to gamma | integrator | rtol / dt | events | steps | wall (s) | error of sigma/(G0 gamma), max | median |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
row() {  # row FILE REF GDOT GMAX LABEL SETTING [ESTIMATE_STEPS]
  /usr/bin/python3 - "$@" <<'EOP'
import sys, h5py, numpy as np
f, ref = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
a, b = f["/startup/sigma_over_G0_gamma"][()], ref["/startup/sigma_over_G0_gamma"][()]
n = min(len(a), len(b))
rel = np.abs(a[:n] - b[:n]) / np.abs(b[:n])
s, su = f["/solver"].attrs, f["/startup"].attrs
steps = int(s["steps"]) if s["verlet_steps"] == 0 else int(s["verlet_steps"])
wall = f"{su['wall_seconds']:.2f}"
if len(sys.argv) > 7:  # Verlet estimate: the steps of the whole run times the measured cost per step
    total = float(sys.argv[7])
    wall = f"≈ {su['wall_seconds'] / steps * total:.0f} (estimate: {total:.2g} steps at the measured {1e6 * su['wall_seconds'] / steps:.1f} µs/step)"
    steps = f"{total:.2g}"
print(f"| {sys.argv[3]} | {sys.argv[4]} | {sys.argv[5]} | {sys.argv[6]} | {len(f['/events/t'])} | {steps} | {wall} | "
      f"{rel.max():.1e} | {np.median(rel):.1e} |")
EOP
}
for spec in "1e-6 1e-2" "1e-8 1e-3" "1e-10 1e-4"; do
  set -- $spec
  gd=$1 gm=$2
  flags="--gamma-dot $gd --gamma-max $gm --gamma-min 1e-6 --checkpoint-interval 0"
  ref="ref_g$gd.h5"
  [ -f "$ref" ] || "$J" startup p.h5 $flags --rtol 1e-10 -o "$ref" >/dev/null
  for integ in cvode esdirk; do
    for r in 1e-4 1e-5 1e-6 1e-7 1e-8 1e-9; do
      f="wp_g${gd}_${integ}_r$r.h5"
      [ -f "$f" ] || "$J" startup p.h5 $flags --integrator $integ --rtol $r -o "$f" >/dev/null
      row "$f" "$ref" "$gd" "$gm" "$integ" "$r"
    done
  done
  f="wp_g${gd}_verlet.h5"
  t_end=$(/usr/bin/python3 -c "print($gm / $gd)")
  steps=$(/usr/bin/python3 -c "print(int($t_end / 0.03))")
  if [ "$gd" = "1e-6" ]; then
    [ -f "$f" ] || "$J" startup p.h5 $flags --integrator verlet --dt 0.03 -o "$f" >/dev/null
    row "$f" "$ref" "$gd" "$gm" verlet 0.03
  else
    # The first 1e5 steps, for the cost per step; the error is not measured.
    g_short=$(/usr/bin/python3 -c "print(3000.0 * $gd)")
    [ -f "$f" ] || "$J" startup p.h5 --gamma-dot $gd --gamma-max $g_short --gamma-min $(/usr/bin/python3 -c "print(30.0 * $gd)") --integrator verlet --dt 0.03 --checkpoint-interval 0 -o "$f" >/dev/null
    /usr/bin/python3 - "$f" "$gd" "$gm" "$steps" <<'EOP'
import sys, h5py
f = h5py.File(sys.argv[1], "r")
su, s = f["/startup"].attrs, f["/solver"].attrs
per = su["wall_seconds"] / s["verlet_steps"]
print(f"| {sys.argv[2]} | {sys.argv[3]} | verlet | 0.03 | – | {float(sys.argv[4]):.2g} | ≈ {per * float(sys.argv[4]):.0f} "
      f"(estimate: {float(sys.argv[4]):.2g} steps at the measured {1e6 * per:.1f} µs/step; error not measured) | – | – |")
EOP
  fi
done
