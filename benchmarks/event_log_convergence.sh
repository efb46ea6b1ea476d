#!/usr/bin/env bash
# The contact-change log against rtol: raw crossings, and the episodes of `jamrheo events --view
# episodes` (crossings of one pair whose |delta| stays within the band in between merged) with the
# physical changes they make, for slow start-up on two packings (N = 256, prepare --seed 1).
# Usage: benchmarks/event_log_convergence.sh [build/jamrheo] [out/event_log]   (a few minutes)
set -euo pipefail
J=$(realpath "${1:-build/jamrheo}")
out=${2:-out/event_log}
mkdir -p "$out"
cd "$out"
[ -f p1e-3.h5 ] || "$J" prepare --N 256 --pressure 1e-3 --seed 1 -o p1e-3.h5 >/dev/null
[ -f p3e-4.h5 ] || "$J" prepare --N 256 --pressure 3.16e-4 --seed 1 -o p3e-4.h5 >/dev/null
declare -A RUN=([p1e-3]="--gamma-dot 1e-9 --gamma-max 1e-3" [p3e-4]="--gamma-dot 1e-10 --gamma-max 2e-3")
echo "| packing | rtol | crossings | pairs | episodes | physical changes (made / broken) | grazing episodes (crossings) | n_cc end | wall (s) |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for p in p1e-3 p3e-4; do
  for r in 1e-6 1e-7 1e-8 1e-9 1e-10; do
    f="log_${p}_r$r.h5"
    [ -f "$f" ] || "$J" startup "$p.h5" ${RUN[$p]} --rtol "$r" -o "$f" >/dev/null
    s=$("$J" events "$f" --view episodes --limit 0 | grep "^# episodes:")
    changes=$(sed -E 's/^# episodes: ([0-9]+) physical changes \(([0-9]+) made, ([0-9]+) broken\) and ([0-9]+) grazing episodes \(([0-9]+) crossings\).*/\1 (\2 \/ \3) | \4 (\5)/' <<<"$s")
    /usr/bin/python3 - "$f" "$p" "$r" "$changes" "$("$J" events "$f" --view episodes --limit 0 | grep -oE "in [0-9]+ episodes" | grep -oE "[0-9]+")" <<'EOP'
import sys, h5py
f = h5py.File(sys.argv[1], "r")
e = f["/events"]
pairs = len(set(zip(e["i"][()], e["j"][()])))
N = f["/packing/radius"].shape[0]
ncc = (f["/startup/n_make"][-1] + f["/startup/n_break"][-1]) / N
print(f"| {sys.argv[2]} | {sys.argv[3]} | {len(e['t'])} | {pairs} | {sys.argv[5]} | {sys.argv[4]} | {ncc:.4f} | "
      f"{f['/startup'].attrs['wall_seconds']:.2f} |")
EOP
  done
done
