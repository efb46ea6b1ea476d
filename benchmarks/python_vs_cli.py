#!/usr/bin/python3
"""A relaxation run from Python and from the command line, side by side: the same file.

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/python_vs_cli.py build/jamrheo [folder]

Prepares N = 256, p = 1e-3 with the command line, relaxes it (gamma0 = 1e-6, t = 0 ... 1e5 tau0)
with `jamrheo relax`, with jamrheo.relax(..., output=) and in memory with .save(), and compares
every dataset and attribute of the three files but the provenance that differs between any two
runs (/meta argv, created, written; wall-clock seconds).
"""
import hashlib
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

import jamrheo

cli = os.path.abspath(sys.argv[1])
work = sys.argv[2] if len(sys.argv) > 2 else tempfile.mkdtemp(prefix="python_vs_cli.")
os.makedirs(work, exist_ok=True)
os.chdir(work)
VOLATILE = {"argv", "created", "written", "seconds", "wall", "wall_seconds", "setup_seconds", "solve_seconds"}


def run(*args):
    subprocess.run([cli, *args, "--overwrite"], check=True, stdout=subprocess.DEVNULL)


def items(path):
    out = {}
    with h5py.File(path, "r") as f:
        def add(name, obj):
            for k, v in obj.attrs.items():
                if k not in VOLATILE:
                    out[f"{name}@{k}"] = v
            if isinstance(obj, h5py.Dataset) and name.split("/")[-1] not in VOLATILE:
                out[name] = obj[()]
        add("/", f)
        f.visititems(add)
    return out


run("prepare", "--N", "256", "--pressure", "1e-3", "--seed", "1", "-o", "p.h5")
run("relax", "p.h5", "--gamma0", "1e-6", "--t-end", "1e5", "-o", "cli.h5")
r = jamrheo.relax("p.h5", gamma0=1e-6, t_end=1e5, output="py.h5", overwrite=True)
jamrheo.relax(jamrheo.read("p.h5"), gamma0=1e-6, t_end=1e5).save("py_memory.h5", overwrite=True)
a = items("cli.h5")
worst = 0
for other in ("py.h5", "py_memory.h5"):
    b = items(other)
    differ = [k for k in sorted(set(a) | set(b)) if k not in a or k not in b or not np.array_equal(
        np.asarray(a[k]), np.asarray(b[k]), equal_nan=np.asarray(a[k]).dtype.kind == "f")]
    worst = max(worst, len(differ))
    print(f"cli.h5 against {other}: {len(a)} datasets and attributes compared, {len(differ)} differ {differ or ''}")
with h5py.File("cli.h5") as f, h5py.File("py.h5") as g:
    print(f"{'':14} {'command line':>18} {'Python':>18}")
    for name in ("relax/t", "relax/G_r", "relax/n_cc", "events/t", "events/i"):
        x, y = f[name][()], g[name][()]
        print(f"{name:14} {hashlib.sha256(x.tobytes()).hexdigest()[:16]:>18} {hashlib.sha256(y.tobytes()).hexdigest()[:16]:>18}"
              f"   ({x.size} values, sha256)")
    print(f"{'G_r/G0 at end':14} {f['relax/G_r'][-1] / f['relax'].attrs['G0']:>18.15f} {r.G_r[-1] / r.G0:>18.15f}")
    print(f"argv: {f['meta'].attrs['argv']!s}\n      {g['meta'].attrs['argv']!s}")
sys.exit(1 if worst else 0)
