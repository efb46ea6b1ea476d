#!/usr/bin/env bash
# The main job on its embedded default: prepare a shear-stabilised packing (protocols/prepare.toml),
# print its summary, and compare G0 from re-minimisation with G0 from the Hessian.
# Output in out/demo/. Installs packages and builds as needed.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh" "$root/build"
mkdir -p "$root/out/demo"
"$root/build/jamrheo" prepare "$root/protocols/prepare.toml" -o "$root/out/demo/packing.h5"
"$root/build/jamrheo" modulus "$root/out/demo/packing.h5"
echo "packing written to out/demo/packing.h5"
