#!/usr/bin/python3
"""Compare one dataset of two jamrheo output files.

compare_runs.py A.h5 B.h5 PATH [--tol T]
  prints the largest difference |a - b| / max|a| over the dataset at PATH (e.g. /relax/G_r) and
  exits 1 if the files differ in length, status or by more than T (default 0: bit for bit).
"""
import argparse
import sys

import h5py
import numpy as np

ap = argparse.ArgumentParser()
ap.add_argument("a")
ap.add_argument("b")
ap.add_argument("path")
ap.add_argument("--tol", type=float, default=0.0)
args = ap.parse_args()
with h5py.File(args.a, "r") as fa, h5py.File(args.b, "r") as fb:
    group = "/" + args.path.strip("/").split("/")[0]
    sa, sb = fa[group].attrs.get("status"), fb[group].attrs.get("status")
    a, b = np.asarray(fa[args.path]), np.asarray(fb[args.path])
if sa != sb:
    sys.exit(f"status differs: {sa!r} vs {sb!r}")
if a.shape != b.shape:
    sys.exit(f"{args.path}: shapes differ: {a.shape} vs {b.shape}")
scale = np.max(np.abs(a)) if a.size else 0.0
diff = float(np.max(np.abs(a - b)) / scale) if scale > 0 else float(np.max(np.abs(a - b), initial=0.0))
print(f"{args.path}: {a.size} values, max difference {diff:.3e} of max|value|")
sys.exit(0 if diff <= args.tol else 1)
