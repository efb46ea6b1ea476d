#!/usr/bin/env bash
# The main job on its embedded default: prepare a shear-stabilised packing (protocols/prepare.toml),
# compare G0 from re-minimisation with G0 from the Hessian, relax a step strain
# (protocols/relax.toml), plot G_r(t) and draw the packing at the end of the relaxation with its
# contact changes. Output in out/demo/. Installs packages and builds as needed.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh" "$root/build"
out="$root/out/demo"
mkdir -p "$out"
"$root/build/jamrheo" prepare "$root/protocols/prepare.toml" -o "$out/packing.h5" --overwrite
"$root/build/jamrheo" modulus "$out/packing.h5"
"$root/build/jamrheo" relax "$out/packing.h5" "$root/protocols/relax.toml" -o "$out/relax.h5" --overwrite
"$root/build/jamrheo" events "$out/relax.h5" --limit 10
/usr/bin/python3 "$root/src/analysis/plot_relax.py" "$out/relax.h5" -o "$out/G_r.png"
"$root/build/jamrheo" draw "$out/relax.h5" -o "$out/packing.png" --overwrite
echo "packing, relaxation, plot and drawing written to out/demo/ (packing.h5, relax.h5, G_r.png, packing.png)"
