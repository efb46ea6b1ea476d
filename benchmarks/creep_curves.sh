#!/usr/bin/env bash
# Creep curves at N = 256, p = 1e-3 (one packing, seed 1): sigma / p = 1e-5 ... 1, t_end = 1e5
# tau0, each run capped at 150 s of wall time (a run past it is interrupted and its file holds
# everything so far), two runs at a time. Prints, per stress: status, the time reached, gamma,
# J G0 = gamma G0 / sigma, contact events, integrator steps and steps per event, wall seconds;
# draws the curves (src/analysis/plot_creep.py).
# Usage: benchmarks/creep_curves.sh [build/jamrheo] [out/creep]   (about 8 minutes on 2 cores)
set -euo pipefail
J=$(realpath "${1:-build/jamrheo}")
here=$(cd "$(dirname "$0")/.." && pwd)
out=${2:-out/creep}
mkdir -p "$out"
cd "$out"
[ -f p256_1e-3.h5 ] || "$J" prepare --N 256 --pressure 1e-3 --seed 1 -o p256_1e-3.h5 >/dev/null
one() { timeout 150 "$J" creep p256_1e-3.h5 --sigma "$1" --t-end 1e5 -o "creep_$1.h5" --overwrite >/dev/null 2>&1 || true; }
for pair in "1e-8 1e-6" "1e-5 3e-5" "1e-4 3e-4" "1e-3"; do
  for s in $pair; do one "$s" & done
  wait
done
/usr/bin/python3 "$here/src/analysis/plot_creep.py" creep_*.h5 -o creep.png \
  --title "creep, N = 256, p = 1e-3 (one packing, seed 1): 150 s of wall time per stress at most"
/usr/bin/python3 - <<'EOP'
import glob, h5py
rows = []
for path in glob.glob("creep_*.h5"):
    g = h5py.File(path, "r")["/creep"]
    rows.append((g.attrs["sigma"], g.attrs["p_pre"], str(g.attrs["status"]), g["t"][-1], g["gamma"][-1],
                 g["compliance_times_G0"][-1], int(g["events"][-1]), int(g["steps"][-1]), g.attrs["wall_seconds"]))
print("| sigma / p | status | t reached | gamma | J G0 | events | steps | steps / event | wall s |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for s, p, st, t, g, jg, ev, n, w in sorted(rows):
    print(f"| {s / p:.0e} | {st} | {t:.3g} | {g:.3e} | {jg:.4f} | {ev} | {n} | {n / max(ev, 1):.0f} | {w:.1f} |")
EOP
