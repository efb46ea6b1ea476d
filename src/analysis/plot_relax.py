#!/usr/bin/python3
"""Plot G_r(t) of one or more `jamrheo relax` files, with G0 from the Hessian and the affine
modulus as reference lines, and the times of contact changes as ticks.

    /usr/bin/python3 src/analysis/plot_relax.py relax.h5 [more.h5 ...] -o G_r.png
"""
import argparse
import sys

import h5py
import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("files", nargs="+")
    ap.add_argument("-o", "--output", default="G_r.png", help="PNG or PDF file")
    a = ap.parse_args()
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        sys.exit("matplotlib not found: run with /usr/bin/python3 (Debian's python3-matplotlib)")
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for path in a.files:
        with h5py.File(path) as f:
            if f.attrs.get("schema") != "jamrheo/relax":
                sys.exit(f"{path}: not a jamrheo relaxation file")
            t = f["/relax/t"][:]
            G = f["/relax/G_r"][:]
            at = f["/relax"].attrs
            g0 = float(at["gamma0"])
            G0 = float(at["G0"])
            ev = f["/events/t"][:]
            N = int(f["/packing"].attrs["N"])
            status = at["status"]
            status = status.decode() if isinstance(status, bytes) else status
        k = t > 0
        line, = ax.loglog(t[k], G[k], "-", lw=1.5,
                          label=f"$\\gamma_0$ = {g0:.1e}, N = {N}" + ("" if status in ("finished", "relaxed")
                                                                      else f" ({status})"))
        if np.isfinite(G0):
            ax.axhline(G0, color=line.get_color(), ls=":", lw=1)
        if len(ev):
            ymin = G[k].min()
            ax.plot(ev, np.full(len(ev), ymin * 0.8), "|", color=line.get_color(), ms=6, alpha=0.6)
    ax.set_xlabel(r"$t / \tau_0$")
    ax.set_ylabel(r"$G_r(t) = \Delta\sigma_{xy} / \gamma_0$  [$k_0$]")
    ax.set_title(r"stress relaxation (dotted: $G_0$ from the Hessian; ticks: contact changes)", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(a.output, dpi=150)
    print(f"wrote {a.output}")


if __name__ == "__main__":
    main()
