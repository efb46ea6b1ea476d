#!/usr/bin/env bash
# The rounding floor of long linearised relaxations (benchmarks/results/rounding_floor.md): a step
# strain gamma0 = 1e-6 on a packing at p = 1e-6 (N = 256, seed 1), `--dynamics linearised`, to
# t_end = 1e9, at rtol 1e-8 and 1e-6 and atol_scale 1 and 100. Per run: steps, setups, Newton
# convergence and error-test failures, wall seconds, G_r(t_end) / G0 - 1, the largest |G_r -
# G_r(modes)| / G0 against the exact eigenmode solution over all samples, and the rigid translation
# of the network at t_end (the mass-weighted mean displacement of the disks that moved) against
# the largest displacement. Then the full dynamics where the forces are in near balance over long
# steps: oscillation at omega = 1e-9 (N = 256, p = 1e-3, seed 1, gamma0 = 1e-6, 5 cycles) at rtol
# 1e-8 and 1e-10, steps a cycle and G'' against the linear response; and the full relaxation of the
# p = 1e-6 packing to t = 1e9. With a second binary (an earlier build) the same runs of it follow in
# the same tables, and the ratio of wall times.
# Usage: benchmarks/rounding_floor.sh [build/jamrheo] [out/rounding_floor] [BASE_BINARY]   (~1 min; ~3 with a base)
set -euo pipefail
J=$(realpath "${1:-build/jamrheo}")
out=${2:-out/rounding_floor}
B=${3:+$(realpath "$3")}
mkdir -p "$out"
cd "$out"
[ -f p6.h5 ] || "$J" prepare --N 256 --pressure 1e-6 --seed 1 -o p6.h5 >/dev/null
[ -f modes.h5 ] || "$J" relax p6.h5 --gamma0 1e-6 --t-end 1e9 --dynamics linearised --integrator modes \
  --checkpoint-interval 0 -o modes.h5 --overwrite >/dev/null
rows=()
for bin in "$J" ${B:+"$B"}; do
  tag=$([ "$bin" = "$J" ] && echo this || echo base)
  for rtol in 1e-8 1e-6; do
    for as in 1 100; do
      f=${tag}_${rtol}_${as}.h5
      s=$(date +%s.%N)
      "$bin" relax p6.h5 --gamma0 1e-6 --t-end 1e9 --dynamics linearised --rtol $rtol --atol-scale $as \
        --checkpoint-interval 0 -o "$f" --overwrite >/dev/null
      e=$(date +%s.%N)
      rows+=("$tag $rtol $as $f $(echo "$e - $s" | bc -l)")
    done
  done
done
/usr/bin/python3 - "${rows[@]}" <<'EOP'
import sys, h5py, numpy as np
m = h5py.File("modes.h5", "r")
tm, Gm = m["/relax/t"][()], m["/relax/G_r"][()]
walls = {}
print("| binary | rtol | atol_scale | steps | setups | Newton conv. failures | error-test failures | wall (s) "
      "| G_r(t_end)/G0 - 1 | max abs(G_r - G_r modes)/G0 | network translation / max abs(u) |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for row in sys.argv[1:]:
    tag, rtol, a, fn, wall = row.split()
    f = h5py.File(fn, "r")
    s = f["/solver"].attrs
    g = f["/relax"]
    G0r = g.attrs["G0"]
    t, G = g["t"][()], g["G_r"][()]
    d = np.max(np.abs(np.interp(tm, t, G) - Gm)) / G0r
    y = f["/checkpoint/y"][()]
    n = f["/packing/radius"].shape[0]
    u = y[:2 * n].reshape(n, 2)
    moved = np.any(u != 0.0, axis=1)
    r = f["/packing/radius"][()][moved] ** 2
    T = np.linalg.norm((r[:, None] * u[moved]).sum(0) / r.sum())
    walls[(tag, rtol, a)] = float(wall)
    print(f"| {tag} | {rtol} | {a} | {s['steps']} | {s['linear_setups']} | {s['nonlinear_failures']} | "
          f"{s['error_test_failures']} | {float(wall):.2f} | {G[-1] / G0r - 1:.1e} | {d:.1e} | {T / np.abs(u).max():.1e} |")
if any(k[0] == "base" for k in walls):
    print()
    for k, w in walls.items():
        if k[0] == "this" and ("base",) + k[1:] in walls:
            print(f"rtol {k[1]}, atol_scale {k[2]}: base / this wall time = {walls[('base',) + k[1:]] / w:.1f}")
EOP

[ -f p3.h5 ] || "$J" prepare --N 256 --pressure 1e-3 --seed 1 -o p3.h5 >/dev/null
echo
echo "| binary | run | rtol | steps | steps / cycle | setups | Newton conv. failures | events | wall (s) | G''/G'' lin - 1 or G_r(t_end)/G0 |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for bin in "$J" ${B:+"$B"}; do
  tag=$([ "$bin" = "$J" ] && echo this || echo base)
  for rtol in 1e-8 1e-10; do
    f=${tag}_osc_${rtol}.h5
    "$bin" oscillate p3.h5 --omega 1e-9 --gamma0 1e-6 --cycles 5 --rtol $rtol --checkpoint-interval 0 \
      -o "$f" --overwrite >"$f.txt"
    /usr/bin/python3 - "$f" "$tag" "$rtol" <<'EOP'
import sys, h5py
f = h5py.File(sys.argv[1], "r")
s, a = f["/solver"].attrs, f["/oscillate"].attrs
# The command's table row: omega gamma0 G'/G0 G''/G0 G'/G0_lin G''/G0_lin ...
row = next(l.split() for l in open(sys.argv[1] + ".txt") if l.strip() and not l.startswith("#") and l.split()[0] == "1.000e-09")
Gl, lin = float(row[3]), float(row[5])
print(f"| {sys.argv[2]} | oscillate, omega 1e-9 | {sys.argv[3]} | {s['steps']} | {s['steps'] // 5} | {s['linear_setups']} | "
      f"{s['nonlinear_failures']} | {f['/events/t'].shape[0]} | {a['wall_seconds']:.2f} | {Gl / lin - 1:.1e} |")
EOP
  done
  f=${tag}_full.h5
  "$bin" relax p6.h5 --gamma0 1e-6 --t-end 1e9 --checkpoint-interval 0 -o "$f" --overwrite >/dev/null
  /usr/bin/python3 - "$f" "$tag" <<'EOP'
import sys, h5py
f = h5py.File(sys.argv[1], "r")
s, g = f["/solver"].attrs, f["/relax"]
print(f"| {sys.argv[2]} | relax full, p = 1e-6, t = 1e9 | 1e-8 | {s['steps']} | | {s['linear_setups']} | "
      f"{s['nonlinear_failures']} | {f['/events/t'].shape[0]} | {g.attrs['wall_seconds']:.2f} | {g['G_r'][-1] / g.attrs['G0']:.10f} |")
EOP
done
