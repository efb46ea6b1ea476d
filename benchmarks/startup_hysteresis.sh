#!/usr/bin/env bash
# Slow start-up with the hysteresis of the contact modes (key `hysteresis`, in units of atol):
# crossings, restarts, steps, setups and wall time per physical contact change, and the stress
# error against an rtol 1e-10 reference without hysteresis, for hysteresis 0 (modes switch at
# delta = 0), 1, 10 and 100 at rtol 1e-6 and 1e-8.
# Part A: N = 256, p = 1e-3 (prepare --seed 1), gamma_dot = 1e-10 to gamma = 1e-3 (a minute).
# Part B (with --long): N = 1024, p = 1e-4 (seed 1), gamma_dot = 1e-10 to gamma = 0.01 at
# rtol 1e-6 against quasistatic shear with 600 log-spaced strains on the same packing, side by
# side (the target of the slow start-up: at most twice the quasistatic wall time).
# Part C (with --smooth-band, instead of A and B): the smooth band for grazing pairs (key
# `smooth_band`, with `reinstate_band`) on the packing of part A at rtol 1e-6 and 1e-8, and the
# start-up of part B to gamma = 5e-4 with smooth_band 0 and 3.
# Usage: benchmarks/startup_hysteresis.sh [build/jamrheo] [out/bench] [--long | --smooth-band]
set -euo pipefail
J=$(realpath "${1:-build/jamrheo}")
out=${2:-out/bench}
long=${3:-}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
cd "$out"
PY=/usr/bin/python3

table() {  # table REFERENCE FILE...: one row per file
  "$PY" - "$J" "$@" <<'EOP'
import subprocess, sys, h5py, numpy as np
J, ref, files = sys.argv[1], sys.argv[2], sys.argv[3:]
r = h5py.File(ref, "r")["/startup"]
g, sr, G0 = r["gamma"][:], r["sigma_xy"][:], r.attrs["G0"]
# The first plastic event of the reference: the first output where the stress falls.
drop = np.nonzero(np.diff(sr) < 0)[0]
first = drop[0] + 1 if len(drop) else len(sr)
print("| rtol | keys (atol) | crossings | physical changes | restarts | steps | setups | "
      "steps / change | setups / change | restarts / change | wall (s) | max err to 1st drop | max err | n_cc end (ref) |")
print("| --- " * 14 + "|")
for f in files:
    h = h5py.File(f, "r")
    s, su = h["/solver"].attrs, h["/startup"]
    meta = h["/meta"].attrs["protocol"]
    meta = meta.decode() if isinstance(meta, bytes) else meta
    keys = dict(l.split(" = ", 1) for l in meta.splitlines() if " = " in l)
    band = keys.get("smooth_band", "0")
    shown = (f"smooth_band {band}, reinstate_band {keys.get('reinstate_band', '10')}" if float(band) > 0
             else f"hysteresis {keys.get('hysteresis', '0')}")
    ep = subprocess.run([J, "events", f, "--view", "episodes", "--limit", "0"], capture_output=True, text=True).stdout
    line = [l for l in ep.splitlines() if l.startswith("# episodes:")][0]
    phys = int(line.split("# episodes:")[1].split("physical")[0])
    sig = su["sigma_xy"][:]
    m = min(len(sig), len(sr))
    err = np.abs(sig[1:m] - sr[1:m]) / (G0 * g[1:m])
    e1 = err[: max(first - 1, 1)].max()
    per = lambda x: f"{x / phys:.1f}" if phys else "–"
    print(f"| {s['rtol']:g} | {shown} | {len(h['/events/t'])} | {phys} | {int(s['restarts'])} | "
          f"{int(s['steps'])} | {int(s['linear_setups'])} | {per(s['steps'])} | {per(s['linear_setups'])} | "
          f"{per(s['restarts'])} | {su.attrs['wall_seconds']:.2f} | {e1:.1e} | {err.max():.1e} | "
          f"{su['n_cc'][-1]:.4f} ({r['n_cc'][-1]:.4f}) |")
EOP
}

echo "## N = 256, p = 1e-3, gamma_dot = 1e-10 to gamma = 1e-3"
echo
"$J" prepare --N 256 --pressure 1e-3 --seed 1 -o hy_p256.h5 --overwrite >/dev/null
"$J" startup hy_p256.h5 --gamma-dot 1e-10 --gamma-max 1e-3 --rtol 1e-10 -o hy_ref.h5 --overwrite >/dev/null
files=()
if [ "$long" = "--smooth-band" ]; then
  settings="smooth_band=0,reinstate_band=10 smooth_band=1,reinstate_band=10 smooth_band=3,reinstate_band=10 \
smooth_band=3,reinstate_band=100 smooth_band=10,reinstate_band=10 smooth_band=10,reinstate_band=100 \
smooth_band=30,reinstate_band=300"
else
  settings="hysteresis=0 hysteresis=1 hysteresis=10 hysteresis=100"
fi
for r in 1e-6 1e-8; do
  for h in $settings; do
    f="hy_r${r}_${h//,/_}.h5"
    sets=()
    for kv in ${h//,/ }; do sets+=(--set "$kv"); done
    "$J" startup hy_p256.h5 --gamma-dot 1e-10 --gamma-max 1e-3 --rtol "$r" "${sets[@]}" -o "$f" --overwrite >/dev/null
    files+=("$f")
  done
done
table hy_ref.h5 "${files[@]}"
echo
echo "Errors: max over outputs of |sigma_xy - sigma_xy(ref)| / (G0 gamma); the reference is rtol 1e-10"
echo "without hysteresis; 'to 1st drop' stops at the reference's first stress drop (first plastic event)."

if [ "$long" = "--smooth-band" ]; then
  echo
  echo "## N = 1024, p = 1e-4, gamma_dot = 1e-10, rtol 1e-6, to gamma = 5e-4"
  echo
  "$J" prepare --N 1024 --pressure 1e-4 --seed 1 -o hy_p1024.h5 --overwrite >/dev/null
  for b in 0 3; do
    "$J" startup hy_p1024.h5 --gamma-dot 1e-10 --gamma-max 5e-4 --rtol 1e-6 --set "smooth_band=$b" \
      -o "sb_long_$b.h5" --overwrite >/dev/null
  done
  "$PY" - sb_long_0.h5 sb_long_3.h5 <<'EOP'
import sys, h5py
print("| smooth_band | crossings logged | restarts | steps | setups | setup (s) | wall (s) | sigma_xy at 5e-4 |")
print("| --- | --- | --- | --- | --- | --- | --- | --- |")
for f in sys.argv[1:]:
    h = h5py.File(f, "r")
    s, su = h["/solver"].attrs, h["/startup"]
    print(f"| {f[8:-3]} | {len(h['/events/t'])} | {int(s['restarts'])} | {int(s['steps'])} | "
          f"{int(s['linear_setups'])} | {s['setup_seconds']:.1f} | {su.attrs['wall_seconds']:.1f} | {su['sigma_xy'][-1]:.7e} |")
EOP
  exit 0
fi
[ "$long" = "--long" ] || exit 0
echo
echo "## N = 1024, p = 1e-4, gamma_dot = 1e-10 to gamma = 0.01, rtol 1e-6, against quasistatic shear"
echo
"$J" prepare --N 1024 --pressure 1e-4 --seed 1 -o hy_p1024.h5 --overwrite >/dev/null
t0=$(date +%s.%N)
"$J" quasistatic hy_p1024.h5 --schedule log --gamma-min 1e-9 --gamma-max 1e-2 --steps 600 -o hy_qs.h5 --overwrite >/dev/null
t1=$(date +%s.%N)
"$J" startup hy_p1024.h5 --gamma-dot 1e-10 --gamma-max 0.01 --rtol 1e-6 --set hysteresis=10 -o hy_long.h5 --overwrite >/dev/null
t2=$(date +%s.%N)
"$PY" - "$t0" "$t1" "$t2" hy_long.h5 <<'EOP'
import sys, h5py
t0, t1, t2 = map(float, sys.argv[1:4])
h = h5py.File(sys.argv[4], "r")
s = h["/solver"].attrs
print("| run | wall (s) | ratio to quasistatic | crossings | restarts | steps | setups |")
print("| --- | --- | --- | --- | --- | --- | --- |")
print(f"| quasistatic, 600 log-spaced strains | {t1 - t0:.1f} | 1 | | | | |")
print(f"| start-up, hysteresis 10 | {t2 - t1:.1f} | {(t2 - t1) / (t1 - t0):.2f} | {len(h['/events/t'])} | "
      f"{int(s['restarts'])} | {int(s['steps'])} | {int(s['linear_setups'])} |")
EOP
