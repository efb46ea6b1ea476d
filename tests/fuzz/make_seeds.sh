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
"$J" quasistatic packing.h5 --schedule log --gamma-min 1e-6 --gamma-max 1e-3 --steps 6 -o quasistatic.h5 >/dev/null
"$J" export packing.h5 -o packing.txt >/dev/null

rm -rf "$seeds"
mkdir -p "$seeds/fuzz_text_packing" "$seeds/fuzz_hdf5_files" "$seeds/study" "$seeds/fuzz_protocol_toml" \
  "$seeds/fuzz_study_toml"
cp packing.txt "$seeds/fuzz_text_packing/"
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
