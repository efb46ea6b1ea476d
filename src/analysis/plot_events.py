#!/usr/bin/python3
"""The contact changes of a relaxation or start-up file against time (relaxation) or strain
(start-up): the cumulative makes and breaks of the event log, with the crossings of pairs that had
crossed within the previous decade of time (grazing) marked, and n_cc = (N_make + N_break) / N
against the packing before t = 0 at the output times.

    /usr/bin/python3 src/analysis/plot_events.py relax.h5 -o events.png|.pdf|.svg
"""
import argparse
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file")
    ap.add_argument("-o", "--output", required=True)
    a = ap.parse_args()
    with h5py.File(a.file, "r") as f:
        schema = f.attrs.get("schema")
        if schema not in ("jamrheo/relax", "jamrheo/startup", "jamrheo/oscillate", "jamrheo/reversal", "jamrheo/creep"):
            sys.exit(f"{a.file}: not a relaxation, start-up, reversal, oscillation or creep file")
        g = "/" + schema.split("/")[1]
        ev = {k: f["/events"][k][()] for k in ("t", "gamma", "kind", "graze")}
        t, gamma, ncc = f[g]["t"][()], f[g]["gamma"][()], f[g]["n_cc"][()]
    startup = schema == "jamrheo/startup"
    x_ev = ev["gamma"] if startup else ev["t"]
    x = gamma if startup else t
    xlabel = r"strain $\gamma$" if startup else r"time $t / \tau_0$"
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(6.4, 6.4), sharex=True)
    make, graze = ev["kind"] > 0, ev["graze"] > 0
    for sel, colour, label in ((make, "#1a9850", "makes"), (~make, "#d73027", "breaks")):
        xs = np.sort(x_ev[sel])
        if len(xs):
            top.step(xs, np.arange(1, len(xs) + 1), where="post", color=colour, label=f"{label} ({len(xs)})")
    if np.any(graze):
        top.plot(x_ev[graze], np.ones(np.count_nonzero(graze)), "|", color="#666666", ms=8,
                 label=f"grazing crossings ({np.count_nonzero(graze)})")
    top.set_ylabel("cumulative crossings")
    top.set_yscale("log")
    top.legend(fontsize=8, loc="upper left")
    keep = x > 0
    bottom.plot(x[keep], ncc[keep], "k.-", ms=3)
    bottom.set_ylabel(r"$n_{cc}$ (against $t = 0$)")
    bottom.set_xlabel(xlabel)
    for ax in (top, bottom):
        ax.set_xscale("log")
    top.set_title(f"{a.file}: {len(ev['t'])} contact crossings", fontsize=9)
    fig.tight_layout()
    fig.savefig(a.output, dpi=150)


if __name__ == "__main__":
    main()
