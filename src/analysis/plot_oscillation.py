#!/usr/bin/python3
"""Oscillatory shear, drawn from the files of `jamrheo oscillate`.

A sweep file (jamrheo/oscillate-sweep): G'/G0 and G''/G0 against omega for each amplitude, the
time domain (last cycle, markers) over the linear response of the linearised dynamics (lines),
with the omega^(1/2) regime of the theory near jamming marked by a guide line; for an amplitude
sweep also G'/G0, G''/G0 and I3/I1 against gamma0 at each frequency.
A run file (jamrheo/oscillate): the elastic and viscous Lissajous-Bowditch curves of the last
cycle (sigma against gamma and against gamma_dot) and the stress waveform.

    /usr/bin/python3 src/analysis/plot_oscillation.py sweep.h5|run.h5 -o picture.png|.pdf|.svg
"""
import argparse
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def sweep_table(f):
    t = f["/sweep/table"]
    cols = [c.decode() if isinstance(c, bytes) else str(c) for c in t.attrs["columns"]]
    data = t[()]
    tab = {c: data[:, k] for k, c in enumerate(cols)}
    G0 = f["/sweep"].attrs["G0"]
    tab["G_storage_linear_over_G0"] = tab["G_storage_linear"] / G0
    tab["G_loss_linear_over_G0"] = tab["G_loss_linear"] / G0
    return tab


def draw_frequency(ax, tab):
    for g0 in np.unique(tab["gamma0"]):
        sel = tab["gamma0"] == g0
        w = tab["omega"][sel]
        order = np.argsort(w)
        w = w[order]
        gs, gl = tab["G_storage_over_G0"][sel][order], tab["G_loss_over_G0"][sel][order]
        lin_s = tab["G_storage_linear_over_G0"][sel][order]
        lin_l = tab["G_loss_linear_over_G0"][sel][order]
        label = rf"$\gamma_0$ = {g0:.0e}"
        if np.any(np.isfinite(gs)):
            ax.loglog(w, gs, "o", color="#2166ac", ms=5, label=rf"$G'/G_0$, {label}")
            ax.loglog(w, np.abs(gl), "s", color="#b2182b", ms=5, label=rf"$G''/G_0$, {label}")
        if np.any(np.isfinite(lin_s)):
            ax.loglog(w, lin_s, "-", color="#2166ac", lw=1, label="linear response")
            ax.loglog(w, lin_l, "-", color="#b2182b", lw=1)
    # The omega^(1/2) regime near jamming (above 1/tau*, where G'' has overtaken the static
    # plateau's viscous tail): a guide over a decade either side of where G''/G0 is about 2.
    gl_all = np.abs(tab["G_loss_linear_over_G0"])
    if not np.any(np.isfinite(gl_all)):
        gl_all = np.abs(tab["G_loss_over_G0"])
    ok = np.isfinite(gl_all) & (gl_all > 0)
    if np.count_nonzero(ok) >= 3:
        w_ok, g_ok = tab["omega"][ok], gl_all[ok]
        k = np.argmin(np.abs(np.log(g_ok / 2.0)))
        wm, gm = w_ok[k], g_ok[k]
        ws = np.geomspace(wm / 10.0, wm * 10.0, 5)
        ax.loglog(ws, 0.5 * gm * np.sqrt(ws / wm), "k--", lw=1, label=r"$\propto \omega^{1/2}$")
    ax.set_xlabel(r"$\omega \tau_0$")
    ax.set_ylabel(r"$G'/G_0$, $G''/G_0$")
    ax.legend(fontsize=7, frameon=False)


def draw_amplitude(ax, tab):
    for w in np.unique(tab["omega"]):
        sel = tab["omega"] == w
        g0 = tab["gamma0"][sel]
        o = np.argsort(g0)
        ax.loglog(g0[o], tab["G_storage_over_G0"][sel][o], "o-", ms=4, label=rf"$G'/G_0$, $\omega$ = {w:.0e}")
        ax.loglog(g0[o], np.abs(tab["G_loss_over_G0"][sel][o]), "s--", ms=4, label=rf"$|G''|/G_0$, $\omega$ = {w:.0e}")
        ax.loglog(g0[o], tab["I3_over_I1"][sel][o], "^:", ms=4, label=rf"$I_3/I_1$, $\omega$ = {w:.0e}")
    ax.set_xlabel(r"strain amplitude $\gamma_0$")
    ax.set_ylabel(r"$G'/G_0$, $|G''|/G_0$, $I_3/I_1$")
    ax.legend(fontsize=7, frameon=False)


def draw_run(f, output):
    g = f["/oscillate"]
    P = int(g.attrs["points_per_cycle"])
    t, gamma, rate = g["t"][()], g["gamma"][()], g["gamma_dot"][()]
    ds = g["sigma_xy"][()] - g.attrs["sigma_pre"]
    G0, g0 = g.attrs["G0"], g.attrs["gamma0"]
    last = slice(len(t) - 1 - P, len(t))
    fig, (a, b, c) = plt.subplots(1, 3, figsize=(12, 3.8))
    a.plot(gamma[last] / g0, ds[last] / (G0 * g0), "-", color="#2166ac")
    a.set_xlabel(r"$\gamma / \gamma_0$")
    a.set_ylabel(r"$(\sigma - \sigma_{pre}) / (G_0 \gamma_0)$")
    a.set_title("elastic Lissajous, last cycle", fontsize=9)
    w = g.attrs["omega"]
    b.plot(rate[last] / (g0 * w), ds[last] / (G0 * g0), "-", color="#b2182b")
    b.set_xlabel(r"$\dot\gamma / (\gamma_0 \omega)$")
    b.set_title("viscous Lissajous, last cycle", fontsize=9)
    c.plot(t * w / (2 * np.pi), ds / (G0 * g0), "-", lw=0.8, color="k", label="stress")
    c.plot(t * w / (2 * np.pi), gamma / g0, "-", lw=0.8, color="#999999", label=r"strain $\gamma/\gamma_0$")
    c.set_xlabel(r"cycles $\omega t / 2\pi$")
    c.legend(fontsize=7, frameon=False)
    c.set_title(rf"$\omega\tau_0$ = {w:.2e}, $\gamma_0$ = {g0:.1e}", fontsize=9)
    fig.tight_layout()
    fig.savefig(output, dpi=150)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file")
    ap.add_argument("-o", "--output", required=True)
    a = ap.parse_args()
    with h5py.File(a.file, "r") as f:
        schema = f.attrs.get("schema")
        if schema == "jamrheo/oscillate":
            draw_run(f, a.output)
            return
        if schema != "jamrheo/oscillate-sweep":
            sys.exit(f"{a.file}: not an oscillation or sweep file of jamrheo oscillate")
        tab = sweep_table(f)
    n_w, n_g = len(np.unique(tab["omega"])), len(np.unique(tab["gamma0"]))
    panels = (n_w > 1) + (n_g > 1)
    fig, axes = plt.subplots(1, max(panels, 1), figsize=(5.6 * max(panels, 1), 4.4), squeeze=False)
    k = 0
    if n_w > 1 or n_g == 1:
        draw_frequency(axes[0][k], tab)
        k += 1
    if n_g > 1:
        draw_amplitude(axes[0][k], tab)
    fig.tight_layout()
    fig.savefig(a.output, dpi=150)


if __name__ == "__main__":
    main()
