#!/usr/bin/python3
"""Creep curves of one or more `jamrheo creep` files: the compliance J(t) G0 = gamma(t) G0 / sigma
(1 where the strain arrests in linear response) and the strain rate against time, one curve per
file, labelled by sigma / p; a run that did not finish is marked by its status.

    /usr/bin/python3 src/analysis/plot_creep.py creep.h5 [more.h5 ...] -o creep.png [--title TEXT]
"""
import argparse
import sys

import h5py
import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("files", nargs="+")
    ap.add_argument("-o", "--output", default="creep.png", help="PNG, PDF or SVG file")
    ap.add_argument("--title", default="", help="figure title")
    a = ap.parse_args()
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        sys.exit("matplotlib not found: run with /usr/bin/python3 (Debian's python3-matplotlib)")
    runs = []
    for path in a.files:
        with h5py.File(path) as f:
            if f.attrs.get("schema") != "jamrheo/creep":
                sys.exit(f"{path}: not a jamrheo creep file (schema jamrheo/creep)")
            g = f["/creep"]
            runs.append(dict(t=g["t"][:], JG=g["compliance_times_G0"][:], gd=g["gamma_dot"][:],
                             sigma=float(g.attrs["sigma"]), p=float(g.attrs["p_pre"]), G0=float(g.attrs["G0"]),
                             status=str(g.attrs["status"]), events=int(g["events"][-1]) if len(g["t"]) else 0))
    runs.sort(key=lambda r: r["sigma"])
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.3))
    cmap = plt.get_cmap("viridis")
    for k, r in enumerate(runs):
        c = cmap(k / max(len(runs) - 1, 1))
        m = r["t"] > 0
        label = f"σ/p = {r['sigma'] / r['p']:.3g} ({r['events']} events)"
        if r["status"] not in ("finished", "relaxed"):
            label += f", {r['status']}"
        ax.loglog(r["t"][m], r["JG"][m], color=c, label=label)
        pos = m & (r["gd"] > 0)
        bx.loglog(r["t"][pos], r["gd"][pos], color=c)
    ax.axhline(1.0, color="0.5", ls="--", lw=0.8)
    ax.text(ax.get_xlim()[0] * 1.5, 1.15, "linear arrest γ = σ/G0", color="0.4", fontsize=8)
    ax.set_xlabel("t / τ0")
    ax.set_ylabel("J(t) G0 = γ G0 / σ")
    ax.legend(fontsize=7, loc="upper left")
    bx.set_xlabel("t / τ0")
    bx.set_ylabel("dγ/dt  (τ0⁻¹, where positive)")
    if a.title:
        fig.suptitle(a.title, fontsize=10)
    fig.tight_layout()
    fig.savefig(a.output, dpi=130)
    print(f"drew {len(runs)} creep curves into {a.output}")


if __name__ == "__main__":
    main()
