#!/usr/bin/python3
"""Start-up runs of two study folders, sample by sample and rate by rate: the cost of each
(events, steps, setups, wall) and how far apart their sigma/(G0 gamma) curves are.

Usage: /usr/bin/python3 benchmarks/compare_startups.py FOLDER_A FOLDER_B [--gamma-from G] [--gamma-to G]

Only runs finished in both folders are compared, over the outputs at gamma-from <= gamma <=
gamma-to (default 1e-5 and every strain) that both runs have: the largest |s_B - s_A| relative to
the largest |s_A| there (so that a curve crossing zero does not blow it up), the strain where it
is largest, and the median of |s_B - s_A| / |s_A|.
"""
import argparse
import glob
import os
import sys

import h5py
import numpy as np


def runs(folder):
    out = {}
    for path in glob.glob(os.path.join(folder, "*", "s*", "startup_g*.h5")):
        rel = os.path.relpath(path, folder)
        with h5py.File(path, "r") as f:
            g = f["startup"]
            if g.attrs["status"] not in ("finished", "relaxed"):
                continue
            s = f["solver"].attrs
            out[rel] = dict(
                gamma=g["gamma"][()], s=g["sigma_over_G0_gamma"][()], events=len(f["events/t"]),
                steps=int(s["steps"]), setups=int(s["linear_setups"]), wall=float(g.attrs["wall_seconds"]),
                rate=float(g.attrs["gamma_dot"]))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--gamma-from", type=float, default=1e-5)
    ap.add_argument("--gamma-to", type=float, default=np.inf)
    o = ap.parse_args()
    A, B = runs(o.a), runs(o.b)
    both = sorted(set(A) & set(B), key=lambda k: (os.path.dirname(k), -A[k]["rate"]))
    if not both:
        sys.exit(f"no start-up finished in both {o.a} and {o.b}")
    print(f"A = {o.a}, B = {o.b}; difference of sigma/(G0 gamma) over {o.gamma_from:g} <= gamma <= {o.gamma_to:g}\n")
    print("| run | events A, B | steps A, B | setups A, B | wall A, B (s) | steps A / B | largest difference | at gamma | median |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for k in both:
        a, b = A[k], B[k]
        n = min(len(a["gamma"]), len(b["gamma"]))
        m = (a["gamma"][:n] >= o.gamma_from) & (a["gamma"][:n] <= o.gamma_to * (1 + 1e-9))
        sa, sb, g = a["s"][:n][m], b["s"][:n][m], a["gamma"][:n][m]
        d = np.abs(sb - sa)
        worst = int(np.argmax(d))
        print(f"| {k} | {a['events']}, {b['events']} | {a['steps']}, {b['steps']} | {a['setups']}, {b['setups']} | "
              f"{a['wall']:.0f}, {b['wall']:.0f} | {a['steps'] / b['steps']:.1f} | {d[worst] / np.abs(sa).max():.1e} | "
              f"{g[worst]:.2e} | {np.median(d / np.abs(sa)):.1e} |")


if __name__ == "__main__":
    main()
