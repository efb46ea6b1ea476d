#!/usr/bin/env bash
# Regenerates the fuzz targets' seed corpora in tests/fuzz/seeds/ from jamrheo's own output.
# Usage: tests/fuzz/make_seeds.sh build/jamrheo
set -euo pipefail
J=$(realpath "$1")
here=$(cd "$(dirname "$0")" && pwd)
seeds="$here/seeds"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
"$J" prepare --N 16 --pressure 1e-2 --seed 3 -o packing.h5 >/dev/null
"$J" relax packing.h5 --t-end 100 --samples-per-decade 2 -o relax.h5 >/dev/null
# A relaxation that stopped part-way (step budget spent): it has a checkpoint to resume from.
"$J" relax packing.h5 --gamma0 1e-3 --t-end 100 --samples-per-decade 2 --max-steps 40 -o partial.h5 >/dev/null || true
"$J" startup packing.h5 --gamma-dot 1e-3 --gamma-min 1e-4 --gamma-max 1e-2 --samples-per-decade 2 -o startup.h5 >/dev/null
"$J" startup packing.h5 --gamma-dot 1e-3 --gamma-min 1e-4 --gamma-max 1e-2 --samples-per-decade 2 --max-steps 30 \
  -o startup_partial.h5 >/dev/null || true
"$J" oscillate packing.h5 --omega 0.1 --cycles 2 -o oscillate.h5 >/dev/null
"$J" oscillate packing.h5 --omega 0.1 --cycles 2 --max-steps 30 -o oscillate_partial.h5 >/dev/null || true
"$J" reverse packing.h5 --gamma-dot 1e-3 --gamma-reverse 1e-3 --gamma-min 1e-4 --samples-per-decade 2 --max-steps 40 \
  -o reverse_partial.h5 >/dev/null || true
"$J" creep packing.h5 --sigma 1e-4 --t-end 100 --samples-per-decade 2 -o creep.h5 >/dev/null
"$J" creep packing.h5 --sigma 1e-4 --t-end 100 --samples-per-decade 2 --max-steps 40 -o creep_partial.h5 >/dev/null || true
"$J" quasistatic packing.h5 --schedule log --gamma-min 1e-6 --gamma-max 1e-3 --steps 6 -o quasistatic.h5 >/dev/null
"$J" export packing.h5 -o packing.txt >/dev/null
"$J" export packing.h5 -o packing.data >/dev/null

rm -rf "$seeds"
mkdir -p "$seeds/fuzz_text_packing" "$seeds/fuzz_hdf5_files" "$seeds/study" "$seeds/fuzz_protocol_toml" \
  "$seeds/fuzz_study_toml" "$seeds/fuzz_lammps_data"
cp packing.txt "$seeds/fuzz_text_packing/"
cp packing.data "$seeds/fuzz_lammps_data/jamrheo.data"
# As LAMMPS's write_data writes it: origin elsewhere, tilt, image flags, velocities.
printf 'LAMMPS data file via write_data\n\n2 atoms\n1 atom types\n\n-1 2 xlo xhi\n10 13 ylo yhi\n-0.5 0.5 zlo zhi\n0.5 0 0 xy xz yz\n\nAtoms # sphere\n\n2 1 1 1.5 0.7 12.95 0 0 0 0\n1 1 1 1.5 0.0 10.05 0 1 -1 0\n\nVelocities\n\n1 0 0 0 0 0 0\n2 0 0 0 0 0 0\n' \
  >"$seeds/fuzz_lammps_data/lammps.data"
cp "$here/../../protocols/"*.toml "$seeds/fuzz_protocol_toml/"
cp "$here/../../protocols/"*.toml "$seeds/fuzz_study_toml/"
# The first byte picks the reader (see fuzz_hdf5_files.cpp). The files' checksum seals are
# blanked, so that mutations reach HDF5 and the readers behind it instead of the checksum.
with() {
  { printf "\\x$(printf %02x "$1")"; head -c 512 /dev/zero; tail -c +513 "$2"; } >"$seeds/fuzz_hdf5_files/$3"
}
with 0 packing.h5 info_packing
with 1 relax.h5 events_relax
with 1 startup.h5 events_startup
with 2 partial.h5 resume_relax
with 2 startup_partial.h5 resume_startup
with 1 oscillate.h5 events_oscillate
with 2 oscillate_partial.h5 resume_oscillate
with 2 reverse_partial.h5 resume_reverse
with 1 creep.h5 events_creep
with 2 creep_partial.h5 resume_creep
with 3 packing.h5 analyze_packing
with 7 relax.h5 analyze_relax
with 11 quasistatic.h5 analyze_quasistatic
with 15 startup.h5 analyze_startup
# The valid files of the one-sample study the analysis reader is fuzzed in.
cat >"$seeds/study/study.toml" <<'EOS'
[study]
name = "fuzz"
packings = 1
N = 16
pressure = 1e-2
protocols = ["relax", "startup", "quasistatic"]
[startup]
gamma_dot = 1e-3
EOS
cp packing.h5 relax.h5 quasistatic.h5 "$seeds/study/"
cp startup.h5 "$seeds/study/startup_g0.001.h5"
ls -la "$seeds"/*/ | head -40
