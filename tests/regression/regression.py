#!/usr/bin/python3
"""Regression tier: small runs of every protocol, compared with the reference outputs kept in
tests/regression/reference.json, each quantity with its own tolerance. A change of numbers
(intended or not) shows here and in review, as a diff of reference.json after --regen.

    /usr/bin/python3 tests/regression/regression.py build/jamrheo           # compare
    /usr/bin/python3 tests/regression/regression.py build/jamrheo --regen   # rewrite the reference

Tolerances: "rel" is the largest |a - b| relative to the largest |b| of the quantity, "exact"
compares integers (event counts, contact changes, solver steps).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REFERENCE = os.path.join(HERE, "reference.json")

# name: (command after the binary, output file, {quantity: (HDF5 path, kind, tolerance)})
CASES = {
    "prepare": (
        ["prepare", "--N", "32", "--pressure", "1e-3", "--seed", "7"],
        "packing.h5",
        {
            "p": ("/summary@p", "rel", 1e-9),
            "phi": ("/summary@phi", "rel", 1e-12),
            "z": ("/summary@z", "rel", 1e-12),
            "n_rattlers": ("/summary@n_rattlers", "exact", 0),
            "G0": ("/summary@G0", "rel", 1e-9),
            "energy": ("/summary@energy", "rel", 1e-9),
        },
    ),
    "relax": (
        ["relax", "{packing}", "--gamma0", "1e-3", "--t-end", "1e4", "--samples-per-decade", "4"],
        "relax.h5",
        {
            "G_r": ("/relax/G_r", "rel", 1e-8),
            "p": ("/relax/p", "rel", 1e-9),
            "contacts": ("/relax/contacts", "exact", 0),
            "events": ("/events/t", "count", 0),
            "event_t": ("/events/t", "rel", 1e-8),
            "steps": ("/solver@steps", "exact", 0),
        },
    ),
    "startup": (
        ["startup", "{packing}", "--gamma-dot", "1e-6", "--gamma-min", "1e-5", "--gamma-max", "1e-2",
         "--samples-per-decade", "4"],
        "startup.h5",
        {
            "sigma_over_G0_gamma": ("/startup/sigma_over_G0_gamma", "rel", 1e-8),
            "n_cc": ("/startup/n_cc", "rel", 0.0),
            "events": ("/events/t", "count", 0),
            "steps": ("/solver@steps", "exact", 0),
        },
    ),
    "startup_esdirk": (
        ["startup", "{packing}", "--integrator", "esdirk", "--gamma-dot", "1e-6", "--gamma-min", "1e-5",
         "--gamma-max", "1e-2", "--samples-per-decade", "4"],
        "startup_esdirk.h5",
        {
            "sigma_over_G0_gamma": ("/startup/sigma_over_G0_gamma", "rel", 1e-8),
            "events": ("/events/t", "count", 0),
            "steps": ("/solver@steps", "exact", 0),
        },
    ),
    "verlet": (
        ["relax", "{packing}", "--integrator", "verlet", "--dt", "0.02", "--gamma0", "1e-3", "--t-end", "100",
         "--samples-per-decade", "4"],
        "verlet.h5",
        {"G_r": ("/relax/G_r", "rel", 1e-9), "steps": ("/solver@verlet_steps", "exact", 0)},
    ),
    "linearised": (
        ["relax", "{packing}", "--dynamics", "linearised", "--integrator", "modes", "--t-end", "1e4",
         "--samples-per-decade", "4"],
        "modes.h5",
        {"G_r": ("/relax/G_r", "rel", 1e-10)},
    ),
    "quasistatic": (
        ["quasistatic", "{packing}", "--gamma-max", "1e-2", "--steps", "40"],
        "quasistatic.h5",
        {
            "sigma_xy": ("/quasistatic/sigma_xy", "rel", 1e-8),
            "n_cc": ("/quasistatic/n_cc", "rel", 0.0),
            "plastic": ("/quasistatic/plastic", "exact", 0),
            "energy": ("/quasistatic/energy", "rel", 1e-9),
        },
    ),
}


def read(path, where, kind):
    with h5py.File(path) as f:
        if "@" in where:
            obj, attr = where.split("@")
            v = f[obj].attrs[attr]
        else:
            v = f[where][()]
    if kind == "count":
        return int(np.size(v))
    a = np.atleast_1d(np.asarray(v, dtype=float if kind == "rel" else np.int64))
    return [float(x) for x in a] if kind == "rel" else [int(x) for x in a]


def run_all(jamrheo, work):
    out = {}
    packing = os.path.join(work, "packing.h5")
    for name, (args, output, quantities) in CASES.items():
        path = os.path.join(work, output)
        cmd = [jamrheo] + [a.format(packing=packing) for a in args] + ["-o", path]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        out[name] = {q: read(path, where, kind) for q, (where, kind, _) in quantities.items()}
    return out


def deviation(got, want, kind):
    if kind in ("exact", "count"):
        return 0.0 if got == want else float("inf")
    g, w = np.asarray(got), np.asarray(want)
    if g.shape != w.shape:
        return float("inf")
    scale = np.max(np.abs(w)) if w.size else 0.0
    d = np.max(np.abs(g - w)) if w.size else 0.0
    return float(d / scale) if scale > 0 else float(d)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("jamrheo")
    ap.add_argument("--regen", action="store_true", help="rewrite reference.json from this build")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as work:
        got = run_all(os.path.abspath(a.jamrheo), work)
    if a.regen:
        with open(REFERENCE, "w") as f:
            json.dump(got, f, indent=1, sort_keys=True)
            f.write("\n")
        print(f"wrote {REFERENCE}")
        return 0
    with open(REFERENCE) as f:
        ref = json.load(f)
    failed = 0
    for name, (_, _, quantities) in CASES.items():
        for q, (_, kind, tol) in quantities.items():
            if name not in ref or q not in ref[name]:
                print(f"FAIL {name}.{q}: not in the reference (run --regen)")
                failed += 1
                continue
            d = deviation(got[name][q], ref[name][q], kind)
            ok = d <= tol
            failed += 0 if ok else 1
            what = f"{d:.2e} (tolerance {tol:.0e})" if kind == "rel" else ("same" if ok else
                                                                         f"{got[name][q]} against {ref[name][q]}")
            print(f"{'ok  ' if ok else 'FAIL'} {name}.{q}: {what}")
    print(f"{failed} of {sum(len(c[2]) for c in CASES.values())} quantities differ from the reference")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
