#!/usr/bin/env bash
# Eigen's simplicial LDL^T against CHOLMOD on the reduced Newton matrix K(c = 50) of a packing
# (N = 256 at p = 1e-3, 1024 at 1e-4, 4096, 8192 and 16384 at 1e-3): milliseconds per factorisation and
# per solve, and the rank-2 update of a factor (cholmod_updown) by one contact against a
# refactorisation. SIZES="256 1024" limits the sizes (8192 only when named).
# Installs Debian's libsuitesparse-dev if it is missing (scripts/setup.sh installs it: the stiff
# integrators factorise large systems with CHOLMOD, linear_solver = supernodal or auto).
# BLAS=openblas installs Debian's OpenBLAS (libopenblas0-pthread), which then becomes the system's
# BLAS through Debian's alternatives, and runs it on one thread; otherwise the BLAS installed.
# Usage: benchmarks/factorisation.sh [build] [out/factorisation]   (a few seconds after the build)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
B=$(realpath "${1:-build}")
out=${2:-out/factorisation}
[ -f /usr/include/suitesparse/cholmod.h ] || apt-get install -y libsuitesparse-dev >/dev/null
if [ "${BLAS:-}" = openblas ]; then
  dpkg -s libopenblas0-pthread >/dev/null 2>&1 || apt-get install -y libopenblas0-pthread >/dev/null
  export OPENBLAS_NUM_THREADS=1
fi
echo "BLAS: $(readlink -f /usr/lib/x86_64-linux-gnu/libblas.so.3)"
mkdir -p "$out"
c++ -std=c++17 -O3 -DNDEBUG -I"$here/include" -isystem /usr/include/eigen3 -isystem /usr/include/suitesparse \
  -isystem /usr/include/hdf5/serial "$here/benchmarks/factorisation.cpp" -o "$out/factorisation" "$B/libjamrheo.a" \
  -lcholmod -lsundials_cvode -lsundials_arkode -lfmt -L/usr/lib/x86_64-linux-gnu/hdf5/serial -lhdf5
cd "$out"
for spec in "256 1e-3" "1024 1e-4" "4096 1e-3" "8192 1e-3" "16384 1e-3"; do
  set -- $spec
  case " ${SIZES:-256 1024 4096 16384} " in *" $1 "*) ;; *) continue ;; esac
  [ -f "p$1.h5" ] || "$B/jamrheo" prepare --N "$1" --pressure "$2" --seed 1 -o "p$1.h5" >/dev/null
  echo "## N = $1, p = $2"
  ./factorisation "p$1.h5"
done
