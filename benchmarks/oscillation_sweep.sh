#!/usr/bin/env bash
# A frequency sweep in the time domain, 10 frequencies omega = 1e-9 ... 1 per tau0 (one a decade)
# x 5 cycles at N = 256, p = 1e-3, gamma0 = 1e-6, with CVODE (the default integrator), against
# velocity Verlet at its stability limit (dt = 0.03 tau0), timed over two whole cycles at omega =
# 1 and 1e-2 in the same run and extrapolated to the others by its step count, 5 cycles x 2 pi /
# (omega dt); the second cycle's G' and G'' of both against each other at omega = 1e-2. Per frequency: CVODE's steps, steps per cycle, contact events and wall seconds; its
# G' and G'' of the last cycle against G* of the linearised dynamics; Verlet's steps and seconds.
# Usage: benchmarks/oscillation_sweep.sh [build/jamrheo] [out/oscillation]   (about 2 minutes)
set -euo pipefail
J=$(realpath "${1:-build/jamrheo}")
out=${2:-out/oscillation}
mkdir -p "$out"
cd "$out"
[ -f p256_1e-3.h5 ] || "$J" prepare --N 256 --pressure 1e-3 --seed 1 -o p256_1e-3.h5 >/dev/null
rm -rf sweep sweep.h5 verlet_*.h5
start=$(date +%s.%N)
"$J" oscillate p256_1e-3.h5 --omega 1e-9 --omega-max 1 --omegas-per-decade 1 --gamma0 1e-6 --cycles 5 \
  --checkpoint-interval 0 -o sweep.h5 --overwrite >/dev/null
end=$(date +%s.%N)
for w in 1 1e-2; do
  "$J" oscillate p256_1e-3.h5 --omega $w --gamma0 1e-6 --cycles 2 --integrator verlet --dt 0.03 \
    --checkpoint-interval 0 -o verlet_$w.h5 --overwrite >/dev/null
done
/usr/bin/python3 - "$start" "$end" <<'EOP'
import sys, h5py, numpy as np
wall_total = float(sys.argv[2]) - float(sys.argv[1])
f = h5py.File("sweep.h5", "r")
t = f["/sweep/table"]
cols = [c.decode() if isinstance(c, bytes) else c for c in t.attrs["columns"]]
tab = {c: t[()][:, k] for k, c in enumerate(cols)}
G0 = f["/sweep"].attrs["G0"]
per_step = []
for w in ("1", "1e-2"):
    v = h5py.File(f"verlet_{w}.h5", "r")
    per_step.append(v["/oscillate"].attrs["wall_seconds"] / v["/solver"].attrs["verlet_steps"])
    if w == "1e-2":
        c = v["/oscillate/cycles"]
        k = int(np.argmin(np.abs(tab["omega"] - 1e-2)))
        files = [x.decode() if isinstance(x, bytes) else x for x in f["/sweep"].attrs["files"]]
        cv = h5py.File(files[k], "r")["/oscillate/cycles"]
        derr = [abs(c[q][1] - cv[q][1]) / abs(cv[q][1]) for q in ("G_storage", "G_loss")]
sec = float(np.median(per_step))
print(f"Verlet, dt = 0.03: {sec * 1e6:.1f} us per step (median over two cycles at omega = 1 and 1e-2); its second"
      f" cycle at omega = 1e-2 against CVODE's: G' {derr[0]:.1e}, G'' {derr[1]:.1e} (relative)\n")
print("| omega tau0 | CVODE steps | steps / cycle | events | CVODE s | G'/G0 | G'/G' lin - 1 | G''/G'' lin - 1 "
      "| Verlet steps | Verlet s | Verlet / CVODE |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
tot_c = tot_v = 0.0
for k in range(len(tab["omega"])):
    w = tab["omega"][k]
    vs = 5 * 2 * np.pi / (w * 0.03)
    vt = vs * sec
    tot_c += tab["wall"][k]
    tot_v += vt
    print(f"| {w:.0e} | {tab['steps'][k]:.0f} | {tab['steps'][k] / 5:.0f} | {tab['events'][k]:.0f} | {tab['wall'][k]:.2f} "
          f"| {tab['G_storage_over_G0'][k]:.6f} | {tab['G_storage'][k] / tab['G_storage_linear'][k] - 1:.1e} "
          f"| {tab['G_loss'][k] / tab['G_loss_linear'][k] - 1:.1e} | {vs:.2e} | {vt:.2e} | {vt / tab['wall'][k]:.1e} |")
print(f"\nwhole sweep: CVODE {tot_c:.1f} s in its runs ({wall_total:.1f} s for the command, linear response and files"
      f" included); Verlet {tot_v:.2e} s ({tot_v / 3600 / 24 / 365:.1f} years)")
EOP
