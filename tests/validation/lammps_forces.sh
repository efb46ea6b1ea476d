#!/usr/bin/env bash
# Opt-in cross-check against LAMMPS (Debian's `lmp`, package lammps): a random, strongly
# overlapping bidisperse configuration in a sheared cell (Lees–Edwards strain 0.37, so the tilt
# is reduced mod Lx) goes to LAMMPS as a data file written by `jamrheo export`. LAMMPS computes
# the contact forces (pair_style granular, hooke with kn = k0 / (R_i + R_j) for each pair of
# types: our harmonic law f = k0 delta with delta = 1 - r / (R_i + R_j)) and the virial stress
# of its first step; they are compared with ours (the forces column of `jamrheo export` to
# extended XYZ, and the stress of `jamrheo info`).
# Usage: tests/validation/lammps_forces.sh path/to/jamrheo   (exit 77, skipped: no lmp)
set -euo pipefail
jamrheo=$(realpath "$1")
command -v lmp >/dev/null || { echo "lmp not installed (apt-get install lammps): skipped"; exit 77; }
py=/usr/bin/python3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"

"$py" - <<'PY'
import numpy as np
rng = np.random.default_rng(7)
n = 64
radius = np.where(np.arange(n) % 2 == 0, 1 / 2.4, 1.4 / 2.4)
L = np.sqrt(np.pi * np.sum(radius ** 2) / 1.05)  # area fraction 1.05: many contacts
with open("cfg.txt", "w") as f:
    f.write(f"# box {L:.17g} {L:.17g} 0.37\n")
    for r in radius:
        f.write(f"{rng.uniform(0, L):.17g} {rng.uniform(0, L):.17g} {r:.17g}\n")
PY
"$jamrheo" import cfg.txt -o cfg.h5 >/dev/null
"$jamrheo" export cfg.h5 -o cfg.data >/dev/null
"$jamrheo" export cfg.h5 -o cfg.xyz >/dev/null
"$jamrheo" info cfg.h5 >info.txt

cat >in.forces <<'LMP'
units lj
dimension 2
atom_style sphere
boundary p p p
read_data cfg.data
comm_modify vel yes
pair_style granular
pair_coeff 1 1 hooke 1.2 0.0 tangential linear_nohistory 0.0 0.0
pair_coeff 1 2 hooke 1.0 0.0 tangential linear_nohistory 0.0 0.0
pair_coeff 2 2 hooke 0.857142857142857095 0.0 tangential linear_nohistory 0.0 0.0
compute p all pressure NULL virial
thermo_style custom step c_p[1] c_p[2] c_p[4]
thermo_modify format float %.17g
dump d all custom 1 forces.dump id fx fy
dump_modify d format float %.17g sort id
run 0
LMP
lmp -in in.forces -log lmp.log -screen none

"$py" - <<'PY'
import re, sys
import numpy as np
ours = np.loadtxt("cfg.xyz", skiprows=2, usecols=(9, 10))  # species tag x y z R vx vy vz fx fy
rows = np.loadtxt("forces.dump", skiprows=9)
theirs = rows[np.argsort(rows[:, 0])][:, 1:3]
scale = np.mean(np.linalg.norm(ours, axis=1))
df = np.max(np.linalg.norm(ours - theirs, axis=1)) / scale
log = open("lmp.log").read().splitlines()
k = next(i for i, l in enumerate(log) if l.split()[:1] == ["Step"])
_, pxx, pyy, pxy = map(float, log[k + 1].split())
info = open("info.txt").read()
p = float(re.search(r"pressure p\s+(\S+)", info).group(1))
sxy_over_p = float(re.search(r"sigma_xy / p = (\S+)\)", info).group(1))
dp = abs(0.5 * (pxx + pyy) - p) / p
# Our stress is tension positive, LAMMPS's pressure tensor compression positive: sigma_xy = -pxy.
dsxy = abs(-pxy / p - sxy_over_p) / max(abs(sxy_over_p), 1e-3)
print(f"LAMMPS vs jamrheo, N = {len(ours)}: forces max |dF| / mean |F| = {df:.2e}; "
      f"pressure {dp:.2e} relative; sigma_xy / p {dsxy:.2e} (jamrheo prints it to 4 digits)")
ok = df < 1e-10 and dp < 1e-9 and dsxy < 2e-3
sys.exit(0 if ok else 1)
PY
