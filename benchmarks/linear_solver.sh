#!/usr/bin/env bash
# The stiff integrators' two factorisations on the same relaxation: gamma0 = 1e-6 to t = 1e5 at
# rtol 1e-6 on a harmonic packing at p = 1e-3 (prepare --seed 1), with linear_solver = simplicial
# (Eigen's LDL^T) and supernodal (CHOLMOD's LL^T, METIS) one after the other, the BLAS on one
# thread: wall time, peak memory, factor entries, setups, symbolic analyses, events, and how far
# the two runs' G_r lie apart.
# Usage: benchmarks/linear_solver.sh [build/jamrheo] [out/linear_solver]   SIZES="16384" (default)
set -euo pipefail
J=$(realpath "${1:-build/jamrheo}")
out=${2:-out/linear_solver}
mkdir -p "$out"
cd "$out"
export OPENBLAS_NUM_THREADS=1
echo "BLAS: $(readlink -f /usr/lib/x86_64-linux-gnu/libblas.so.3)"
echo "| N | linear_solver | wall (s) | peak memory (MiB) | setup s | solve s | factor entries | setups | symbolic analyses | steps | events |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for n in ${SIZES:-16384}; do
  [ -f "p$n.h5" ] || "$J" prepare --N "$n" --pressure 1e-3 --seed 1 -o "p$n.h5" >/dev/null
  for s in simplicial supernodal; do
    /usr/bin/time -f "%e %M" -o t.txt "$J" relax "p$n.h5" --gamma0 1e-6 --t-end 1e5 --rtol 1e-6 --linear-solver "$s" \
      -o "relax${n}_$s.h5" --overwrite >/dev/null
    read -r sec kb <t.txt
    /usr/bin/python3 - "$n" "$s" "relax${n}_$s.h5" "$sec" "$kb" <<'EOP'
import sys, h5py
n, s, f, sec, kb = sys.argv[1:6]
h = h5py.File(f, "r")
a = h["/solver"].attrs
print(f"| {n} | {s} | {float(sec):.1f} | {int(kb) / 1024:.0f} | {a['setup_seconds']:.1f} | {a['solve_seconds']:.1f} | "
      f"{int(a['factor_nonzeros'])} | {int(a['linear_setups'])} | {int(a['symbolic_analyses'])} | {int(a['steps'])} | "
      f"{len(h['/events/t'])} |")
EOP
  done
  /usr/bin/python3 - "relax${n}_simplicial.h5" "relax${n}_supernodal.h5" <<'EOP'
import sys, h5py, numpy as np
a, b = (h5py.File(f, "r")["/relax/G_r"][()] for f in sys.argv[1:3])
print(f"N = {sys.argv[1][5:-14]}: G_r of the two runs differ by at most {np.max(np.abs(a - b) / np.abs(a)):.1e} relative "
      f"({len(a)} outputs)")
EOP
done
